//! Estimation from logged data: filter and differentiate, decimate, weighted least squares on the base
//! parameters with standard errors, then (optionally) physically consistent full parameters.

use crate::algo::regressor::{self, RegressorWorkspace};
use crate::data::Data;
use crate::identification::base::{base_parameters, BaseParameters};
use crate::identification::consistent::{self, ConsistentProblem};
use crate::identification::filter::{bandwidth, differentiate, filtfilt};
use crate::identification::{extended_regressor, spd_solve, Columns};
use crate::math::{DMat, DVec, Real};
use crate::model::Model;
use crate::{Error, Result};

/// The options of [`identify`].
#[derive(Clone, Debug, PartialEq)]
pub struct IdentifyOptions {
    /// The regressor's columns (friction, armature, the Coulomb law).
    pub columns: Columns,
    /// Physically consistent full parameters (log-Cholesky, [`consistent`]); otherwise the full
    /// parameters closest to the nominal ones that reproduce the base estimate (possibly non-physical).
    pub consistent: bool,
    /// Weights per coordinate (`nq`, > 0) of the least squares; `None`: `1 / sigma_k`, the noise level of
    /// each joint's residual in a first unweighted fit (two-step weighted least squares, Gautier 1997).
    pub weights: Option<Vec<Real>>,
    /// The low-pass cut-off (Hz); `None`: 10 times the motion's bandwidth (99.5 % of the velocity-weighted
    /// power, see [`bandwidth`]), within `[2 Hz, 0.4 fs]`.
    pub cutoff: Option<Real>,
    /// Keep every `decimate`-th sample after filtering; `None`: about `10 cutoff` samples per second.
    pub decimate: Option<usize>,
    /// Weight of the pull towards the nominal parameters in the unidentifiable directions, relative to the
    /// data term's mean curvature.
    pub regularization: Real,
}

impl Default for IdentifyOptions {
    fn default() -> Self {
        IdentifyOptions {
            columns: Columns::default(),
            consistent: true,
            weights: None,
            cutoff: None,
            decimate: None,
            regularization: 1e-6,
        }
    }
}

/// The result of [`identify`].
#[derive(Clone, Debug)]
pub struct Identification {
    /// The identified model: the full inertial parameters, and the friction and armature when identified
    /// (`damping`, `friction`, `armature` clamped at 0).
    pub model: Model,
    /// The base parameters' definition (combinations, names, map).
    pub base: BaseParameters,
    /// The weighted least-squares estimate of the base parameters.
    pub base_parameters: Vec<Real>,
    /// Their standard errors (from the residual, inflated for its autocorrelation after filtering).
    pub std: Vec<Real>,
    /// The full parameters `p` (`[pi; friction; armature]`, see [`Columns`]).
    pub parameters: Vec<Real>,
    /// The friction and armature part of `p`: `[D (nq); F (nq)]` then `[I_a (nq)]` as identified.
    pub friction: Vec<Real>,
    /// The RMS of the torque residual per coordinate on the fitted data (N m or N).
    pub residual_rms: Vec<Real>,
    /// The weights per coordinate used.
    pub weights: Vec<Real>,
    /// The condition number of the (unweighted) base regressor of the fitted data.
    pub condition_number: Real,
    /// The low-pass cut-off used (Hz).
    pub cutoff: Real,
    /// The number of samples fitted (after decimation and trimming).
    pub samples: usize,
    /// Whether every body of `model` is physically consistent.
    pub physical: bool,
}

/// Minimum range of motion (rad or m) of a coordinate for its parameters to be identifiable.
const MIN_RANGE: Real = 1e-4;

/// Identifies `model`'s parameters from a log: times `t` (`n`, uniformly sampled), positions `q` and
/// torques `tau` (`n x nq` row-major), optionally velocities `qd` (otherwise differentiated from `q`).
///
/// 1. Zero-phase low-pass filter of `q` (and `qd`) and `tau` at the cut-off ([`filtfilt`]); `qd`, `qdd` by
///    central differences of the filtered signals.
/// 2. Trim `fs / cutoff` samples at each end, decimate.
/// 3. Weighted least squares `min |W (A beta - y)|^2` on the base regressor `A` (stacked rows) with
///    `y = tau - (joint effects not identified, from the model)`; standard errors
///    `sqrt(diag(s^2 (A^T W^2 A)^-1) c)` with `s^2` the weighted residual variance and `c` the
///    autocorrelation inflation `1 + 2 sum_l rho_l` of the residual.
/// 4. Full parameters `p` with `B p = beta` in the least-squares sense: physically consistent ones
///    ([`consistent::solve`]) that stay closest to the nominal `p0` in the null space of `B`, or the
///    minimum-norm correction `p0 + B^+ (beta - B p0)`.
///
/// Errors: mismatched lengths (`Error::Shape`), non-finite values (`Error::NonFinite`), non-uniform or
/// non-increasing times, too few samples, a coordinate that never moves (`Error::Invalid` naming it).
pub fn identify(
    model: &Model,
    t: &[Real],
    q: &[Real],
    tau: &[Real],
    qd: Option<&[Real]>,
    opts: &IdentifyOptions,
) -> Result<Identification> {
    let cols = opts.columns;
    cols.validate()?;
    let nq = model.nq;
    let n = t.len();
    if nq == 0 {
        return Err(Error::invalid("model", "has no coordinate to identify"));
    }
    crate::error::check_finite("t", t)?;
    for (what, x) in [("q", Some(q)), ("tau", Some(tau)), ("qd", qd)] {
        let Some(x) = x else { continue };
        if x.len() != n * nq {
            return Err(Error::Shape {
                what: what.into(),
                expected: format!("{n} x {nq} (one row per time)"),
                got: format!("{} values", x.len()),
            });
        }
        crate::error::check_finite(what, x)?;
    }
    if n < 20 {
        return Err(Error::invalid(
            "t",
            format!("too short: {n} samples (at least 20, and several periods of motion)"),
        ));
    }
    let dt = (t[n - 1] - t[0]) / (n - 1) as Real;
    if !(dt > 0.0) || t.windows(2).any(|w| ((w[1] - w[0]) - dt).abs() > 0.01 * dt) {
        return Err(Error::invalid("t", "must be increasing and uniformly sampled (within 1 % of the mean step)"));
    }
    for k in 0..nq {
        let (lo, hi) =
            (0..n).fold((Real::INFINITY, Real::NEG_INFINITY), |(a, b), i| (a.min(q[i * nq + k]), b.max(q[i * nq + k])));
        if hi - lo < MIN_RANGE {
            return Err(Error::invalid(
                "q",
                format!(
                    "joint '{}' (coordinate {k}) never moves (range {:.2e}): its parameters cannot be identified",
                    model.coord_names[k],
                    hi - lo
                ),
            ));
        }
    }
    if let Some(w) = &opts.weights {
        crate::error::check_vector("weights", w, nq)?;
        if w.iter().any(|&v| !(v > 0.0)) {
            return Err(Error::invalid("weights", "every weight must be > 0"));
        }
    }
    if !(opts.regularization.is_finite() && opts.regularization > 0.0) {
        return Err(Error::invalid("regularization", "must be > 0"));
    }

    // 1. filter and differentiate
    let fs = 1.0 / dt;
    let cutoff = match opts.cutoff {
        Some(c) if c.is_finite() && c > 0.0 && c < 0.5 * fs => c,
        Some(c) => return Err(Error::invalid("cutoff", format!("{c} Hz is not in (0, fs/2 = {} Hz)", 0.5 * fs))),
        None => (10.0 * bandwidth(q, nq, fs, (0.4 * fs).min(50.0), 0.995)).clamp(2.0f64.min(0.4 * fs), 0.4 * fs),
    };
    let mut col = vec![0.0; n];
    let mut tmp = vec![0.0; n];
    let mut scratch = Vec::new();
    let (mut qf, mut qdf, mut qddf, mut tauf) =
        (vec![0.0; n * nq], vec![0.0; n * nq], vec![0.0; n * nq], vec![0.0; n * nq]);
    let column = |x: &[Real], k: usize, out: &mut [Real]| (0..n).for_each(|i| out[i] = x[i * nq + k]);
    let put = |x: &mut [Real], k: usize, v: &[Real]| (0..n).for_each(|i| x[i * nq + k] = v[i]);
    for k in 0..nq {
        column(q, k, &mut col);
        filtfilt(&col, fs, cutoff, &mut tmp, &mut scratch);
        put(&mut qf, k, &tmp);
        match qd {
            Some(v) => {
                column(v, k, &mut col);
                filtfilt(&col, fs, cutoff, &mut tmp, &mut scratch);
            }
            None => {
                col.copy_from_slice(&tmp);
                differentiate(&col, dt, &mut tmp);
            }
        }
        put(&mut qdf, k, &tmp);
        col.copy_from_slice(&tmp);
        differentiate(&col, dt, &mut tmp);
        put(&mut qddf, k, &tmp);
        column(tau, k, &mut col);
        filtfilt(&col, fs, cutoff, &mut tmp, &mut scratch);
        put(&mut tauf, k, &tmp);
    }

    // 2. trim and decimate
    let trim = ((fs / cutoff).ceil() as usize).min(n / 4);
    let step = opts.decimate.unwrap_or(((fs / (10.0 * cutoff)).floor() as usize).max(1));
    if step == 0 {
        return Err(Error::invalid("decimate", "must be >= 1"));
    }
    let rows: Vec<usize> = (trim..n - trim).step_by(step).collect();
    let base = base_parameters(model, &cols, 20 * cols.count(model).div_ceil(nq), 0)?;
    let nb = base.len();
    let m = rows.len();
    if m * nq < 2 * nb {
        return Err(Error::invalid(
            "t",
            format!("too short: {m} samples after filtering and decimation give {} equations for {nb} base parameters (need twice as many)", m * nq),
        ));
    }
    let np = cols.count(model);
    let (mut data, mut ws) = (Data::new(model), RegressorWorkspace::new(model));
    let mut wrow = DMat::zeros(nq, np);
    let mut a = DMat::zeros(m * nq, nb);
    let mut y = DVec::zeros(m * nq);
    let mut known = vec![0.0; nq];
    // with Coulomb columns, equations near a velocity reversal are left out: there the filtered torque is a
    // smeared step while the model applies the sharp law to the filtered velocity. Out when
    // |qd_k| < 3 v_s + |qdd_k| / fc (the velocity change over the filter's step response, about 1 / fc).
    let mut mask = vec![1.0; m * nq];
    for (r, &i) in rows.iter().enumerate() {
        let s = i * nq..(i + 1) * nq;
        let state = (&qf[s.clone()], &qdf[s.clone()], &qddf[s.clone()]);
        extended_regressor(model, &mut data, &mut ws, &cols, state, &mut wrow, 0);
        for (c, &j) in base.independent.iter().enumerate() {
            for k in 0..nq {
                a[(r * nq + k, c)] = wrow[(k, j)];
            }
        }
        known.fill(0.0);
        cols.add_unmodelled(model, state.1, state.2, &mut known);
        for k in 0..nq {
            y[r * nq + k] = tauf[i * nq + k] - known[k];
            let smear = 3.0 * cols.friction_velocity + qddf[i * nq + k].abs() / cutoff;
            if cols.friction && qdf[i * nq + k].abs() < smear {
                mask[r * nq + k] = 0.0;
            }
        }
    }
    let used: Vec<usize> = (0..nq).map(|k| (0..m).filter(|r| mask[r * nq + k] > 0.0).count()).collect();
    if let Some(k) = (0..nq).find(|&k| used[k] < m / 4) {
        return Err(Error::invalid(
            "qd",
            format!(
                "joint '{}' is slow or reverses in most samples: too few equations away from its velocity reversals",
                model.coord_names[k]
            ),
        ));
    }

    // 3. (two-step) weighted least squares
    let fit = |w: &[Real]| -> Result<Fit> {
        let mut aw = a.clone();
        let mut yw = y.clone();
        for r in 0..m * nq {
            aw.row_mut(r).scale_mut(w[r % nq] * mask[r]);
            yw[r] *= w[r % nq] * mask[r];
        }
        let g = aw.transpose() * &aw;
        let b = aw.transpose() * &yw;
        let (beta, var) = spd_solve(&g, b.as_slice()).ok_or_else(|| {
            Error::invalid(
                "q",
                "the motion does not excite every base parameter (singular regressor): use an excitation trajectory",
            )
        })?;
        let mut res = &y - &a * DVec::from_column_slice(&beta);
        res.iter_mut().zip(&mask).for_each(|(r, k)| *r *= k);
        Ok((beta, var, res, (g, b)))
    };
    let weights = match &opts.weights {
        Some(w) => w.clone(),
        None => {
            let (_, _, res, _) = fit(&vec![1.0; nq])?;
            (0..nq)
                .map(|k| {
                    let dof = (used[k] as Real - nb as Real / nq as Real).max(1.0);
                    let s = ((0..m).map(|r| res[r * nq + k].powi(2)).sum::<Real>() / dof).sqrt();
                    if s > 0.0 {
                        1.0 / s
                    } else {
                        1.0
                    }
                })
                .collect()
        }
    };
    let (beta, var, res, normal) = fit(&weights)?;
    let dof = (used.iter().sum::<usize>() as Real - nb as Real).max(1.0);
    let s2 = (0..m * nq).map(|r| (weights[r % nq] * res[r]).powi(2)).sum::<Real>() / dof;
    let inflation = autocorrelation_inflation(res.as_slice(), m, nq);
    let std: Vec<Real> = var.iter().map(|v| (v * s2 * inflation).sqrt()).collect();
    let residual_rms: Vec<Real> =
        (0..nq).map(|k| ((0..m).map(|r| res[r * nq + k].powi(2)).sum::<Real>() / used[k] as Real).sqrt()).collect();
    // cond(A) = sqrt(lambda_max / lambda_min) of A^T A (57 x 57 for the Panda, against an SVD of the
    // m nq x 57 regressor; squaring costs digits only beyond cond ~ 1e7)
    let condition_number = gram_condition_number(&(a.transpose() * &a));

    // 4. full parameters
    let p0 = cols.nominal(model);
    let ni = Columns::inertial(model);
    let parameters = if opts.consistent {
        consistent_parameters(&normal, &base, &p0, ni / 10, opts.regularization)?
    } else {
        // p0 + B^+ (beta - B p0)
        let bmap = &base.map;
        let p0v = DVec::from_column_slice(&p0);
        let d = DVec::from_column_slice(&beta) - bmap * &p0v;
        let pinv = bmap.clone().pseudo_inverse(1e-12).map_err(|e| Error::invalid("base map", e))?;
        (p0v + pinv * d).as_slice().to_vec()
    };
    let mut out = model.clone();
    for b in 1..model.njoints() {
        out.inertias[b] = regressor::parameters_to_inertia(&parameters[10 * (b - 1)..10 * b]);
    }
    let friction = parameters[ni..].to_vec();
    if cols.friction {
        out.damping = friction[..nq].iter().map(|v| v.max(0.0)).collect();
        out.friction = friction[nq..2 * nq].iter().map(|v| v.max(0.0)).collect();
    }
    if cols.armature {
        let o = if cols.friction { 2 * nq } else { 0 };
        out.armature = friction[o..o + nq].iter().map(|v| v.max(0.0)).collect();
    }
    let physical = out.inertias.iter().skip(1).all(|i| i.mass > 0.0 && i.is_physical());
    Ok(Identification {
        model: out,
        base,
        base_parameters: beta,
        std,
        parameters,
        friction,
        residual_rms,
        weights,
        condition_number,
        cutoff,
        samples: m,
        physical,
    })
}

/// The variance inflation `1 + 2 sum_(l >= 1) rho_l` of a residual sampled `m` times on `nq` channels
/// (`rho_l` the lag-`l` autocorrelation averaged over the channels, summed while above 0.05, at most 50
/// lags): filtered noise is correlated from one kept sample to the next.
fn autocorrelation_inflation(res: &[Real], m: usize, nq: usize) -> Real {
    let var: Vec<Real> = (0..nq).map(|k| (0..m).map(|r| res[r * nq + k].powi(2)).sum::<Real>()).collect();
    let mut c = 1.0;
    for lag in 1..50.min(m / 4) {
        let rho = (0..nq)
            .filter(|&k| var[k] > 0.0)
            .map(|k| (0..m - lag).map(|r| res[r * nq + k] * res[(r + lag) * nq + k]).sum::<Real>() / var[k])
            .sum::<Real>()
            / nq as Real;
        if rho < 0.05 {
            break;
        }
        c += 2.0 * rho;
    }
    c
}

/// Physically consistent `p`: `min |W (A B p - y)|^2 + lambda |V_0^T (p - p0)|^2` with each body's
/// pseudo-inertia positive definite, `V_0` a basis of the null space of `B` (the directions the data do
/// not see) and `lambda` `regularization` times the data term's mean curvature. The data term is reduced
/// to `|L^T B p - L^-1 A^T W^2 y|^2` through the Cholesky factor `L L^T = A^T W^2 A` (equilibrated);
/// `normal` is `(A^T W^2 A, A^T W^2 y)` of the weighted fit.
fn consistent_parameters(
    normal: &(DMat, DVec),
    base: &BaseParameters,
    p0: &[Real],
    bodies: usize,
    regularization: Real,
) -> Result<Vec<Real>> {
    let (g, b) = normal;
    let nb = g.nrows();
    let d: Vec<Real> = (0..nb).map(|i| 1.0 / g[(i, i)].max(Real::MIN_POSITIVE).sqrt()).collect();
    let gs = DMat::from_fn(nb, nb, |i, j| g[(i, j)] * d[i] * d[j]);
    let chol = gs.cholesky().ok_or_else(|| Error::invalid("q", "the base regressor is singular"))?;
    let ls = chol.l();
    // G = D^-1 Ls Ls^T D^-1: L = D^-1 Ls, C = L^T B = Ls^T D^-1 B, z = L^-1 b = Ls^-1 D b
    let dinv_b = DMat::from_fn(nb, base.map.ncols(), |i, j| base.map[(i, j)] / d[i]);
    let c = ls.transpose() * dinv_b;
    let db = DVec::from_fn(nb, |i, _| b[i] * d[i]);
    let z = ls.solve_lower_triangular(&db).ok_or_else(|| Error::invalid("q", "the base regressor is singular"))?;
    // null space of B from its SVD
    let np = base.map.ncols();
    let svd = crate::checked::svd("base map", base.map.clone(), false, true)?;
    let vt = svd.v_t.ok_or_else(|| Error::invalid("base map", "SVD failed"))?;
    let smax = svd.singular_values.max();
    let rank = svd.singular_values.iter().filter(|s| **s > 1e-10 * smax).count();
    let mut null = DMat::zeros(np, np);
    // rows of V^T beyond the rank span null(B); complete V^T when the SVD is thin
    let full_v = complete_basis(&vt, np);
    let lambda = regularization * c.norm_squared() / np as Real;
    for (r, i) in (rank..np).enumerate() {
        null.row_mut(r).copy_from(&(full_v.row(i) * lambda.sqrt()));
    }
    let null = null.rows(0, np - rank).into_owned();
    let prob = ConsistentProblem { bodies, c: &c, z: z.as_slice(), n: &null, p0 };
    Ok(consistent::solve(&prob, 200).p)
}

/// A weighted fit: the estimate, the diagonal of `(A^T W^2 A)^-1`, the residual `y - A beta` (masked) and
/// the normal equations `(A^T W^2 A, A^T W^2 y)`.
type Fit = (Vec<Real>, Vec<Real>, DVec, (DMat, DVec));

/// `sqrt(lambda_max / lambda_min)` of a symmetric positive semidefinite Gram matrix `A^T A`: the 2-norm
/// condition number of `A` (infinite when singular).
fn gram_condition_number(g: &DMat) -> Real {
    let ev = g.clone().symmetric_eigenvalues();
    let (max, min) = (ev.max(), ev.min());
    if min > 0.0 && min.is_finite() && max.is_finite() {
        (max / min).sqrt()
    } else {
        Real::INFINITY
    }
}

/// An orthonormal basis of `R^n` whose first rows are the rows of `vt` (`k x n`, orthonormal): the
/// remaining rows by Gram-Schmidt on the unit vectors.
fn complete_basis(vt: &DMat, n: usize) -> DMat {
    let mut basis: Vec<DVec> = (0..vt.nrows()).map(|i| vt.row(i).transpose()).collect();
    for e in 0..n {
        if basis.len() == n {
            break;
        }
        let mut v = DVec::zeros(n);
        v[e] = 1.0;
        for _ in 0..2 {
            for b in &basis {
                let d = b.dot(&v);
                v -= b * d;
            }
        }
        let norm = v.norm();
        if norm > 1e-8 {
            basis.push(v / norm);
        }
    }
    DMat::from_fn(n, n, |i, j| basis[i][j])
}
