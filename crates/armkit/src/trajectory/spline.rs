//! Joint trajectories through via points: cubic splines (natural, clamped, or with given / heuristic
//! via-point velocities), C2 quintic splines, and linear segments with parabolic blends (LSPB).
//!
//! Inputs everywhere: `times` `t_0 < t_1 < ... < t_n` (s, `t_0 >= 0`, `n >= 1`) and `waypoints` row-major
//! `(n + 1) x dof` (row `k` = the configuration at `t_k`). Every result is a [`PiecewisePolynomial`]
//! held at the first waypoint before `t_0` and at the last one after `t_n`, at rest.

use crate::error::{check_finite, Error, Result};
use crate::math::Real;
use crate::trajectory::piecewise::{Pieces, PiecewisePolynomial};
use crate::trajectory::point_to_point::quintic_coeffs;

/// How a cubic spline chooses its velocities at the via points (and ends).
#[derive(Clone, Debug, PartialEq)]
pub enum SplineKind {
    /// C2 cubic spline with zero second derivative at both ends (scipy's `bc_type="natural"`).
    Natural,
    /// C2 cubic spline with the given first derivatives at both ends (zeros: scipy's `"clamped"`).
    Clamped {
        /// Velocity at `t_0` (`dof`).
        qd0: Vec<Real>,
        /// Velocity at `t_n` (`dof`).
        qd1: Vec<Real>,
    },
    /// C1 piecewise cubic Hermite with the given velocity at every waypoint (row-major `(n+1) x dof`).
    Velocities(Vec<Real>),
    /// C1 piecewise cubic Hermite with the usual via-velocity heuristic (Siciliano et al., *Robotics*,
    /// eq. 4.9): at an interior waypoint the average of the adjacent slopes `(d_{k-1} + d_k) / 2`, zero
    /// when the slopes differ in sign (or one is zero); the given end velocities (`qd0`, `qd1`).
    Heuristic {
        /// Velocity at `t_0` (`dof`).
        qd0: Vec<Real>,
        /// Velocity at `t_n` (`dof`).
        qd1: Vec<Real>,
    },
    /// C2 piecewise quintic: on each interval the quintic meeting position, velocity and acceleration at
    /// both knots, with the knots' velocities and accelerations those of the clamped cubic spline, except
    /// the end accelerations, which are zero (so the motion starts and ends at rest, without an
    /// acceleration jump).
    Quintic {
        /// Velocity at `t_0` (`dof`).
        qd0: Vec<Real>,
        /// Velocity at `t_n` (`dof`).
        qd1: Vec<Real>,
    },
}

/// Checks times and waypoints; returns `(n intervals, dof)`.
fn check_via(times: &[Real], waypoints: &[Real]) -> Result<(usize, usize)> {
    if times.len() < 2 {
        return Err(Error::invalid("times", format!("need at least 2 times, got {}", times.len())));
    }
    check_finite("times", times)?;
    check_finite("waypoints", waypoints)?;
    if times[0] < 0.0 {
        return Err(Error::invalid("times", format!("must start at >= 0, got {}", times[0])));
    }
    if let Some(k) = times.windows(2).position(|w| !(w[1] > w[0])) {
        return Err(Error::invalid(
            "times",
            format!("must be strictly increasing (times[{}] = {} >= times[{}] = {})", k, times[k], k + 1, times[k + 1]),
        ));
    }
    let m = times.len();
    if waypoints.is_empty() || !waypoints.len().is_multiple_of(m) {
        return Err(Error::Shape {
            what: "waypoints".into(),
            expected: format!("({m}, dof): one row per time"),
            got: format!("{} values", waypoints.len()),
        });
    }
    Ok((m - 1, waypoints.len() / m))
}

fn end_vector(what: &str, v: &[Real], dof: usize) -> Result<Vec<Real>> {
    if v.is_empty() {
        return Ok(vec![0.0; dof]);
    }
    crate::error::check_vector(what, v, dof)?;
    Ok(v.to_vec())
}

/// Solves the tridiagonal system `sub_i x_{i-1} + diag_i x_i + sup_i x_{i+1} = rhs_i` (Thomas algorithm;
/// the spline systems are strictly diagonally dominant, so no pivoting is needed). Overwrites `rhs` with x.
fn solve_tridiagonal(sub: &[Real], diag: &[Real], sup: &[Real], rhs: &mut [Real]) {
    let n = diag.len();
    let mut c = vec![0.0; n];
    let mut b = diag[0];
    c[0] = sup[0] / b;
    rhs[0] /= b;
    for i in 1..n {
        b = diag[i] - sub[i] * c[i - 1];
        c[i] = if i + 1 < n { sup[i] / b } else { 0.0 };
        rhs[i] = (rhs[i] - sub[i] * rhs[i - 1]) / b;
    }
    for i in (0..n - 1).rev() {
        rhs[i] -= c[i] * rhs[i + 1];
    }
}

/// Second derivatives `M_k` of the C2 cubic spline through `y` at `t` (natural: `M_0 = M_n = 0`;
/// clamped: end slopes `v0`, `v1`), from `h_{k-1} M_{k-1} + 2 (h_{k-1} + h_k) M_k + h_k M_{k+1} =
/// 6 (d_k - d_{k-1})`, `d_k = (y_{k+1} - y_k) / h_k`, with the end rows `2 h_0 M_0 + h_0 M_1 = 6 (d_0 - v0)`
/// and `h_{n-1} M_{n-1} + 2 h_{n-1} M_n = 6 (v1 - d_{n-1})` when clamped.
fn spline_moments(t: &[Real], y: &[Real], clamped: Option<(Real, Real)>) -> Vec<Real> {
    let n = t.len() - 1;
    let h: Vec<Real> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let d: Vec<Real> = (0..n).map(|k| (y[k + 1] - y[k]) / h[k]).collect();
    let (mut sub, mut diag, mut sup, mut rhs) =
        (vec![0.0; n + 1], vec![0.0; n + 1], vec![0.0; n + 1], vec![0.0; n + 1]);
    for k in 1..n {
        sub[k] = h[k - 1];
        diag[k] = 2.0 * (h[k - 1] + h[k]);
        sup[k] = h[k];
        rhs[k] = 6.0 * (d[k] - d[k - 1]);
    }
    match clamped {
        None => {
            diag[0] = 1.0;
            diag[n] = 1.0;
        }
        Some((v0, v1)) => {
            diag[0] = 2.0 * h[0];
            sup[0] = h[0];
            rhs[0] = 6.0 * (d[0] - v0);
            sub[n] = h[n - 1];
            diag[n] = 2.0 * h[n - 1];
            rhs[n] = 6.0 * (v1 - d[n - 1]);
        }
    }
    solve_tridiagonal(&sub, &diag, &sup, &mut rhs);
    rhs
}

/// Builds the spline of `kind` through `waypoints` at `times` (see [`SplineKind`]).
///
/// Errors: [`Error::Invalid`] (fewer than 2 times, times not strictly increasing or starting below 0),
/// [`Error::Shape`] (waypoints not `(n + 1) x dof`, end or via velocities of the wrong length),
/// [`Error::NonFinite`].
pub fn spline(times: &[Real], waypoints: &[Real], kind: &SplineKind) -> Result<PiecewisePolynomial> {
    let (n, dof) = check_via(times, waypoints)?;
    let h: Vec<Real> = times.windows(2).map(|w| w[1] - w[0]).collect();
    let ends = |qd0: &[Real], qd1: &[Real]| -> Result<(Vec<Real>, Vec<Real>)> {
        Ok((end_vector("qd0", qd0, dof)?, end_vector("qd1", qd1, dof)?))
    };
    let mut pieces = Vec::with_capacity(dof);
    let (given_ends, velocities) = match kind {
        SplineKind::Clamped { qd0, qd1 } | SplineKind::Heuristic { qd0, qd1 } | SplineKind::Quintic { qd0, qd1 } => {
            (Some(ends(qd0, qd1)?), None)
        }
        SplineKind::Velocities(v) => {
            if v.len() != waypoints.len() {
                return Err(Error::Shape {
                    what: "velocities".into(),
                    expected: format!("({}, {dof}) as the waypoints", n + 1),
                    got: format!("{} values", v.len()),
                });
            }
            check_finite("velocities", v)?;
            (None, Some(v))
        }
        SplineKind::Natural => (None, None),
    };
    for j in 0..dof {
        let y: Vec<Real> = (0..=n).map(|k| waypoints[k * dof + j]).collect();
        let coeffs: Vec<[Real; 6]> = match kind {
            SplineKind::Natural | SplineKind::Clamped { .. } => {
                let clamped = given_ends.as_ref().map(|(a, b)| (a[j], b[j]));
                let m = spline_moments(times, &y, clamped);
                (0..n)
                    .map(|k| {
                        let hk = h[k];
                        let b = (y[k + 1] - y[k]) / hk - hk * (2.0 * m[k] + m[k + 1]) / 6.0;
                        [y[k], b, 0.5 * m[k], (m[k + 1] - m[k]) / (6.0 * hk), 0.0, 0.0]
                    })
                    .collect()
            }
            SplineKind::Velocities(_) | SplineKind::Heuristic { .. } => {
                let v: Vec<Real> = match velocities {
                    Some(v) => (0..=n).map(|k| v[k * dof + j]).collect(),
                    None => {
                        let (qd0, qd1) = given_ends.as_ref().expect("heuristic ends");
                        let d: Vec<Real> = (0..n).map(|k| (y[k + 1] - y[k]) / h[k]).collect();
                        let mut v = vec![0.0; n + 1];
                        v[0] = qd0[j];
                        v[n] = qd1[j];
                        for k in 1..n {
                            // Average of the adjacent slopes; zero where the motion reverses (or stops).
                            v[k] = if d[k - 1] * d[k] > 0.0 { 0.5 * (d[k - 1] + d[k]) } else { 0.0 };
                        }
                        v
                    }
                };
                (0..n)
                    .map(|k| {
                        let (hk, dy) = (h[k], y[k + 1] - y[k]);
                        let a2 = (3.0 * dy - (2.0 * v[k] + v[k + 1]) * hk) / (hk * hk);
                        let a3 = (-2.0 * dy + (v[k] + v[k + 1]) * hk) / (hk * hk * hk);
                        [y[k], v[k], a2, a3, 0.0, 0.0]
                    })
                    .collect()
            }
            SplineKind::Quintic { .. } => {
                let (qd0, qd1) = given_ends.as_ref().expect("quintic ends");
                let m = spline_moments(times, &y, Some((qd0[j], qd1[j])));
                // Knot velocities of the clamped cubic spline: y'(t_k) = d_k - h_k (2 M_k + M_{k+1}) / 6.
                let mut v: Vec<Real> =
                    (0..n).map(|k| (y[k + 1] - y[k]) / h[k] - h[k] * (2.0 * m[k] + m[k + 1]) / 6.0).collect();
                v.push(qd1[j]);
                v[0] = qd0[j];
                let mut acc = m.clone();
                acc[0] = 0.0;
                acc[n] = 0.0;
                (0..n).map(|k| quintic_coeffs(y[k], y[k + 1], h[k], v[k], v[k + 1], acc[k], acc[k + 1])).collect()
            }
        };
        pieces.push(Pieces { breaks: times.to_vec(), coeffs });
    }
    PiecewisePolynomial::new(pieces)
}

/// Linear segments with parabolic blends through via points (Craig, *Introduction to Robotics*, 3rd ed.,
/// sec. 7.3), per coordinate with acceleration magnitude `a_max[j]` (one value or `dof`).
///
/// The motion starts at rest with a blend of `b_0 = td_0 - sqrt(td_0^2 - 2 |h_0| / a)` and ends with one of
/// `b_n = td_{n-1} - sqrt(td_{n-1}^2 - 2 |h_{n-1}| / a)` (`td_k = t_{k+1} - t_k`, `h_k = q_{k+1} - q_k`),
/// so both end waypoints are met exactly at `t_0` and `t_n`. The linear segments' lines pass through the
/// interior waypoints, with velocities `v_k = h_k / td_k` (the end ones `h / (td - b / 2)`); at an
/// interior waypoint a parabolic blend of `b_k = |v_k - v_{k-1}| / a` centred on `t_k` joins them, so the
/// path passes near (not through) interior waypoints. With 2 waypoints it is the trapezoidal law with blend
/// `T/2 - sqrt(a^2 T^2 - 4 a |h|) / (2 a)`. C1; `|qdd| = a` during blends, 0 elsewhere.
///
/// Errors: as [`spline`], and [`Error::Invalid`] when an acceleration is `<= 0` or too small for the
/// timing (a blend would not fit in its interval: raise `a_max` or spread the times).
pub fn lspb_via(times: &[Real], waypoints: &[Real], a_max: &[Real]) -> Result<PiecewisePolynomial> {
    let (n, dof) = check_via(times, waypoints)?;
    if !(a_max.len() == 1 || a_max.len() == dof) {
        return Err(Error::Shape {
            what: "a_max".into(),
            expected: format!("one value or length {dof}"),
            got: format!("length {}", a_max.len()),
        });
    }
    if let Some(bad) = a_max.iter().find(|a| !(a.is_finite() && **a > 0.0)) {
        return Err(Error::invalid("a_max", format!("must be finite and > 0, got {bad}")));
    }
    let td: Vec<Real> = times.windows(2).map(|w| w[1] - w[0]).collect();
    let sgn = |x: Real| if x < 0.0 { -1.0 } else { 1.0 };
    let too_small = |j: usize, k: usize| {
        Error::invalid("a_max", format!("coordinate {j}: too small for the timing of interval {k} (raise a_max)"))
    };
    let mut pieces = Vec::with_capacity(dof);
    for j in 0..dof {
        let a = if a_max.len() == 1 { a_max[0] } else { a_max[j] };
        let y: Vec<Real> = (0..=n).map(|k| waypoints[k * dof + j]).collect();
        // Segment velocities v (n), blend durations b (n + 1) and accelerations acc (n + 1).
        let (mut v, mut b, mut acc) = (vec![0.0; n], vec![0.0; n + 1], vec![0.0; n + 1]);
        if n == 1 {
            let (hh, t) = (y[1] - y[0], td[0]);
            let disc = a * a * t * t - 4.0 * a * hh.abs();
            if disc < 0.0 {
                return Err(too_small(j, 0));
            }
            let blend = 0.5 * t - disc.sqrt() / (2.0 * a);
            b[0] = blend;
            b[1] = blend;
            acc[0] = sgn(hh) * a;
            acc[1] = -acc[0];
            v[0] = acc[0] * blend;
        } else {
            let h0 = y[1] - y[0];
            let disc0 = td[0] * td[0] - 2.0 * h0.abs() / a;
            let hn = y[n] - y[n - 1];
            let discn = td[n - 1] * td[n - 1] - 2.0 * hn.abs() / a;
            if disc0 < 0.0 {
                return Err(too_small(j, 0));
            }
            if discn < 0.0 {
                return Err(too_small(j, n - 1));
            }
            b[0] = td[0] - disc0.sqrt();
            acc[0] = sgn(h0) * a;
            v[0] = h0 / (td[0] - 0.5 * b[0]);
            b[n] = td[n - 1] - discn.sqrt();
            acc[n] = -sgn(hn) * a;
            v[n - 1] = hn / (td[n - 1] - 0.5 * b[n]);
            for k in 1..n - 1 {
                v[k] = (y[k + 1] - y[k]) / td[k];
            }
            for k in 1..n {
                let dv = v[k] - v[k - 1];
                acc[k] = if dv == 0.0 { 0.0 } else { sgn(dv) * a };
                b[k] = dv.abs() / a;
            }
        }
        // Linear durations between blends.
        let mut lin = vec![0.0; n];
        for k in 0..n {
            let before = if k == 0 { b[0] } else { 0.5 * b[k] };
            let after = if k == n - 1 { b[n] } else { 0.5 * b[k + 1] };
            lin[k] = td[k] - before - after;
            if lin[k] < -1e-12 * td[k] {
                return Err(too_small(j, k));
            }
            lin[k] = lin[k].max(0.0);
        }
        // Integrate forward from rest at (t_0, q_0): blend 0, linear 0, blend 1, ..., linear n-1, blend n.
        let mut segs: Vec<(Real, Real)> = Vec::with_capacity(2 * n + 1); // (duration, acceleration)
        for k in 0..n {
            segs.push((b[k], acc[k]));
            segs.push((lin[k], 0.0));
        }
        segs.push((b[n], acc[n]));
        let t_end = times[n];
        let (mut t, mut q, mut qd) = (times[0], y[0], 0.0);
        let (mut breaks, mut coeffs) = (vec![t], Vec::new());
        for (i, (d, ac)) in segs.iter().enumerate() {
            let next = if i + 1 == segs.len() { t_end } else { (t + d).min(t_end) };
            if next > t {
                // q(t + tau) = q + qd tau + ac tau^2 / 2 on this piece.
                coeffs.push([q, qd, 0.5 * ac, 0.0, 0.0, 0.0]);
                breaks.push(next);
                let dd = next - t;
                q += qd * dd + 0.5 * ac * dd * dd;
                qd += ac * dd;
                t = next;
            }
        }
        pieces.push(Pieces { breaks, coeffs });
    }
    PiecewisePolynomial::new(pieces)
}
