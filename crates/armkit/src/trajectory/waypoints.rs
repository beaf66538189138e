//! Jerk-limited motion through a list of waypoints: one synchronised [`StateToState`] per leg, either
//! stopping at every waypoint or passing through each with chosen velocities (and zero acceleration).
//!
//! Passing through: the waypoint velocities `v_k` (`nq` each, `|v_k,i| <= v_max_i`) are chosen to shorten
//! the total time `sum_k T_k(v_{k-1}, v_k)` (each leg's synchronised duration) by a local search started at
//! the stop-at-each solution `v_k = 0`, so the result is never slower than stopping:
//! 1. a *direction* per waypoint, `u_k,i = sign * min(|d_prev| / T_prev, |d_next| / T_next)` for a
//!    coordinate whose displacements before and after agree in sign (0 otherwise), from the legs' durations
//!    `T` of the stop-at-each plan; the scale `v_k = alpha_k u_k` (clipped at `v_max`) by a search over
//!    `alpha_k in [0, 3]` per waypoint (nested sampling, then golden section; only the two adjacent legs
//!    change);
//! 2. coordinate descent: each `v_k,i` by the same search over `[-v_max_i, v_max_i]` on the adjacent legs'
//!    lower bound `max_i T_min,i` (only coordinate `i` re-planned per evaluation), a candidate kept when the
//!    exact synchronised legs are shorter;
//!
//! repeated for a few sweeps while the total time decreases. Every candidate is an exact plan, so the
//! limits and boundary states hold exactly whatever the search finds.

use crate::error::{check_finite, Error, Result};
use crate::math::Real;
use crate::trajectory::state_to_state::{JerkLimits, JointProblem, State, StateToState, Synchronize};
use crate::trajectory::JointTrajectory;

/// How a [`Waypoints`] motion treats the intermediate waypoints.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WaypointMode {
    /// Stop (zero velocity and acceleration) at every waypoint.
    Stop,
    /// Pass through every waypoint at zero acceleration with velocities chosen for a short total time.
    PassThrough,
}

/// A jerk-limited joint trajectory through waypoints: legs `k = 0..m-1`, leg `k` a [`StateToState`] from
/// waypoint `k` to `k + 1` starting at `starts[k]`.
///
/// `eval(t)` follows the leg that contains `t`; before 0 the start state, after `duration` the last
/// waypoint at rest (as [`StateToState`]).
#[derive(Clone, Debug)]
pub struct Waypoints {
    legs: Vec<StateToState>,
    starts: Vec<Real>,
    duration: Real,
    dof: usize,
    velocities: Vec<Real>,
}

/// One 1-D search: rounds of sampling, samples per round, golden-section iterations after them.
const LEVELS: usize = 4;
const SAMPLES: usize = 10;
const GOLDEN_ITERS: usize = 20;
const SWEEPS: usize = 4;

/// The synchronised duration of one leg (`inf` when no plan exists).
fn leg_time(a: &[State], b: &[State], lim: &[JerkLimits]) -> Real {
    StateToState::new(a, b, lim, Synchronize::Time, None).map_or(Real::INFINITY, |t| t.duration())
}

/// The minimum time of coordinate `c` alone from `a` to `b` (`inf` when it has no plan).
fn joint_time(c: usize, a: State, b: State, lim: JerkLimits) -> Real {
    JointProblem::new(c, a, b, lim).and_then(|p| p.min_time()).map_or(Real::INFINITY, |(t, _)| t)
}

/// The minimum of `f` on `[lo, hi]` (not assumed unimodal): `LEVELS` rounds of `SAMPLES + 1` samples, each
/// round on the bracket around the best point so far (`x0` included), then golden section on the last bracket. Returns
/// `(x, f(x))`, or `(x0, f0)` when nothing beats it.
fn search(f: &mut dyn FnMut(Real) -> Real, lo: Real, hi: Real, x0: Real, f0: Real) -> (Real, Real) {
    let mut best = (x0, f0);
    let (mut lo, mut hi) = (lo, hi);
    for _ in 0..LEVELS {
        let x = |i: usize| lo + (hi - lo) * i as Real / SAMPLES as Real;
        let mut ib = None;
        for i in 0..=SAMPLES {
            let fx = f(x(i));
            if fx < best.1 {
                best = (x(i), fx);
                ib = Some(i);
            }
        }
        // The next bracket: around the best sample, or around `x0` when no sample beats it.
        let w = (hi - lo) / SAMPLES as Real;
        (lo, hi) = match ib {
            Some(i) => (x(i.saturating_sub(1)), x((i + 1).min(SAMPLES))),
            None => ((best.0 - w).max(lo), (best.0 + w).min(hi)),
        };
    }
    let r = 0.618_033_988_749_894_9;
    let (mut a, mut b) = (lo, hi);
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..GOLDEN_ITERS {
        if fc < fd {
            (b, d, fd) = (d, c, fc);
            c = b - r * (b - a);
            fc = f(c);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + r * (b - a);
            fd = f(d);
        }
    }
    for (xc, fx) in [(c, fc), (d, fd)] {
        if fx < best.1 {
            best = (xc, fx);
        }
    }
    best
}

impl Waypoints {
    /// The motion through `points` (`m >= 2` rows of `dof`, row-major: the start, the intermediate
    /// waypoints, the target), starting in `(points[0], qd0, qdd0)` and ending in `(points[m-1], qd1,
    /// qdd1)` (`dof` each), under `limits` (`dof`).
    ///
    /// Errors: [`Error::Shape`] (lengths), [`Error::NonFinite`], [`Error::Invalid`] (limits and boundary
    /// states, as [`StateToState::new`]).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        points: &[Real],
        dof: usize,
        qd0: &[Real],
        qdd0: &[Real],
        qd1: &[Real],
        qdd1: &[Real],
        limits: &[JerkLimits],
        mode: WaypointMode,
    ) -> Result<Self> {
        if dof == 0 || !points.len().is_multiple_of(dof) || points.len() / dof < 2 {
            return Err(Error::Shape {
                what: "waypoints".into(),
                expected: format!("at least 2 rows of {dof} > 0 coordinates"),
                got: format!("{} numbers", points.len()),
            });
        }
        for (what, x) in [("qd0", qd0), ("qdd0", qdd0), ("qd1", qd1), ("qdd1", qdd1)] {
            crate::error::check_vector(what, x, dof)?;
            check_finite(what, x)?;
        }
        if limits.len() != dof {
            return Err(Error::length("limits", dof, limits.len()));
        }
        check_finite("waypoints", points)?;
        let m = points.len() / dof;
        let row = |k: usize| &points[k * dof..(k + 1) * dof];
        // Waypoint states: start, intermediate at rest, target.
        let mut states: Vec<Vec<State>> =
            (0..m).map(|k| (0..dof).map(|i| State { p: row(k)[i], v: 0.0, a: 0.0 }).collect()).collect();
        for i in 0..dof {
            states[0][i].v = qd0[i];
            states[0][i].a = qdd0[i];
            states[m - 1][i].v = qd1[i];
            states[m - 1][i].a = qdd1[i];
        }
        // The stop-at-each plan (errors of the boundary states surface here).
        let mut times = Vec::with_capacity(m - 1);
        for k in 0..m - 1 {
            times.push(StateToState::new(&states[k], &states[k + 1], limits, Synchronize::Time, None)?.duration());
        }
        if mode == WaypointMode::PassThrough && m > 2 {
            optimise(&mut states, &mut times, limits);
        }
        let mut legs = Vec::with_capacity(m - 1);
        let mut starts = Vec::with_capacity(m - 1);
        let mut t = 0.0;
        for k in 0..m - 1 {
            let leg = StateToState::new(&states[k], &states[k + 1], limits, Synchronize::Time, None)?;
            starts.push(t);
            t += leg.duration();
            legs.push(leg);
        }
        let velocities = states[1..m - 1].iter().flat_map(|s| s.iter().map(|x| x.v)).collect();
        Ok(Waypoints { legs, starts, duration: t, dof, velocities })
    }

    /// The legs, one [`StateToState`] per pair of consecutive waypoints.
    pub fn legs(&self) -> &[StateToState] {
        &self.legs
    }

    /// The time (s) at which each leg starts.
    pub fn starts(&self) -> &[Real] {
        &self.starts
    }

    /// The velocities at the intermediate waypoints (`(m - 2) x dof`, row-major; zeros when stopping).
    pub fn velocities(&self) -> &[Real] {
        &self.velocities
    }
}

/// The pass-through search of the module documentation, in place on the intermediate states' velocities.
fn optimise(states: &mut [Vec<State>], times: &mut [Real], limits: &[JerkLimits]) {
    let m = states.len();
    let dof = limits.len();
    // 1. Directions from the stop-at-each legs.
    let dirs: Vec<Vec<Real>> = (1..m - 1)
        .map(|k| {
            (0..dof)
                .map(|i| {
                    let dp = states[k][i].p - states[k - 1][i].p;
                    let dn = states[k + 1][i].p - states[k][i].p;
                    if dp * dn <= 0.0 || times[k - 1] <= 0.0 || times[k] <= 0.0 {
                        0.0
                    } else {
                        dp.signum() * (dp.abs() / times[k - 1]).min(dn.abs() / times[k])
                    }
                })
                .collect()
        })
        .collect();
    let mut total: Real = times.iter().sum();
    for _ in 0..SWEEPS {
        let before = total;
        for k in 1..m - 1 {
            if dirs[k - 1].iter().all(|&u| u == 0.0) {
                continue;
            }
            let current = times[k - 1] + times[k];
            let mut wk = states[k].clone();
            let (prev, next) = (&states[k - 1], &states[k + 1]);
            let mut f = |alpha: Real| {
                for i in 0..dof {
                    wk[i].v = (alpha * dirs[k - 1][i]).clamp(-limits[i].v_max, limits[i].v_max);
                }
                leg_time(prev, &wk, limits) + leg_time(&wk, next, limits)
            };
            let (alpha, fbest) = search(&mut f, 0.0, 3.0, 0.0, current);
            if fbest < current {
                for i in 0..dof {
                    states[k][i].v = (alpha * dirs[k - 1][i]).clamp(-limits[i].v_max, limits[i].v_max);
                }
                refresh(states, times, limits, k);
            }
        }
        // 2. Coordinate descent on each velocity, searched on the legs' lower bound `max_i T_min,i` (one
        //    coordinate re-planned per evaluation), each candidate accepted on the exact synchronised legs.
        for k in 1..m - 1 {
            for i in 0..dof {
                let current = times[k - 1] + times[k];
                let others = |a: &[State], b: &[State]| {
                    (0..dof).filter(|&c| c != i).map(|c| joint_time(c, a[c], b[c], limits[c])).fold(0.0, Real::max)
                };
                let (rest_prev, rest_next) = (others(&states[k - 1], &states[k]), others(&states[k], &states[k + 1]));
                let (prev, next) = (states[k - 1][i], states[k + 1][i]);
                let mut wi = states[k][i];
                let mut f = |v: Real| {
                    wi.v = v;
                    rest_prev.max(joint_time(i, prev, wi, limits[i]))
                        + rest_next.max(joint_time(i, wi, next, limits[i]))
                };
                let v0 = states[k][i].v;
                let f0 = f(v0);
                let vm = limits[i].v_max.min(1e300);
                let (v, fbest) = search(&mut f, -vm, vm, v0, f0);
                if fbest < f0 {
                    let mut wk = states[k].clone();
                    wk[i].v = v;
                    let exact = leg_time(&states[k - 1], &wk, limits) + leg_time(&wk, &states[k + 1], limits);
                    if exact < current {
                        states[k][i].v = v;
                        refresh(states, times, limits, k);
                    }
                }
            }
        }
        total = times.iter().sum();
        if !(total < before * (1.0 - 1e-9)) {
            break;
        }
    }
}

/// Recomputes the durations of the two legs around waypoint `k`.
fn refresh(states: &[Vec<State>], times: &mut [Real], limits: &[JerkLimits], k: usize) {
    times[k - 1] = leg_time(&states[k - 1], &states[k], limits);
    times[k] = leg_time(&states[k], &states[k + 1], limits);
}

impl JointTrajectory for Waypoints {
    fn dof(&self) -> usize {
        self.dof
    }

    fn duration(&self) -> Real {
        self.duration
    }

    fn eval(&self, t: Real, q: &mut [Real], qd: &mut [Real], qdd: &mut [Real]) {
        if t < 0.0 {
            return self.legs[0].eval(t, q, qd, qdd);
        }
        if t >= self.duration {
            let last = self.legs.len() - 1;
            return self.legs[last].eval(t - self.starts[last], q, qd, qdd);
        }
        let k = self.starts[1..].partition_point(|&s| s <= t);
        self.legs[k].eval(t - self.starts[k], q, qd, qdd);
    }
}
