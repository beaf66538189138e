//! Base parameters: the combinations of the parameters that the torques depend on.
//!
//! Stack the extended regressor `W` over random states; a column-pivoted QR `W P = Q [R1 R2]` with
//! `R1` (`r x r`) of numerical rank `r` splits the columns into independent ones `P1` and dependent ones
//! `P2 = P1 K`, `K = R1^-1 R2`. Then `W p = W_P1 (p_P1 + K p_P2) = W_b beta`: the base parameters are
//! `beta = B p` with `B = [1 | K]` (un-permuted), and `W_b`, the columns `P1` of `W`, is the base regressor
//! (Gautier, "Numerical calculation of the base inertial parameters of robots", J. Robotic Systems 1991).

use crate::algo::regressor::RegressorWorkspace;
use crate::data::Data;
use crate::identification::{extended_regressor, pivoted_qr, Columns};
use crate::math::{DMat, Real};
use crate::model::Model;
use crate::sim::sensor::Rng;
use crate::{Error, Result};

/// The base parameters of a model for a set of regressor columns.
#[derive(Clone, Debug)]
pub struct BaseParameters {
    /// The columns the parameters refer to.
    pub columns: Columns,
    /// The independent columns `P1` (indices into the full parameter vector), ascending; the base
    /// regressor is these columns of `W`.
    pub independent: Vec<usize>,
    /// The map `B` (`nbase x nfull`): `beta = B p`, `W p = W[:, independent] beta` for every state.
    pub map: DMat,
    /// A readable name of each combination (`Izz_1 + 0.0081 m_2 + ...`), from [`Columns::names`].
    pub names: Vec<String>,
}

impl BaseParameters {
    /// The number of base parameters.
    pub fn len(&self) -> usize {
        self.independent.len()
    }

    /// True when no parameter is identifiable (a model without moving bodies).
    pub fn is_empty(&self) -> bool {
        self.independent.is_empty()
    }

    /// `beta = B p` (`p` with `B.ncols()` entries).
    pub fn of(&self, p: &[Real]) -> Vec<Real> {
        (0..self.len()).map(|i| (0..p.len()).map(|j| self.map[(i, j)] * p[j]).sum()).collect()
    }
}

/// Relative tolerance on `|R_kk| / |R_00|` below which a column is dependent.
const RANK_TOL: Real = 1e-9;

/// The base parameters of `model` for the columns `cols`, from `samples` random states (seeded): `q`
/// uniform within the limits (`+-pi` around neutral where unbounded), `qd`, `qdd` uniform in `[-2, 2]`.
/// `samples` must be at least `ceil(ncols / nq)`; 20 times that is plenty. Fails on a model without a
/// coordinate.
pub fn base_parameters(model: &Model, cols: &Columns, samples: usize, seed: u64) -> Result<BaseParameters> {
    cols.validate()?;
    let (nq, np) = (model.nq, cols.count(model));
    if nq == 0 {
        return Err(Error::invalid("model", "has no coordinate to identify"));
    }
    let samples = samples.max(np.div_ceil(nq) + 1);
    let mut w = DMat::zeros(samples * nq, np);
    let (mut data, mut ws) = (Data::new(model), RegressorWorkspace::new(model));
    let mut rng = Rng::new(seed);
    let (mut q, mut qd, mut qdd) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
    let neutral = model.neutral();
    for s in 0..samples {
        for k in 0..nq {
            let (lo, hi) = if model.is_bounded(k) {
                (model.lower[k], model.upper[k])
            } else {
                (neutral[k] - std::f64::consts::PI, neutral[k] + std::f64::consts::PI)
            };
            q[k] = lo + (hi - lo) * rng.uniform();
            qd[k] = 4.0 * rng.uniform() - 2.0;
            qdd[k] = 4.0 * rng.uniform() - 2.0;
        }
        extended_regressor(model, &mut data, &mut ws, cols, (&q, &qd, &qdd), &mut w, s * nq);
    }
    Ok(from_stacked_regressor(w, cols, &cols.names(model)))
}

/// The base parameters of a stacked regressor `w` (`rows x nfull`) whose columns are named `names`.
pub fn from_stacked_regressor(mut w: DMat, cols: &Columns, names: &[String]) -> BaseParameters {
    let np = w.ncols();
    let (perm, diag) = pivoted_qr(&mut w);
    let top = diag.first().map(|d| d.abs()).unwrap_or(0.0);
    let r = diag.iter().take_while(|d| d.abs() > RANK_TOL * top && top > 0.0).count();
    // K = R1^-1 R2 by back substitution, one column of R2 at a time
    let mut k = DMat::zeros(r, np - r);
    for c in 0..np - r {
        for i in (0..r).rev() {
            let mut s = w[(i, r + c)];
            for j in i + 1..r {
                s -= w[(i, j)] * k[(j, c)];
            }
            let v = s / w[(i, i)];
            // exact structural zeros come out as rounding noise
            k[(i, c)] = if v.abs() < 1e-10 { 0.0 } else { v };
        }
    }
    // rows in ascending order of their independent column
    let mut order: Vec<usize> = (0..r).collect();
    order.sort_by_key(|&i| perm[i]);
    let mut map = DMat::zeros(r, np);
    let mut independent = Vec::with_capacity(r);
    for (row, &i) in order.iter().enumerate() {
        independent.push(perm[i]);
        map[(row, perm[i])] = 1.0;
        for c in 0..np - r {
            map[(row, perm[r + c])] = k[(i, c)];
        }
    }
    let names = (0..r).map(|row| combination_name(&map, row, names)).collect();
    BaseParameters { columns: *cols, independent, map, names }
}

/// `name_a + 0.5 name_b - name_c`: the non-zero entries of row `row` of `map`.
fn combination_name(map: &DMat, row: usize, names: &[String]) -> String {
    let mut s = String::new();
    for (j, name) in names.iter().enumerate() {
        let c = map[(row, j)];
        if c == 0.0 {
            continue;
        }
        let sign = if c < 0.0 { "-" } else { "+" };
        if s.is_empty() {
            if c < 0.0 {
                s.push('-');
            }
        } else {
            s.push_str(&format!(" {sign} "));
        }
        if (c.abs() - 1.0).abs() > 1e-9 {
            let t = format!("{:.6}", c.abs());
            s.push_str(t.trim_end_matches('0').trim_end_matches('.'));
            s.push(' ');
        }
        s.push_str(name);
    }
    s
}
