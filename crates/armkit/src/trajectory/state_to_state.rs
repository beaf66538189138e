//! Time-optimal jerk-limited (third-order) motion from any state to any state, per joint, synchronised.
//!
//! One coordinate moves with piecewise-constant jerk `j(t) in {-J, 0, +J}` under `|v| <= V`, `|a| <= A`
//! from `(p0, v0, a0)` to `(p1, v1, a1)`. The profile is built from three pieces (the structure of the
//! seven-phase profiles of Berscheid & Kroeger, "Jerk-limited Real-time Trajectory Generation with
//! Arbitrary Target States", RSS 2021):
//!
//! 1. a *brake* (at most two phases: jerk `-J`, then constant acceleration) when the start state is outside
//!    the limits (`|a0| > A`, or a velocity that will pass `V` however hard one brakes:
//!    `v0 + a0 |a0| / (2 J) > V`); the same two-phase rule as Ruckig's brake pre-trajectory;
//! 2. the minimum-time change of `(v, a)` from the (braked) start to `(vp, 0)`, a *peak* velocity `vp`;
//!    a cruise at `vp` for `tc >= 0`; the minimum-time change from `(vp, 0)` to `(v1, a1)`.
//!
//! Each change of `(v, a)` is the second-order bang-bang transfer with the acceleration bound
//! ([`Transfer`]): jerk `s J` for `ta`, `a = s A` for `th`, jerk `-s J` for `tb`, with
//! `ap^2 = s J (v1 - v0) + (a0^2 + a1^2) / 2` when the peak acceleration `|ap| <= A`.
//! With `g(vp)` the distance of the two changes and `Tn(vp)` their time, the cruise closes the distance
//! `D = p1 - p0`: `tc = (D - g(vp)) / vp >= 0`, and the duration is `T(vp) = Tn(vp) + tc`.
//!
//! - **Minimum time** (step 1): the smallest `T(vp)` over the roots of `g(vp) = D` (no cruise) and
//!   `vp = +-V` (cruise at the velocity limit).
//! - **Given time** (step 2, synchronisation): a `vp` with `T(vp) = T` on the set where `tc >= 0`. The set
//!   of feasible durations of one joint is the image of `T`, a union of intervals: `[T_min, inf)` minus
//!   the *blocked intervals* of Berscheid & Kroeger (sec. IV); [`JointProblem::next_feasible`] jumps over
//!   them, and the synchronised duration is the smallest time feasible for every joint.
//!
//! Limits are met exactly by construction: accelerations are at most `A` (the transfer saturates), the
//! velocity's extremes are `vp` (at most `V`) and the start/target values; jerk is `+-J` or `0`.

use crate::error::{Error, Result};
use crate::math::Real;
use crate::trajectory::JointTrajectory;

/// The most constant-jerk segments one coordinate's profile has: brake (2), change (3), cruise (1), change (3).
pub const MAX_SEGMENTS: usize = 9;

/// How the coordinates of a [`StateToState`] are timed against each other.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Synchronize {
    /// Every coordinate re-planned to end at the slowest one's (feasible) time.
    Time,
    /// As `Time`, and when every boundary state is parallel to the displacement `q1 - q0` (e.g. rest to
    /// rest) one profile scaled per coordinate, so the motion is a straight line in joint space.
    Phase,
    /// Every coordinate on its own minimum time; a finished one continues with its end acceleration held
    /// (a rest when `qd1 = qdd1 = 0`).
    None,
}

/// The limits of one coordinate: `|v| <= v_max`, `|a| <= a_max`, `|j| <= j_max` (all `> 0`; `v_max`,
/// `a_max` may be `inf`, `j_max` must be finite).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JerkLimits {
    /// Velocity limit (rad/s or m/s).
    pub v_max: Real,
    /// Acceleration limit (/s^2).
    pub a_max: Real,
    /// Jerk limit (/s^3).
    pub j_max: Real,
}

/// A kinematic state `(p, v, a)` of one coordinate.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State {
    /// Position (rad or m).
    pub p: Real,
    /// Velocity (/s).
    pub v: Real,
    /// Acceleration (/s^2).
    pub a: Real,
}

impl State {
    /// The state after `dt` seconds of constant jerk `j`: `p + v dt + a dt^2/2 + j dt^3/6`,
    /// `v + a dt + j dt^2/2`, `a + j dt`.
    #[inline]
    pub fn advance(&self, dt: Real, j: Real) -> State {
        State {
            p: self.p + dt * (self.v + dt * (self.a / 2.0 + dt * j / 6.0)),
            v: self.v + dt * (self.a + dt * j / 2.0),
            a: self.a + dt * j,
        }
    }
}

/// One constant-jerk segment: it starts at time `t` in state `start` and has jerk `j`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Segment {
    /// Start time (s, from the start of the profile).
    pub t: Real,
    /// The state at `t`.
    pub start: State,
    /// The jerk on the segment (`-J`, `0` or `+J`).
    pub j: Real,
}

/// The profile of one coordinate: at most [`MAX_SEGMENTS`] constant-jerk segments, then `end`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointProfile {
    segs: [Segment; MAX_SEGMENTS],
    n: usize,
    /// The time (s) at which the last segment ends.
    pub duration: Real,
    /// The state at `duration` (the integrated end of the segments).
    pub end: State,
}

impl JointProfile {
    fn new(start: State) -> Self {
        JointProfile { segs: [Segment::default(); MAX_SEGMENTS], n: 0, duration: 0.0, end: start }
    }

    /// Appends `dt` seconds of jerk `j` (skipped when `dt <= 0`).
    fn push(&mut self, dt: Real, j: Real) {
        if dt > 0.0 && self.n < MAX_SEGMENTS {
            self.segs[self.n] = Segment { t: self.duration, start: self.end, j };
            self.n += 1;
            self.end = self.end.advance(dt, j);
            self.duration += dt;
        }
    }

    /// The segments.
    pub fn segments(&self) -> &[Segment] {
        &self.segs[..self.n]
    }

    /// The state at `t` (s); after `duration` the end acceleration is held (jerk 0), before 0 the start.
    #[inline]
    pub fn eval(&self, t: Real) -> State {
        if self.n == 0 || t <= 0.0 {
            return if self.n == 0 { self.end.advance(t.max(0.0), 0.0) } else { self.segs[0].start };
        }
        if t >= self.duration {
            return self.end.advance(t - self.duration, 0.0);
        }
        let k = self.segs[1..self.n].partition_point(|s| s.t <= t);
        let s = &self.segs[k];
        s.start.advance(t - s.t, s.j)
    }
}

/// The minimum-time second-order change of `(v, a)`: jerk `s J` for `ta`, zero for `th` (at `a = s A`),
/// `-s J` for `tb`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transfer {
    /// `+1` or `-1`: the sign of the first ramp's jerk.
    pub s: Real,
    /// First ramp (s).
    pub ta: Real,
    /// Hold at `s A` (s).
    pub th: Real,
    /// Second ramp (s).
    pub tb: Real,
}

impl Transfer {
    /// The fastest change from `(v0, a0)` to `(v1, a1)` with `|a| <= a_max`, `|j| <= j` (`|a0|, |a1| <= a_max`).
    ///
    /// Without the hold, the extreme acceleration `ap` of the two ramps solves
    /// `2 ap^2 - a0^2 - a1^2 = 2 s j (v1 - v0)` (their areas): `s = +1` with `ap >= max(a0, a1)` (a peak) or
    /// `s = -1` with `ap <= min(a0, a1)` (a trough, positive when both ends are), the shortest of the valid
    /// roots `ap = +-sqrt(...)`. When `|ap| > a_max` the hold lasts
    /// `th = s dv / a_max - (2 a_max^2 - a0^2 - a1^2) / (2 j a_max)`.
    #[inline]
    pub fn new(v0: Real, a0: Real, v1: Real, a1: Real, a_max: Real, j: Real) -> Transfer {
        let dv = v1 - v0;
        let q = 0.5 * (a0 * a0 + a1 * a1);
        let tol = 1e-12 * (1.0 + a0.abs() + a1.abs());
        let mut best: Option<(Transfer, Real)> = None;
        for s in [1.0, -1.0] {
            let r = q + s * j * dv;
            if r < -tol * tol.max(q) {
                continue;
            }
            let root = r.max(0.0).sqrt();
            for ap in [root, -root] {
                let ok = if s > 0.0 { ap >= a0.max(a1) - tol } else { ap <= a0.min(a1) + tol };
                if !ok {
                    continue;
                }
                let tr = if ap.abs() > a_max {
                    let ta = ((a_max - s * a0) / j).max(0.0);
                    let tb = ((a_max - s * a1) / j).max(0.0);
                    let th = (s * dv / a_max - (2.0 * a_max * a_max - 2.0 * q) / (2.0 * j * a_max)).max(0.0);
                    Transfer { s, ta, th, tb }
                } else {
                    Transfer { s, ta: (s * (ap - a0) / j).max(0.0), th: 0.0, tb: (s * (ap - a1) / j).max(0.0) }
                };
                let t = tr.time();
                if best.is_none_or(|(_, bt)| t < bt) {
                    best = Some((tr, t));
                }
            }
        }
        if let Some((tr, _)) = best {
            return tr;
        }
        let up = j * dv + q;
        let (s, ap2) = if up >= 0.0 && up.sqrt() >= a0.max(a1) { (1.0, up) } else { (-1.0, (q - j * dv).max(0.0)) };
        let ap = s * ap2.sqrt();
        Transfer { s, ta: (s * (ap - a0) / j).max(0.0), th: 0.0, tb: (s * (ap - a1) / j).max(0.0) }
    }

    /// One branch of the change: `s` and the sign of the root `ap = +-sqrt(q + s j dv)` chosen (`k = 0..4`:
    /// `s = +1, +1, -1, -1`, root `+, -, +, -`), or `None` when that branch does not exist. The fastest
    /// change is one of them ([`Transfer::new`]); the others are slower ways to the same `(v1, a1)` that
    /// cover other distances.
    #[inline]
    pub fn branch(k: usize, v0: Real, a0: Real, v1: Real, a1: Real, a_max: Real, j: Real) -> Option<Transfer> {
        let s = if k < 2 { 1.0 } else { -1.0 };
        let dv = v1 - v0;
        let q = 0.5 * (a0 * a0 + a1 * a1);
        let tol = 1e-12 * (1.0 + a0.abs() + a1.abs());
        let r = q + s * j * dv;
        if r < -tol * tol.max(q) {
            return None;
        }
        let root = r.max(0.0).sqrt();
        let ap = if k.is_multiple_of(2) { root } else { -root };
        if k % 2 == 1 && root == 0.0 {
            return None;
        }
        let ok = if s > 0.0 { ap >= a0.max(a1) - tol } else { ap <= a0.min(a1) + tol };
        if !ok {
            return None;
        }
        Some(if ap.abs() > a_max {
            let ta = ((a_max - s * a0) / j).max(0.0);
            let tb = ((a_max - s * a1) / j).max(0.0);
            let th = (s * dv / a_max - (2.0 * a_max * a_max - 2.0 * q) / (2.0 * j * a_max)).max(0.0);
            Transfer { s, ta, th, tb }
        } else {
            Transfer { s, ta: (s * (ap - a0) / j).max(0.0), th: 0.0, tb: (s * (ap - a1) / j).max(0.0) }
        })
    }

    /// Total time `ta + th + tb` (s).
    #[inline]
    pub fn time(&self) -> Real {
        self.ta + self.th + self.tb
    }

    /// The distance covered from `(v0, a0)` (the same start as [`Transfer::new`]).
    #[inline]
    fn distance(&self, v0: Real, a0: Real, j: Real) -> Real {
        let s0 = State { p: 0.0, v: v0, a: a0 };
        let s1 = s0.advance(self.ta, self.s * j);
        let s2 = s1.advance(self.th, 0.0);
        s2.advance(self.tb, -self.s * j).p
    }

    fn push_to(&self, prof: &mut JointProfile, j: Real) {
        prof.push(self.ta, self.s * j);
        prof.push(self.th, 0.0);
        prof.push(self.tb, -self.s * j);
    }
}

/// Which family a minimum-time profile belongs to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Plan {
    /// Peak velocity `vp` at zero acceleration (with a cruise when `|vp| = V`).
    Peak(Real),
    /// Branch `k` of the first change ([`Transfer::branch`]) and the junction acceleration `aj` before the
    /// last jerk ramp.
    Ramp(usize, Real),
}

/// One coordinate's problem after the brake: from `start` to `target` under `lim`.
#[derive(Clone, Copy, Debug)]
pub struct JointProblem {
    /// The state the main profile starts from (after the brake).
    start: State,
    target: State,
    lim: JerkLimits,
    /// The brake: up to two `(duration, jerk)` phases from the given start state.
    brake: [(Real, Real); 2],
    brake_time: Real,
    given: State,
    /// Candidate peak velocities: the breakpoints of `g` in `[-V, V]`, sorted, with samples in between.
    grid: [Real; GRID],
    ng: usize,
}

const GRID: usize = 64;
const SAMPLES_PER_PIECE: usize = 3;

impl JointProblem {
    /// Sets up one coordinate: checks the limits and the target, computes the brake and the grid of `vp`.
    ///
    /// Errors: [`Error::Invalid`] (a limit `<= 0` or NaN, `j_max` infinite, a target with `|v1| > V` or
    /// `|a1| > A` or that cannot be reached without passing `V`: `v1 + a1 |a1| / (2 J)` beyond `+-V` when
    /// moving towards it).
    pub fn new(coord: usize, start: State, target: State, lim: JerkLimits) -> Result<JointProblem> {
        let JerkLimits { v_max, a_max, j_max } = lim;
        if !(v_max > 0.0 && a_max > 0.0 && j_max > 0.0 && j_max.is_finite()) {
            return Err(Error::invalid(
                "limits",
                format!("coordinate {coord}: v_max, a_max > 0 and a finite j_max > 0 are needed, got {v_max}, {a_max}, {j_max}"),
            ));
        }
        let (vt, at) = (target.v, target.a);
        let slack = |x: Real| x * (1.0 + 1e-9);
        if vt.abs() > slack(v_max) || at.abs() > slack(a_max) {
            return Err(Error::invalid(
                "target",
                format!(
                    "coordinate {coord}: |qd1| = {} and |qdd1| = {} must be within v_max = {v_max}, a_max = {a_max}",
                    vt.abs(),
                    at.abs()
                ),
            ));
        }
        // The velocity extreme when arriving at a1 with jerk towards it: v1 - a1 |a1| / (2 J).
        let v_arrive = vt - at * at.abs() / (2.0 * j_max);
        if v_arrive.abs() > slack(v_max) {
            return Err(Error::invalid(
                "target",
                format!("coordinate {coord}: arriving at qd1 = {vt} with qdd1 = {at} needs a velocity {v_arrive} beyond v_max = {v_max}"),
            ));
        }
        let (brake, brake_time, after) = brake(start, lim);
        let mut p =
            JointProblem { start: after, target, lim, brake, brake_time, given: start, grid: [0.0; GRID], ng: 0 };
        p.build_grid();
        Ok(p)
    }

    fn transfers(&self, vp: Real) -> (Transfer, Transfer) {
        let JerkLimits { a_max, j_max, .. } = self.lim;
        let h1 = Transfer::new(self.start.v, self.start.a, vp, 0.0, a_max, j_max);
        let h2 = Transfer::new(vp, 0.0, self.target.v, self.target.a, a_max, j_max);
        (h1, h2)
    }

    /// `(Tn(vp), D - g(vp))`: the time of the two changes and the distance left for the cruise.
    #[inline]
    fn halves(&self, vp: Real) -> (Real, Real) {
        let j = self.lim.j_max;
        let (h1, h2) = self.transfers(vp);
        let g = h1.distance(self.start.v, self.start.a, j) + h2.distance(vp, 0.0, j);
        (h1.time() + h2.time(), self.target.p - self.start.p - g)
    }

    /// `T(vp) = Tn + (D - g) / vp`, or `None` where the cruise would be negative.
    #[inline]
    fn duration_at(&self, vp: Real) -> Option<Real> {
        let (tn, rest) = self.halves(vp);
        let scale = self.distance_scale();
        if rest.abs() <= 1e-13 * scale {
            return Some(tn);
        }
        if vp == 0.0 || rest / vp < 0.0 {
            return None;
        }
        Some(tn + rest / vp)
    }

    fn distance_scale(&self) -> Real {
        1.0 + (self.target.p - self.start.p).abs() + self.start.p.abs().max(self.target.p.abs())
    }

    /// The breakpoints of `g` (where a change switches its sign or starts to saturate), `0`, `+-V`,
    /// and samples between them.
    fn build_grid(&mut self) {
        let JerkLimits { v_max, a_max, j_max } = self.lim;
        let (v0, a0, v1, a1) = (self.start.v, self.start.a, self.target.v, self.target.a);
        let vm = if v_max.is_finite() { v_max } else { self.infinite_velocity_bound() };
        let a_sat = if a_max.is_finite() { a_max * a_max } else { Real::INFINITY };
        let mut br = [0.0; 10];
        br[0] = -vm;
        br[1] = vm;
        br[2] = 0.0;
        br[3] = v0 + a0 * a0.abs() / (2.0 * j_max);
        br[4] = v0 + (a_sat - 0.5 * a0 * a0) / j_max;
        br[5] = v0 - (a_sat - 0.5 * a0 * a0) / j_max;
        br[6] = v1 - a1 * a1.abs() / (2.0 * j_max);
        br[7] = v1 - (a_sat - 0.5 * a1 * a1) / j_max;
        br[8] = v1 + (a_sat - 0.5 * a1 * a1) / j_max;
        br[9] = self.start.v;
        let mut nb = 0;
        let mut pts = [0.0; 10];
        for b in br {
            if b.is_finite() && b >= -vm && b <= vm {
                pts[nb] = b;
                nb += 1;
            }
        }
        let pts = &mut pts[..nb];
        pts.sort_unstable_by(|a, b| a.total_cmp(b));
        let mut ng = 0;
        for k in 0..nb {
            if k > 0 && pts[k] - pts[k - 1] <= 1e-15 * vm {
                continue;
            }
            if k > 0 {
                let (lo, hi) = (pts[k - 1], pts[k]);
                for i in 1..=SAMPLES_PER_PIECE {
                    self.grid[ng] = lo + (hi - lo) * (i as Real) / ((SAMPLES_PER_PIECE + 1) as Real);
                    ng += 1;
                }
            }
            self.grid[ng] = pts[k];
            ng += 1;
        }
        self.ng = ng;
    }

    /// Without a velocity limit, a peak velocity beyond which `g(vp)` exceeds any distance of interest.
    fn infinite_velocity_bound(&self) -> Real {
        let JerkLimits { a_max, j_max, .. } = self.lim;
        let d = (self.target.p - self.start.p).abs();
        let vs = self.start.v.abs() + self.target.v.abs() + self.start.a * self.start.a / j_max;
        let a_term = if a_max.is_finite() { (a_max * d).sqrt() + a_max * a_max / j_max } else { 0.0 };
        let j_term = (j_max * d * d).cbrt();
        2.0 * (vs + a_term + j_term + 1.0)
    }

    /// The roots of `D - g(vp)` on the grid, refined by bisection. Returns how many were written.
    fn roots(&self, out: &mut [Real; GRID]) -> usize {
        let mut n = 0;
        let mut prev = (self.grid[0], self.halves(self.grid[0]).1);
        if prev.1 == 0.0 {
            out[n] = prev.0;
            n += 1;
        }
        for &x in &self.grid[1..self.ng] {
            let cur = (x, self.halves(x).1);
            if cur.1 == 0.0 {
                out[n] = x;
                n += 1;
            } else if prev.1 != 0.0 && (prev.1 < 0.0) != (cur.1 < 0.0) {
                out[n] = bisect(|v| self.halves(v).1, prev.0, cur.0, prev.1);
                n += 1;
            }
            prev = cur;
        }
        n
    }

    /// The minimum duration and the profile that reaches it `(T_min, plan)` (step 1): the best of the
    /// peak-velocity family (roots of `g(vp) = D`, cruises at `+-V`) and of the ramp family (below).
    pub fn min_time(&self) -> Result<(Real, Plan)> {
        let mut best: Option<(Real, Plan)> = None;
        let mut consider = |t: Option<Real>, plan: Plan| {
            if let Some(t) = t {
                if best.is_none_or(|(b, _)| t < b) {
                    best = Some((t, plan));
                }
            }
        };
        let mut roots = [0.0; GRID];
        let n = self.roots(&mut roots);
        for &r in &roots[..n] {
            consider(Some(self.halves(r).0), Plan::Peak(r));
        }
        if self.lim.v_max.is_finite() {
            for vp in [self.lim.v_max, -self.lim.v_max] {
                consider(self.duration_at(vp), Plan::Peak(vp));
            }
        }
        self.ramp_candidates(|t, (k, aj)| consider(Some(t), Plan::Ramp(k, aj)));
        best.map(|(t, plan)| (t + self.brake_time, plan)).ok_or_else(|| {
            Error::invalid(
                "state_to_state",
                "no jerk-limited profile found (a numerical failure: please report the inputs)",
            )
        })
    }

    /// The ramp family: a change from the start to `(vj, aj)` (any branch of [`Transfer::branch`]), then
    /// one jerk ramp from `aj` to `a1` (`|a1 - aj| / J` long), with `vj = v1 - (aj + a1) |a1 - aj| / (2 J)`:
    /// the profiles whose middle jerk arc does not pass through zero acceleration (so no peak velocity at
    /// `a = 0` exists, e.g. decelerating all the way in: jerk `-J, +J, -J` with `a > 0` throughout). `aj`
    /// solves `D = d(aj)` per branch; each root whose profile meets the target within the velocity limit is
    /// passed to `f(T, (branch, aj))`.
    fn ramp_candidates(&self, mut f: impl FnMut(Real, (usize, Real))) {
        let JerkLimits { a_max, j_max, .. } = self.lim;
        let bound = if a_max.is_finite() {
            a_max
        } else {
            let (s, t) = (self.start, self.target);
            s.a.abs()
                + t.a.abs()
                + (j_max * (s.v.abs() + t.v.abs() + 1.0)).sqrt() * 2.0
                + (j_max * j_max * (t.p - s.p).abs()).cbrt() * 2.0
        };
        const K: usize = 24;
        let x = |i: usize| -bound + 2.0 * bound * (i as Real) / (K as Real);
        for k in 0..4 {
            let rest = |aj: Real| self.ramp(k, aj).map_or(Real::NAN, |r| r.1);
            let mut prev = (x(0), rest(x(0)));
            for i in 1..=K {
                let cur = (x(i), rest(x(i)));
                let root = if cur.1 == 0.0 {
                    Some(cur.0)
                } else if prev.1 != 0.0 && prev.1.is_finite() && cur.1.is_finite() && (prev.1 < 0.0) != (cur.1 < 0.0) {
                    let r = bisect(
                        |a| {
                            let v = rest(a);
                            if v.is_nan() {
                                prev.1
                            } else {
                                v
                            }
                        },
                        prev.0,
                        cur.0,
                        prev.1,
                    );
                    Some(r)
                } else {
                    None
                };
                if let Some(aj) = root {
                    if let Some(prof) = self.ramp_profile(k, aj) {
                        // The branch may not exist as assumed near its ends (then its end misses the target).
                        let (e, g) = (prof.end, self.target);
                        let tol = 1e-9 * self.distance_scale();
                        let meets = (e.p - g.p).abs() <= tol
                            && (e.v - g.v).abs() <= 1e-9 * (1.0 + g.v.abs())
                            && (e.a - g.a).abs() <= 1e-9 * (1.0 + g.a.abs());
                        if meets && self.within_velocity(&prof) {
                            f(prof.duration - self.brake_time, (k, aj));
                        }
                    }
                }
                prev = cur;
            }
        }
    }

    /// `(T, D - d)` of the ramp-family profile on branch `k` with junction acceleration `aj`.
    fn ramp(&self, k: usize, aj: Real) -> Option<(Real, Real)> {
        let JerkLimits { a_max, j_max, .. } = self.lim;
        let (s, t) = (self.start, self.target);
        let tr = (t.a - aj).abs() / j_max;
        let vj = t.v - 0.5 * (aj + t.a) * tr;
        let h = Transfer::branch(k, s.v, s.a, vj, aj, a_max, j_max)?;
        let d1 = h.distance(s.v, s.a, j_max);
        let jr = if t.a >= aj { j_max } else { -j_max };
        let d2 = State { p: 0.0, v: vj, a: aj }.advance(tr, jr).p;
        Some((h.time() + tr, t.p - s.p - d1 - d2))
    }

    fn ramp_profile(&self, k: usize, aj: Real) -> Option<JointProfile> {
        let JerkLimits { a_max, j_max, .. } = self.lim;
        let (s, t) = (self.start, self.target);
        let mut prof = JointProfile::new(self.given);
        for (dt, jb) in self.brake {
            prof.push(dt, jb);
        }
        let tr = (t.a - aj).abs() / j_max;
        let vj = t.v - 0.5 * (aj + t.a) * tr;
        Transfer::branch(k, s.v, s.a, vj, aj, a_max, j_max)?.push_to(&mut prof, j_max);
        prof.push(tr, if t.a >= aj { j_max } else { -j_max });
        Some(prof)
    }

    /// Whether the velocity stays within `+-V` after the brake (segment ends and interior `a = 0` points).
    fn within_velocity(&self, prof: &JointProfile) -> bool {
        let v_max = self.lim.v_max * (1.0 + 1e-9) + 1e-12;
        let segs = prof.segments();
        let nb = self.brake.iter().filter(|b| b.0 > 0.0).count();
        for (k, seg) in segs.iter().enumerate().skip(nb) {
            let end = segs.get(k + 1).map_or(prof.duration, |x| x.t) - seg.t;
            let e = seg.start.advance(end, seg.j);
            if seg.start.v.abs() > v_max || e.v.abs() > v_max {
                return false;
            }
            if seg.j != 0.0 {
                let tz = -seg.start.a / seg.j;
                if tz > 0.0 && tz < end && seg.start.advance(tz, seg.j).v.abs() > v_max {
                    return false;
                }
            }
        }
        true
    }

    /// The minimum-time profile of [`JointProblem::min_time`].
    pub fn min_profile(&self, plan: Plan) -> JointProfile {
        match plan {
            Plan::Peak(vp) => self.profile(vp, None),
            Plan::Ramp(k, aj) => self.ramp_profile(k, aj).unwrap_or_else(|| self.profile(0.0, None)),
        }
    }

    /// The grid merged with the roots of `D - g`: `(vp, is_root)`, sorted. Between two consecutive nodes
    /// the sign of the cruise `tc` is constant (0 and every root are nodes).
    fn nodes(&self, out: &mut [(Real, bool); 2 * GRID]) -> usize {
        let mut roots = [0.0; GRID];
        let nr = self.roots(&mut roots);
        let (mut i, mut k, mut n) = (0, 0, 0);
        while i < self.ng || k < nr {
            if k >= nr || (i < self.ng && self.grid[i] < roots[k]) {
                out[n] = (self.grid[i], false);
                i += 1;
            } else {
                out[n] = (roots[k], true);
                k += 1;
            }
            n += 1;
        }
        n
    }

    /// `T` at a node: a root has no cruise, `vp = 0` (with distance left) lasts forever.
    fn node_time(&self, x: Real, root: bool) -> Real {
        if root {
            self.halves(x).0
        } else {
            self.duration_at(x).unwrap_or(Real::INFINITY)
        }
    }

    /// A peak velocity `vp` for which the profile lasts exactly `t` (s, including the brake), or `None`
    /// when `t` lies in a blocked interval or below the minimum (step 2).
    pub fn vp_for(&self, t: Real) -> Option<Real> {
        let t = t - self.brake_time;
        if t < 0.0 {
            return None;
        }
        // A motion that needs no cruise distance at vp = 0 (e.g. a zero-length move) waits there.
        let (tn0, rest0) = self.halves(0.0);
        if rest0.abs() <= 1e-13 * self.distance_scale() && tn0 <= t {
            return Some(0.0);
        }
        let mut nodes = [(0.0, false); 2 * GRID];
        let n = self.nodes(&mut nodes);
        let f = |v: Real| self.duration_at(v).unwrap_or(Real::INFINITY) - t;
        for w in nodes[..n].windows(2) {
            let ((a, ra), (b, rb)) = (w[0], w[1]);
            let m = 0.5 * (a + b);
            if !(b > a) {
                continue;
            }
            let Some(tm) = self.duration_at(m) else { continue };
            let (fa, fm, fb) = (self.node_time(a, ra) - t, tm - t, self.node_time(b, rb) - t);
            for (lo, flo, hi, fhi) in [(a, fa, m, fm), (m, fm, b, fb)] {
                if flo == 0.0 {
                    return Some(lo);
                }
                if (flo < 0.0) != (fhi < 0.0) {
                    return Some(if flo.is_finite() { bisect(f, lo, hi, flo) } else { bisect(f, hi, lo, fhi) });
                }
            }
        }
        None
    }

    /// The smallest feasible duration `> t` when `t` (s) is not feasible, with its peak velocity: the
    /// end of the blocked interval that contains `t` (or the minimum, for `t` below it). Each interval
    /// between nodes maps onto an interval of durations whose lower end is found by sampling `T(vp)` and
    /// refining its smallest sample by golden section.
    pub fn next_feasible(&self, t: Real) -> Option<(Real, Real)> {
        let tt = t - self.brake_time;
        let mut best = (Real::INFINITY, 0.0);
        let mut nodes = [(0.0, false); 2 * GRID];
        let n = self.nodes(&mut nodes);
        const K: usize = 16;
        for w in nodes[..n].windows(2) {
            let ((a, ra), (b, rb)) = (w[0], w[1]);
            if !(b > a) || self.duration_at(0.5 * (a + b)).is_none() {
                continue;
            }
            let x = |i: usize| a + (b - a) * (i as Real) / (K as Real);
            let time = |i: usize| match i {
                0 => self.node_time(a, ra),
                K => self.node_time(b, rb),
                _ => self.duration_at(x(i)).unwrap_or(Real::INFINITY),
            };
            let (mut im, mut tmin) = (0, Real::INFINITY);
            for i in 0..=K {
                let ti = time(i);
                if ti < tmin {
                    (im, tmin) = (i, ti);
                }
            }
            let (mut vbest, mut tbest) = (x(im), tmin);
            if im > 0 && im < K {
                let (v, tv) = golden_min(|v| self.duration_at(v).unwrap_or(Real::INFINITY), x(im - 1), x(im + 1));
                if tv < tbest {
                    (vbest, tbest) = (v, tv);
                }
            }
            if tbest > tt && tbest < best.0 {
                best = (tbest, vbest);
            }
        }
        best.0.is_finite().then_some((best.0 + self.brake_time, best.1))
    }

    /// The profile with peak velocity `vp` lasting `t` (s, including the brake); the cruise takes up the
    /// time left.
    pub fn profile(&self, vp: Real, t: Option<Real>) -> JointProfile {
        let j = self.lim.j_max;
        let mut prof = JointProfile::new(self.given);
        for (dt, jb) in self.brake {
            prof.push(dt, jb);
        }
        let (h1, h2) = self.transfers(vp);
        h1.push_to(&mut prof, j);
        let (tn, rest) = self.halves(vp);
        let tc = match t {
            Some(t) => t - self.brake_time - tn,
            None if vp != 0.0 => rest / vp,
            None => 0.0,
        };
        prof.push(tc.max(0.0), 0.0);
        h2.push_to(&mut prof, j);
        prof
    }
}

/// Bisection (Illinois-accelerated regula falsi) for a sign change of `f` on `[a, b]`, `fa = f(a)`.
fn bisect(f: impl Fn(Real) -> Real, mut a: Real, mut b: Real, mut fa: Real) -> Real {
    let mut fb = f(b);
    if fb == 0.0 {
        return b;
    }
    if !fb.is_finite() {
        // Plain bisection while one end is unbounded.
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if m == a || m == b {
                break;
            }
            let fm = f(m);
            if fm == 0.0 {
                return m;
            }
            if (fm < 0.0) == (fa < 0.0) {
                a = m;
                fa = fm;
            } else {
                b = m;
                fb = fm;
                if fb.is_finite() {
                    return bisect(f, a, b, fa);
                }
            }
        }
        return a;
    }
    let mut side = 0;
    for _ in 0..200 {
        let m =
            if fa.is_finite() && fb.is_finite() && fa != fb { (a * fb - b * fa) / (fb - fa) } else { 0.5 * (a + b) };
        let m = if m.is_finite() && (m - a) * (m - b) < 0.0 { m } else { 0.5 * (a + b) };
        if m == a || m == b || (b - a).abs() <= 4.0 * Real::EPSILON * (a.abs().max(b.abs())) {
            return if fa.abs() < fb.abs() { a } else { b };
        }
        let fm = f(m);
        if fm == 0.0 {
            return m;
        }
        if (fm < 0.0) == (fa < 0.0) {
            a = m;
            fa = fm;
            if side == -1 {
                fb /= 2.0;
            }
            side = -1;
        } else {
            b = m;
            fb = fm;
            if side == 1 {
                fa /= 2.0;
            }
            side = 1;
        }
    }
    if fa.abs() < fb.abs() {
        a
    } else {
        b
    }
}

/// The minimum `(x, f(x))` of `f` on `[a, b]` by golden-section search.
fn golden_min(f: impl Fn(Real) -> Real, mut a: Real, mut b: Real) -> (Real, Real) {
    let r = 0.618_033_988_749_894_9;
    let mut c = b - r * (b - a);
    let mut d = a + r * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..80 {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = f(d);
        }
    }
    if fc < fd {
        (c, fc)
    } else {
        (d, fd)
    }
}

/// The brake from a state outside the limits: up to two `(duration, jerk)` phases and the state after.
///
/// With `V`, `A`, `J` the limits and the direction chosen so that the state leaves the limit on the
/// positive side (the negative side is the mirror image):
/// - `a0 > A`: jerk `-J` until `a = A`; if even braking to `a = 0` passes `V` (`v0 + a0^2 / (2 J) > V`)
///   the velocity brake below instead; if the velocity is below `-V` at `a = A`, hold `a = A` until `v = -V`;
/// - velocity brake (`v0 > V`, or `a0 > 0` with `v0 + a0^2 / (2 J) > V`): jerk `-J` until `v = V`, or
///   until `a = -A` and then `a = -A` held until `v = V`.
///
/// (The rule of Ruckig's `BrakeProfile`, Berscheid & Kroeger 2021, sec. V-A.)
pub fn brake(s: State, lim: JerkLimits) -> ([(Real, Real); 2], Real, State) {
    let JerkLimits { v_max, a_max, j_max } = lim;
    let mut out = [(0.0, 0.0); 2];
    let v_zero = |v: Real, a: Real, j: Real| v + a * a / (2.0 * j);
    let (sign, v, a) = if s.a > a_max {
        (1.0, s.v, s.a)
    } else if s.a < -a_max {
        (-1.0, -s.v, -s.a)
    } else if (s.v > v_max && v_zero(s.v, s.a, -j_max) > -v_max) || (s.a > 0.0 && v_zero(s.v, s.a, j_max) > v_max) {
        let (ph, _) = velocity_brake(s.v, s.a, v_max, a_max, j_max);
        return finish(s, ph, 1.0, j_max);
    } else if (s.v < -v_max && v_zero(s.v, s.a, j_max) < v_max) || (s.a < 0.0 && v_zero(s.v, s.a, -j_max) < -v_max) {
        let (ph, _) = velocity_brake(-s.v, -s.a, v_max, a_max, j_max);
        return finish(s, ph, -1.0, j_max);
    } else {
        return (out, 0.0, s);
    };
    // Acceleration brake (mirrored so that a > A).
    let t_to_a = (a - a_max) / j_max;
    let st = State { p: 0.0, v, a };
    if v_zero(v, a, j_max) > v_max {
        let (ph, _) = velocity_brake(v, a, v_max, a_max, j_max);
        return finish(s, ph, sign, j_max);
    }
    let v_at_a = st.advance(t_to_a, -j_max).v;
    out[0] = (t_to_a, -1.0);
    if v_at_a < -v_max {
        // Hold a = A until v = -V (not past the point where braking to a = 0 would pass V).
        let t_to_vmin = (-v_max - v_at_a) / a_max;
        let t_to_vmax = -a_max / (2.0 * j_max) + (v_max - v_at_a) / a_max;
        out[1] = (t_to_vmin.min(t_to_vmax).max(0.0), 0.0);
    }
    finish(s, out, sign, j_max)
}

/// Jerk `-J` until `v = V`, or until `a = -A` then hold until `v = V` (mirrored coordinates).
fn velocity_brake(v0: Real, a0: Real, v_max: Real, a_max: Real, j: Real) -> ([(Real, Real); 2], ()) {
    let mut out = [(0.0, 0.0); 2];
    let t_to_amin = (a0 + a_max) / j;
    // v0 + a0 t - j t^2 / 2 = V  ->  t = a0 / j + sqrt(a0^2 + 2 j (v0 - V)) / j.
    let t_to_vmax = a0 / j + (a0 * a0 + 2.0 * j * (v0 - v_max)).max(0.0).sqrt() / j;
    // ... and the time after which braking back to a = 0 would end below -V.
    let t_to_vmin = a0 / j + (a0 * a0 / 2.0 + j * (v0 + v_max)).max(0.0).sqrt() / j;
    let t_stop = t_to_vmax.min(t_to_vmin);
    if t_to_amin < t_stop {
        let v_at = State { p: 0.0, v: v0, a: a0 }.advance(t_to_amin, -j).v;
        let hold_to_vmax = (v_at - v_max) / a_max;
        let hold_to_vmin = -a_max / (2.0 * j) + (v_at + v_max) / a_max;
        out[0] = (t_to_amin.max(0.0), -1.0);
        out[1] = (hold_to_vmax.min(hold_to_vmin).max(0.0), 0.0);
    } else {
        out[0] = (t_stop.max(0.0), -1.0);
    }
    (out, ())
}

/// Turns mirrored phases (jerk signs `-1` / `0`) into real ones and integrates the state.
fn finish(s: State, ph: [(Real, Real); 2], sign: Real, j: Real) -> ([(Real, Real); 2], Real, State) {
    let mut out = [(0.0, 0.0); 2];
    let mut st = s;
    let mut t = 0.0;
    for (k, (dt, js)) in ph.into_iter().enumerate() {
        let jerk = sign * js * j;
        out[k] = (dt, jerk);
        st = st.advance(dt, jerk);
        t += dt;
    }
    // Snap onto the limits the brake aimed at (rounding of the closed forms).
    (out, t, st)
}

/// A synchronised state-to-state joint trajectory: one [`JointProfile`] per coordinate.
///
/// `eval(t)` for `0 <= t <= duration` follows the profiles (at `t = duration` the target state, exactly);
/// after `duration` it holds the target position at rest; before 0 the start state.
#[derive(Clone, Debug, PartialEq)]
pub struct StateToState {
    profiles: Vec<JointProfile>,
    duration: Real,
    start: Vec<State>,
    target: Vec<State>,
}

impl StateToState {
    /// Plans the motion of every coordinate from `start[i]` to `target[i]` under `limits[i]`.
    ///
    /// With `Synchronize::Time` / `Synchronize::Phase` every coordinate ends at the smallest duration `T >=
    /// min_duration` that is at least each coordinate's minimum and outside each one's blocked intervals;
    /// with `Synchronize::None` each coordinate takes its own minimum time (`min_duration` still applies to each).
    ///
    /// Errors: [`Error::Shape`] (lengths differ), [`Error::NonFinite`] (a NaN or infinite state),
    /// [`Error::Invalid`] (limits, target states out of the limits; see [`JointProblem::new`]).
    pub fn new(
        start: &[State],
        target: &[State],
        limits: &[JerkLimits],
        sync: Synchronize,
        min_duration: Option<Real>,
    ) -> Result<Self> {
        let n = start.len();
        if target.len() != n || limits.len() != n || n == 0 {
            return Err(Error::Shape {
                what: "state_to_state".into(),
                expected: format!("as many targets and limits as start coordinates ({n} > 0)"),
                got: format!("{} targets, {} limits", target.len(), limits.len()),
            });
        }
        for (what, states) in [("start state", start), ("target state", target)] {
            for (i, s) in states.iter().enumerate() {
                if !(s.p.is_finite() && s.v.is_finite() && s.a.is_finite()) {
                    return Err(Error::NonFinite { what: what.into(), index: i });
                }
            }
        }
        if let Some(d) = min_duration {
            if !(d.is_finite() && d >= 0.0) {
                return Err(Error::invalid("duration", format!("must be finite and >= 0, got {d}")));
            }
        }
        let problems =
            (0..n).map(|i| JointProblem::new(i, start[i], target[i], limits[i])).collect::<Result<Vec<_>>>()?;
        let mins = problems.iter().map(|p| p.min_time()).collect::<Result<Vec<_>>>()?;
        let floor = min_duration.unwrap_or(0.0);
        let profiles = match sync {
            Synchronize::None => problems
                .iter()
                .zip(&mins)
                .map(|(p, &(tmin, plan))| synced(p, tmin, plan, floor))
                .collect::<Result<Vec<_>>>()?,
            Synchronize::Phase => match phase_profiles(&problems, start, target, limits, floor) {
                Some(ph) => ph,
                None => plan_synced(&problems, &mins, floor)?,
            },
            Synchronize::Time => plan_synced(&problems, &mins, floor)?,
        };
        let duration = profiles.iter().map(|p| p.duration).fold(0.0, Real::max);
        Ok(StateToState { profiles, duration, start: start.to_vec(), target: target.to_vec() })
    }

    /// The profile of each coordinate.
    pub fn profiles(&self) -> &[JointProfile] {
        &self.profiles
    }

    /// The target state of each coordinate.
    pub fn target(&self) -> &[State] {
        &self.target
    }

    /// The start state of each coordinate.
    pub fn start(&self) -> &[State] {
        &self.start
    }
}

fn at_min(t: Real, tmin: Real) -> bool {
    t <= tmin * (1.0 + 1e-12) + 1e-15
}

/// The profile of one coordinate lasting `t` (s), or its minimum-time one when `t` is (numerically) its
/// minimum.
fn synced(p: &JointProblem, tmin: Real, plan: Plan, t: Real) -> Result<JointProfile> {
    if at_min(t, tmin) {
        return Ok(p.min_profile(plan));
    }
    if let Some(vp) = p.vp_for(t) {
        return Ok(p.profile(vp, Some(t)));
    }
    match p.next_feasible(t) {
        Some((tn, vp)) if tn <= t * (1.0 + 1e-12) => Ok(p.profile(vp, Some(t))),
        _ => Err(Error::invalid(
            "state_to_state",
            format!("no profile of duration {t} s (inside a blocked interval: a numerical failure, please report the inputs)"),
        )),
    }
}

/// Every coordinate's profile at the smallest duration `>= floor` feasible for all of them: starting at
/// the largest minimum, a coordinate for which the duration is blocked moves it to the end of its blocked
/// interval, until no coordinate objects.
fn plan_synced(problems: &[JointProblem], mins: &[(Real, Plan)], floor: Real) -> Result<Vec<JointProfile>> {
    let mut t = mins.iter().map(|m| m.0).fold(floor, Real::max);
    let mut chosen: Vec<Option<(Real, Real)>> = vec![None; problems.len()];
    let mut settled = false;
    for _ in 0..4 * problems.len() + 4 {
        let mut moved = false;
        for (j, (p, &(tmin, _))) in problems.iter().zip(mins).enumerate() {
            if at_min(t, tmin) || chosen[j].is_some_and(|c| c.0 == t) {
                continue;
            }
            if let Some(vp) = p.vp_for(t) {
                chosen[j] = Some((t, vp));
                continue;
            }
            let (tn, vp) = p.next_feasible(t).ok_or_else(|| {
                Error::invalid(
                    "state_to_state",
                    format!("coordinate {j}: no feasible duration after {t} s (please report the inputs)"),
                )
            })?;
            chosen[j] = Some((tn, vp));
            if tn > t {
                t = tn;
                moved = true;
            }
        }
        if !moved {
            settled = true;
            break;
        }
    }
    if !settled {
        return Err(Error::invalid(
            "state_to_state",
            "no common duration found for the coordinates (please report the inputs)",
        ));
    }
    problems
        .iter()
        .zip(mins)
        .zip(&chosen)
        .map(|((p, &(tmin, plan)), c)| match c {
            _ if at_min(t, tmin) => Ok(p.min_profile(plan)),
            Some((tc, vp)) if *tc == t => Ok(p.profile(*vp, Some(t))),
            _ => synced(p, tmin, plan, t),
        })
        .collect()
}

/// Phase synchronisation: when every boundary state is a multiple of the displacement (`v0_i = r_i v0`,
/// ...), one normalised profile of `s` from 0 to 1 scaled by `q1_i - q0_i`, timed to `t`.
fn phase_profiles(
    problems: &[JointProblem],
    start: &[State],
    target: &[State],
    limits: &[JerkLimits],
    floor: Real,
) -> Option<Vec<JointProfile>> {
    if problems.iter().any(|p| p.brake_time > 0.0) {
        return None;
    }
    let h: Vec<Real> = start.iter().zip(target).map(|(s, g)| g.p - s.p).collect();
    let k = (0..h.len()).max_by(|&a, &b| h[a].abs().total_cmp(&h[b].abs()))?;
    if h[k] == 0.0 {
        return None;
    }
    // Normalised boundary states: x_i = h_i * x_ref, checked for every coordinate.
    let sv0 = start[k].v / h[k];
    let sa0 = start[k].a / h[k];
    let sv1 = target[k].v / h[k];
    let sa1 = target[k].a / h[k];
    let close = |x: Real, y: Real| (x - y).abs() <= 1e-12 * (1.0 + x.abs().max(y.abs()));
    for i in 0..h.len() {
        if !(close(start[i].v, h[i] * sv0)
            && close(start[i].a, h[i] * sa0)
            && close(target[i].v, h[i] * sv1)
            && close(target[i].a, h[i] * sa1))
        {
            return None;
        }
    }
    // The path parameter's limits: the tightest of lim_i / |h_i|.
    let mut lim = JerkLimits { v_max: Real::INFINITY, a_max: Real::INFINITY, j_max: Real::INFINITY };
    for (i, l) in limits.iter().enumerate() {
        if h[i] != 0.0 {
            lim.v_max = lim.v_max.min(l.v_max / h[i].abs());
            lim.a_max = lim.a_max.min(l.a_max / h[i].abs());
            lim.j_max = lim.j_max.min(l.j_max / h[i].abs());
        }
    }
    let s0 = State { p: 0.0, v: sv0, a: sa0 };
    let s1 = State { p: 1.0, v: sv1, a: sa1 };
    let path = JointProblem::new(0, s0, s1, lim).ok()?;
    let (tmin, plan) = path.min_time().ok()?;
    let ps = synced(&path, tmin, plan, floor.max(tmin)).ok()?;
    let mut out = Vec::with_capacity(h.len());
    for i in 0..h.len() {
        let mut prof = JointProfile::new(start[i]);
        for s in ps.segments() {
            let dt = next_break(&ps, s);
            prof.push(dt, h[i] * s.j);
        }
        out.push(prof);
    }
    Some(out)
}

fn next_break(p: &JointProfile, s: &Segment) -> Real {
    let segs = p.segments();
    let k = segs.iter().position(|x| x.t == s.t).unwrap_or(0);
    if k + 1 < segs.len() {
        segs[k + 1].t - s.t
    } else {
        p.duration - s.t
    }
}

impl JointTrajectory for StateToState {
    fn dof(&self) -> usize {
        self.profiles.len()
    }

    fn duration(&self) -> Real {
        self.duration
    }

    fn eval(&self, t: Real, q: &mut [Real], qd: &mut [Real], qdd: &mut [Real]) {
        for (i, p) in self.profiles.iter().enumerate() {
            let s = if t > self.duration {
                State { p: p.eval(self.duration).p, v: 0.0, a: 0.0 }
            } else if t < 0.0 {
                self.start[i]
            } else {
                p.eval(t)
            };
            q[i] = s.p;
            qd[i] = s.v;
            qdd[i] = s.a;
        }
    }
}
