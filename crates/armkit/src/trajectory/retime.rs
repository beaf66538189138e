//! Time-optimal retiming of a joint path under velocity, acceleration and torque limits, by reachability
//! analysis (Pham & Pham, "A New Approach to Time-Optimal Path Parameterization Based on Reachability
//! Analysis", IEEE T-RO 34(3), 2018: TOPP-RA).
//!
//! The path `q(s)`, `s in [0, S]`, is any [`JointTrajectory`] with its time read as the path parameter
//! (`q' = dq/ds`, `q'' = d^2q/ds^2` are its velocity and acceleration). Along it, with `x = sd^2` and
//! `u = sdd`:
//!
//! - velocity `qd = q' sd`: `x <= min_j (v_max_j / |q'_j|)^2`;
//! - acceleration `qdd = q' u + q'' x`: `|q'_j u + q''_j x| <= a_max_j`;
//! - torque `tau = m(s) u + c(s) x + g(s)` with `m = H q'`, `c = H q'' + C(q, q') q'`, `g` the gravity
//!   torques, all from RNEA (`g = rnea(q, 0, 0)`, `m = rnea(q, 0, q') - g`, `c = rnea(q, q', q'') - g`):
//!   `|tau_j| <= tau_max_j`.
//!
//! On a grid `s_0 = 0 < ... < s_N = S` (`Delta = S / N`), `x_{i+1} = x_i + 2 Delta u_i`. The backward pass
//! computes the controllable sets `K_i = [lo_i, hi_i]` (the `x` at `s_i` from which the end at rest,
//! `x_N = 0`, can be reached) as the projection on `x` of the two-variable polytope
//! `{(x, u): constraints at s_i, x + 2 Delta u in K_{i+1}}` (Fourier-Motzkin: every pair of a lower and an
//! upper bound on `u` gives one bound on `x`); the forward pass from `x_0 = 0` takes the largest admissible
//! `u_i` that keeps `x_{i+1}` in `K_{i+1}` (the greedy choice is time-optimal for the discretised problem,
//! Pham & Pham, Thm. 3).
//!
//! The constraints of both ends of an interval bound its `u_i` (at `s_i` with `x_i`, at `s_{i+1}` with
//! `x_{i+1} = x_i + 2 Delta u_i`), so the acceleration and torque just before a grid point are bounded
//! too. Inside an interval `q'`, `q''`, `m`, `c`, `g` vary. Each interval is
//! checked at [`CHECKS`] points in time (velocity, acceleration, and RNEA torque at the exact state); where a
//! limit is approached beyond `1 - MARGIN / 2` (ratio `r`), the bounds at both of its grid points are
//! scaled by `(1 - MARGIN) / r` (towards zero around gravity) and the problem re-solved, until no check
//! exceeds that.

use std::sync::Arc;

use crate::algo::rnea::rnea;
use crate::data::Data;
use crate::error::{Error, Result};
use crate::math::Real;
use crate::model::Model;
use crate::trajectory::JointTrajectory;

/// Checks per interval (at `tau = k / CHECKS` of its duration, `k = 1..=CHECKS`).
pub const CHECKS: usize = 16;

/// The bounds start at `1 - MARGIN` of the limits, and an interval whose checks exceed `1 - MARGIN / 2`
/// is backed off: what the checks do not sample (the peak between two of them, about `MARGIN / 4` for
/// smooth paths at [`CHECKS`] = 16) then stays below the limit.
const MARGIN: Real = 2e-5;

/// Back-off passes before giving up on the between-grid check.
const PASSES: usize = 30;

/// The limits of a retiming: each empty (no limit) or one entry per coordinate (`> 0`, `inf` = none).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RetimeLimits {
    /// `|qd_j| <= v_max_j`.
    pub v_max: Vec<Real>,
    /// `|qdd_j| <= a_max_j`.
    pub a_max: Vec<Real>,
    /// `|tau_j| <= tau_max_j` (needs a model).
    pub tau_max: Vec<Real>,
}

/// One linear constraint `lo <= a u + b x <= hi`.
#[derive(Clone, Copy, Debug, Default)]
struct Row {
    a: Real,
    b: Real,
    lo: Real,
    hi: Real,
}

/// The path evaluated at one grid point: constraint rows and the velocity bound on `x`.
#[derive(Clone, Debug, Default)]
struct Point {
    rows: Vec<Row>,
    x_max: Real,
}

/// A retimed path: `t -> s(t)` piecewise with constant `sdd = u_i` on each interval, then `q(s(t))`.
#[derive(Debug)]
pub struct Retimed {
    path: Arc<dyn JointTrajectory>,
    /// Grid `s_i` (`N + 1`).
    s: Vec<Real>,
    /// `x_i = sd(s_i)^2` (`N + 1`).
    x: Vec<Real>,
    /// `u_i = sdd` on `[s_i, s_{i+1}]` (`N`).
    u: Vec<Real>,
    /// The time `t_i` at `s_i` (`N + 1`).
    t: Vec<Real>,
}

impl Retimed {
    /// The grid `s_i`, `x_i = sd^2` at it and the times `t_i` at which the path passes it.
    pub fn profile(&self) -> (&[Real], &[Real], &[Real]) {
        (&self.s, &self.x, &self.t)
    }

    /// `(s, sd, sdd)` at time `t` (clamped to `[0, duration]`).
    #[inline]
    pub fn phase(&self, t: Real) -> (Real, Real, Real) {
        let n = self.u.len();
        let tn = self.t[n];
        if t >= tn {
            return (self.s[n], self.x[n].sqrt(), if t > tn { 0.0 } else { self.u[n - 1] });
        }
        let t = t.max(0.0);
        let k = self.t[1..n].partition_point(|b| *b <= t);
        let tau = t - self.t[k];
        let (sd0, u) = (self.x[k].sqrt(), self.u[k]);
        // s = s_k + sd_k tau + u tau^2 / 2, sd = sd_k + u tau, clamped to the interval.
        let s = (self.s[k] + tau * (sd0 + 0.5 * u * tau)).clamp(self.s[k], self.s[k + 1]);
        (s, (sd0 + u * tau).max(0.0), u)
    }
}

impl JointTrajectory for Retimed {
    fn dof(&self) -> usize {
        self.path.dof()
    }

    fn duration(&self) -> Real {
        self.t[self.t.len() - 1]
    }

    fn eval(&self, t: Real, q: &mut [Real], qd: &mut [Real], qdd: &mut [Real]) {
        let (s, sd, sdd) = self.phase(t);
        // q(s), q'(s), q''(s) into q, qd, qdd; then qd = q' sd, qdd = q' sdd + q'' sd^2.
        self.path.eval(s, q, qd, qdd);
        for j in 0..q.len() {
            qdd[j] = qd[j] * sdd + qdd[j] * sd * sd;
            qd[j] *= sd;
        }
    }
}

/// The time-optimal retiming of `path` (see the module documentation) on `grid` intervals.
///
/// `model` (with its own `Data`) is needed for torque limits and must have `path.dof()` coordinates.
///
/// Errors: [`Error::Invalid`] (a path of zero duration, `grid < 2`, limits `<= 0` or NaN, torque limits
/// without a model, a path that is statically infeasible: gravity alone beyond a torque limit at some
/// `s`, or no motion possible from rest), [`Error::Shape`] (limits or model of another size).
pub fn retime(
    path: Arc<dyn JointTrajectory>,
    mut model: Option<(&Model, &mut Data)>,
    lim: &RetimeLimits,
    grid: usize,
) -> Result<Retimed> {
    let n = path.dof();
    let big_s = path.duration();
    if !(big_s > 0.0 && big_s.is_finite()) {
        return Err(Error::invalid("path", format!("needs a positive finite duration, got {big_s}")));
    }
    if grid < 2 {
        return Err(Error::invalid("grid", format!("needs at least 2 intervals, got {grid}")));
    }
    for (what, v) in [("v_max", &lim.v_max), ("a_max", &lim.a_max), ("tau_max", &lim.tau_max)] {
        if !v.is_empty() && v.len() != n {
            return Err(Error::Shape {
                what: what.into(),
                expected: format!("{n} entries"),
                got: format!("{}", v.len()),
            });
        }
        if let Some(k) = v.iter().position(|x| !(*x > 0.0)) {
            return Err(Error::invalid(what, format!("limits must be > 0, got {} at index {k}", v[k])));
        }
    }
    if !lim.tau_max.is_empty() {
        match &model {
            None => return Err(Error::invalid("tau_max", "torque limits need a robot")),
            Some((m, _)) if m.nq != n => {
                return Err(Error::Shape {
                    what: "robot".into(),
                    expected: format!("{n} coordinates"),
                    got: format!("{}", m.nq),
                })
            }
            _ => {}
        }
    }
    let s: Vec<Real> = (0..=grid).map(|i| big_s * (i as Real) / (grid as Real)).collect();
    let mut points = Vec::with_capacity(grid + 1);
    let (mut q, mut qp, mut qpp) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let zero = vec![0.0; n];
    let mut g = vec![0.0; n];
    for (i, &si) in s.iter().enumerate() {
        path.eval(si, &mut q, &mut qp, &mut qpp);
        let mut pt = Point { rows: Vec::with_capacity(2 * n), x_max: Real::INFINITY };
        for j in 0..n {
            if let Some(&v) = lim.v_max.get(j) {
                if qp[j] != 0.0 {
                    pt.x_max = pt.x_max.min((v / qp[j]).powi(2));
                }
            }
            if let Some(&a) = lim.a_max.get(j) {
                if a.is_finite() {
                    pt.rows.push(Row { a: qp[j], b: qpp[j], lo: -a, hi: a });
                }
            }
        }
        if let (Some((m, d)), false) = (model.as_mut(), lim.tau_max.is_empty()) {
            g.copy_from_slice(rnea(m, d, &q, &zero, &zero, &[]).as_slice());
            let mv: Vec<Real> = rnea(m, d, &q, &zero, &qp, &[]).iter().zip(&g).map(|(t, g)| t - g).collect();
            let cv: Vec<Real> = rnea(m, d, &q, &qp, &qpp, &[]).iter().zip(&g).map(|(t, g)| t - g).collect();
            for j in 0..n {
                let tm = lim.tau_max[j];
                if !tm.is_finite() {
                    continue;
                }
                if g[j].abs() > tm {
                    return Err(Error::invalid(
                        "path",
                        format!("statically infeasible: at s = {si} the gravity torque of coordinate {j} is {} > tau_max = {tm}", g[j]),
                    ));
                }
                pt.rows.push(Row { a: mv[j], b: cv[j], lo: -tm - g[j], hi: tm - g[j] });
            }
        }
        let _ = i;
        points.push(pt);
    }
    let mut factor = vec![1.0 - MARGIN; grid + 1];
    let mut best: Option<Retimed> = None;
    for _ in 0..PASSES {
        let r = solve(&path, &s, &points, &factor)?;
        let worst = check(&r, model.as_mut().map(|(m, d)| (&**m, &mut **d)), lim, &mut factor);
        best = Some(r);
        if worst <= 1.0 - MARGIN / 2.0 {
            break;
        }
    }
    best.ok_or_else(|| Error::invalid("retime", "no pass ran"))
}

/// The backward and forward passes with every bound at grid point `i` scaled by `factor[i]`.
fn solve(path: &Arc<dyn JointTrajectory>, s: &[Real], points: &[Point], factor: &[Real]) -> Result<Retimed> {
    let grid = s.len() - 1;
    let delta = s[1] - s[0];
    let mut rows: Vec<Row> = Vec::new();
    // The rows of interval i in (x_i, u_i): point i's at (x_i, u_i), and point i+1's at
    // (x_{i+1}, u_i) = (x_i + 2 Delta u_i, u_i), i.e. a' = a + 2 Delta b (so u_i is also admissible at
    // the interval's right end).
    let scaled = |i: usize, rows: &mut Vec<Row>| {
        rows.clear();
        let f = factor[i];
        rows.extend(points[i].rows.iter().map(|r| Row { a: r.a, b: r.b, lo: f * r.lo, hi: f * r.hi }));
        let g = factor[i + 1];
        rows.extend(points[i + 1].rows.iter().map(|r| Row {
            a: r.a + 2.0 * delta * r.b,
            b: r.b,
            lo: g * r.lo,
            hi: g * r.hi,
        }));
        f * f * points[i].x_max
    };
    // Backward pass: K_N = {0}, K_i = proj_x {(x, u) at s_i : x + 2 Delta u in K_{i+1}}.
    let mut k_lo = vec![0.0; grid + 1];
    let mut k_hi = vec![0.0; grid + 1];
    for i in (0..grid).rev() {
        let x_max = scaled(i, &mut rows);
        rows.push(Row { a: 2.0 * delta, b: 1.0, lo: k_lo[i + 1], hi: k_hi[i + 1] });
        let (lo, hi) = x_range(&rows, x_max).ok_or_else(|| {
            Error::invalid(
                "path",
                format!("infeasible: no velocity along the path at s = {} reaches the end at rest", s[i]),
            )
        })?;
        k_lo[i] = lo;
        k_hi[i] = hi;
    }
    if k_lo[0] > 0.0 {
        return Err(Error::invalid("path", "infeasible: the path cannot start from rest within the limits"));
    }
    // Forward pass: the largest u_i keeping x_{i+1} in K_{i+1}.
    let mut x = vec![0.0; grid + 1];
    let mut u = vec![0.0; grid];
    let mut t = vec![0.0; grid + 1];
    for i in 0..grid {
        let _ = scaled(i, &mut rows);
        rows.push(Row { a: 2.0 * delta, b: 1.0, lo: k_lo[i + 1], hi: k_hi[i + 1] });
        let (_, u_hi) = u_range(&rows, x[i]);
        let ui = if u_hi.is_finite() { u_hi } else { (k_hi[i + 1] - x[i]) / (2.0 * delta) };
        let xn = (x[i] + 2.0 * delta * ui).clamp(k_lo[i + 1].max(0.0), k_hi[i + 1].max(0.0));
        let xn = if i + 1 == grid { 0.0 } else { xn };
        u[i] = (xn - x[i]) / (2.0 * delta);
        x[i + 1] = xn;
        let den = x[i].sqrt() + xn.sqrt();
        if !(den > 0.0) {
            return Err(Error::invalid("path", format!("infeasible: the path cannot move at s = {}", s[i])));
        }
        // t_{i+1} = t_i + 2 Delta / (sd_i + sd_{i+1}).
        t[i + 1] = t[i] + 2.0 * delta / den;
    }
    Ok(Retimed { path: path.clone(), s: s.to_vec(), x, u, t })
}

/// The interval of `x in [0, x_max]` for which some `u` meets every row (Fourier-Motzkin on `u`).
fn x_range(rows: &[Row], x_max: Real) -> Option<(Real, Real)> {
    let (mut xl, mut xu) = (0.0, x_max);
    // Lines u >= al x + bl (lower) and u <= au x + bu (upper).
    let mut lower: Vec<(Real, Real)> = Vec::with_capacity(rows.len());
    let mut upper: Vec<(Real, Real)> = Vec::with_capacity(rows.len());
    for r in rows {
        if r.a.abs() <= 1e-12 * r.b.abs().max(1e-300) || r.a == 0.0 {
            // lo <= b x <= hi.
            if r.b > 0.0 {
                xl = Real::max(xl, r.lo / r.b);
                xu = xu.min(r.hi / r.b);
            } else if r.b < 0.0 {
                xl = Real::max(xl, r.hi / r.b);
                xu = xu.min(r.lo / r.b);
            } else if r.lo > 0.0 || r.hi < 0.0 {
                return None;
            }
            continue;
        }
        let (l, h) = if r.a > 0.0 { (r.lo, r.hi) } else { (r.hi, r.lo) };
        let slope = -r.b / r.a;
        if l.is_finite() {
            lower.push((slope, l / r.a));
        }
        if h.is_finite() {
            upper.push((slope, h / r.a));
        }
    }
    for &(al, bl) in &lower {
        for &(au, bu) in &upper {
            // al x + bl <= au x + bu  <=>  (al - au) x <= bu - bl.
            let (c, d) = (al - au, bu - bl);
            if c > 0.0 {
                xu = xu.min(d / c);
            } else if c < 0.0 {
                xl = Real::max(xl, d / c);
            } else if d < 0.0 {
                return None;
            }
        }
    }
    let tol = 1e-12 * (1.0 + xu.abs());
    (xl <= xu + tol).then_some((xl.min(xu), xu))
}

/// The interval of `u` meeting every row at a given `x`.
fn u_range(rows: &[Row], x: Real) -> (Real, Real) {
    let (mut lo, mut hi) = (Real::NEG_INFINITY, Real::INFINITY);
    for r in rows {
        if r.a == 0.0 {
            continue;
        }
        let (l, h) = ((r.lo - r.b * x) / r.a, (r.hi - r.b * x) / r.a);
        let (l, h) = if r.a > 0.0 { (l, h) } else { (h, l) };
        lo = lo.max(l);
        hi = hi.min(h);
    }
    (lo, hi)
}

/// Checks every interval at [`CHECKS`] times; scales the factors of the grid points of an interval that
/// exceeds a limit. Returns the largest ratio `value / limit` seen.
fn check(r: &Retimed, mut model: Option<(&Model, &mut Data)>, lim: &RetimeLimits, factor: &mut [Real]) -> Real {
    let n = r.path.dof();
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut worst: Real = 0.0;
    for i in 0..r.u.len() {
        let (t0, t1) = (r.t[i], r.t[i + 1]);
        let mut ratio: Real = 0.0;
        for k in 0..=CHECKS {
            // The left end is checked with this interval's u (its right end belongs to the next check).
            let t = t0 + (t1 - t0) * (k as Real) / (CHECKS as Real);
            let t = if k == CHECKS { t1 - 1e-12 * (t1 - t0) } else { t };
            r.eval(t, &mut q, &mut qd, &mut qdd);
            for j in 0..n {
                if let Some(&v) = lim.v_max.get(j) {
                    ratio = ratio.max(qd[j].abs() / v);
                }
                if let Some(&a) = lim.a_max.get(j) {
                    ratio = ratio.max(qdd[j].abs() / a);
                }
            }
            if let (Some((m, d)), false) = (model.as_mut(), lim.tau_max.is_empty()) {
                let tau = rnea(m, d, &q, &qd, &qdd, &[]);
                for j in 0..n {
                    ratio = ratio.max(tau[j].abs() / lim.tau_max[j]);
                }
            }
        }
        if ratio > 1.0 - MARGIN / 2.0 {
            let f = (1.0 - MARGIN) / ratio;
            factor[i] *= f;
            factor[i + 1] *= f;
        }
        worst = worst.max(ratio);
    }
    worst
}
