//! Online trajectory generation in the loop: [`TargetFollower`], a [`Controller`] that re-plans a
//! time-optimal jerk-limited motion ([`StateToState`]) from its *current reference state* whenever its
//! target changes, and feeds the sample `(q_d, qd_d, qdd_d)` to an inner joint-space law each step.
//!
//! Targets come from a schedule (`(t_k, q_k, qd_k)`, applied at the first step with `t >= t_k`) and from a
//! [`TargetMailbox`] that any thread may write while a simulation runs: a sequence lock (Lamport's
//! seqlock: the writer makes the counter odd, stores the numbers, makes it even again; the reader keeps a
//! copy only when it read the same even counter before and after). The loop never waits: a target being
//! written while a step reads is taken at the next step.
//!
//! Because every re-plan starts from the reference state `(p, v, a)` at that instant, which the previous
//! plan kept within the limits, the reference is continuous in `(q, qd, qdd)` across a target change and
//! satisfies `|qd_d| <= v_max`, `|qdd_d| <= a_max`, `|jerk| <= j_max` throughout (jerk piecewise constant).
//! After a plan ends the reference holds the target's velocity (`q_d = q1 + qd1 (t - T)`, a moving
//! target); a target at rest is held at rest.

use std::sync::atomic::{fence, AtomicU64, Ordering};
use std::sync::Arc;

use crate::control::{ControlInput, Controller, Diagnostics};
use crate::error::{check_finite, check_vector, Error, Result};
use crate::math::Real;
use crate::trajectory::state_to_state::{JerkLimits, State, StateToState, Synchronize};

/// A target mailbox shared (by `Arc`) between a [`TargetFollower`] and the threads that set its target.
///
/// `post` and the follower's read never block each other (see the module documentation).
#[derive(Debug)]
pub struct TargetMailbox {
    /// Even: a complete target (`seq / 2` targets posted so far); odd: a write in progress.
    seq: AtomicU64,
    /// `[q (nq); qd (nq)]` as `f64` bits.
    slots: Box<[AtomicU64]>,
    /// `v_max` per coordinate (a target velocity beyond it is refused at `post`).
    v_max: Box<[Real]>,
    /// The time `t` (s) of the follower's last step, as `f64` bits.
    time: AtomicU64,
    /// How many plans the follower has made.
    replans: AtomicU64,
}

impl TargetMailbox {
    fn new(v_max: &[Real]) -> Self {
        let n = v_max.len();
        TargetMailbox {
            seq: AtomicU64::new(0),
            slots: (0..2 * n).map(|_| AtomicU64::new(0)).collect(),
            v_max: v_max.into(),
            time: AtomicU64::new(Real::NAN.to_bits()),
            replans: AtomicU64::new(0),
        }
    }

    /// Number of coordinates.
    pub fn nq(&self) -> usize {
        self.v_max.len()
    }

    /// Posts the target `(q, qd)` (`nq` each; rad or m, per s): the follower re-plans towards it at its
    /// next step. Errors: `Error::Shape` (lengths), `Error::NonFinite`, `Error::Invalid` for
    /// `|qd_i| > v_max_i`. Never waits on the follower; concurrent writers take turns (a writer spins only
    /// while another writer stores its `2 nq` numbers).
    pub fn post(&self, q: &[Real], qd: &[Real]) -> Result<()> {
        let n = self.nq();
        check_vector("target q", q, n)?;
        check_vector("target qd", qd, n)?;
        check_finite("target q", q)?;
        check_finite("target qd", qd)?;
        if let Some(i) = (0..n).find(|&i| qd[i].abs() > self.v_max[i]) {
            return Err(Error::invalid(
                "target qd",
                format!("coordinate {i}: |qd| = {} is beyond v_max = {}", qd[i].abs(), self.v_max[i]),
            ));
        }
        // Writer: even -> odd (exclusive), store, odd -> even.
        let s = loop {
            let s = self.seq.load(Ordering::Relaxed);
            if s.is_multiple_of(2)
                && self.seq.compare_exchange_weak(s, s + 1, Ordering::Acquire, Ordering::Relaxed).is_ok()
            {
                break s;
            }
            std::hint::spin_loop();
        };
        for (slot, &x) in self.slots.iter().zip(q.iter().chain(qd)) {
            slot.store(x.to_bits(), Ordering::Relaxed);
        }
        self.seq.store(s + 2, Ordering::Release);
        Ok(())
    }

    /// Reads a target newer than the one numbered `seen` into `q`, `qd` and returns its number, or `None`
    /// (nothing new, or a write in progress: try again at the next step).
    fn read(&self, seen: u64, q: &mut [Real], qd: &mut [Real]) -> Option<u64> {
        let s1 = self.seq.load(Ordering::Acquire);
        if !s1.is_multiple_of(2) || s1 <= seen {
            return None;
        }
        let n = self.nq();
        for (k, slot) in self.slots.iter().enumerate() {
            let x = Real::from_bits(slot.load(Ordering::Relaxed));
            if k < n {
                q[k] = x;
            } else {
                qd[k - n] = x;
            }
        }
        fence(Ordering::Acquire);
        (self.seq.load(Ordering::Relaxed) == s1).then_some(s1)
    }

    /// How many targets have been posted.
    pub fn posted(&self) -> u64 {
        self.seq.load(Ordering::Acquire) / 2
    }

    /// The time (s) of the follower's last step (NaN before the first).
    pub fn time(&self) -> Real {
        Real::from_bits(self.time.load(Ordering::Acquire))
    }

    /// How many plans the follower has made (one per applied target).
    pub fn replans(&self) -> u64 {
        self.replans.load(Ordering::Acquire)
    }
}

/// A target applied at a given time.
#[derive(Clone, Debug, PartialEq)]
pub struct ScheduledTarget {
    /// The time (s) from which it applies.
    pub t: Real,
    /// The target configuration (`nq`).
    pub q: Vec<Real>,
    /// The target velocity (`nq`, within `v_max`).
    pub qd: Vec<Real>,
}

/// The current plan: a [`StateToState`] started at time `t0`.
#[derive(Clone, Debug)]
struct Plan {
    t0: Real,
    traj: StateToState,
}

/// A reference source around a joint-space law: `tau = inner(t, q, qd)` with the inner law's reference set
/// each step to the sample of a jerk-limited plan towards the latest target (see the module documentation).
///
/// `diagnostics()`: `reference = [q_d; qd_d; qdd_d]` (`3 nq`), `error = q_d - q` (`nq`, the inner law's).
/// `state()`: `[started, has_plan, t0, next_scheduled, seen, hold (3 nq: p, v, a), plan start (3 nq),
/// plan target (3 nq)]` followed by the inner law's state. Cloning shares the mailbox.
#[derive(Clone, Debug)]
pub struct TargetFollower {
    inner: Box<dyn Controller>,
    limits: Vec<JerkLimits>,
    mailbox: Arc<TargetMailbox>,
    schedule: Vec<ScheduledTarget>,
    initial: Option<Vec<Real>>,
    started: bool,
    next_scheduled: usize,
    seen: u64,
    hold: Vec<State>,
    plan: Option<Plan>,
    /// `[q_d; qd_d; qdd_d]` of the last step.
    sample: Vec<Real>,
    /// Target read from the mailbox: `[q; qd]`.
    incoming: Vec<Real>,
}

/// Number of leading scalars of [`TargetFollower::state`] before the `9 nq` states.
const HEADER: usize = 5;

impl TargetFollower {
    /// A follower feeding `inner` (a joint-space law of `nq = limits.len()` coordinates; its own reference is
    /// replaced), with per-coordinate `limits`, a `schedule` of targets (sorted here by time) and the
    /// configuration `q0` (`nq`) held before the first target (`None`: the measured `q` of the first step,
    /// at rest).
    ///
    /// Errors: `Error::Invalid` for limits that are not `> 0` with a finite `j_max`, an `inner` law that
    /// takes no joint reference, a scheduled time that is not finite or a scheduled velocity beyond
    /// `v_max`; `Error::Shape` / `Error::NonFinite` for bad vectors.
    pub fn new(
        mut inner: Box<dyn Controller>,
        limits: Vec<JerkLimits>,
        mut schedule: Vec<ScheduledTarget>,
        q0: Option<Vec<Real>>,
    ) -> Result<Self> {
        let n = inner.nq();
        if limits.len() != n {
            return Err(Error::length("limits", n, limits.len()));
        }
        for (i, l) in limits.iter().enumerate() {
            if !(l.v_max > 0.0 && l.a_max > 0.0 && l.j_max > 0.0 && l.j_max.is_finite()) {
                return Err(Error::invalid(
                    "limits",
                    format!("coordinate {i}: v_max, a_max > 0 and a finite j_max > 0 are needed"),
                ));
            }
        }
        if let Some(q0) = &q0 {
            check_vector("q0", q0, n)?;
            check_finite("q0", q0)?;
        }
        let zeros = vec![0.0; n];
        inner.set_joint_reference(q0.as_deref().unwrap_or(&zeros), &zeros, &zeros)?;
        let v_max: Vec<Real> = limits.iter().map(|l| l.v_max).collect();
        for s in &schedule {
            if !s.t.is_finite() {
                return Err(Error::invalid("schedule", format!("times must be finite, got {}", s.t)));
            }
            check_vector("schedule q", &s.q, n)?;
            check_vector("schedule qd", &s.qd, n)?;
            check_finite("schedule q", &s.q)?;
            check_finite("schedule qd", &s.qd)?;
            if let Some(i) = (0..n).find(|&i| s.qd[i].abs() > v_max[i]) {
                return Err(Error::invalid("schedule qd", format!("coordinate {i}: |qd| beyond v_max at t = {}", s.t)));
            }
        }
        schedule.sort_by(|a, b| a.t.total_cmp(&b.t));
        Ok(TargetFollower {
            inner,
            mailbox: Arc::new(TargetMailbox::new(&v_max)),
            limits,
            schedule,
            initial: q0,
            started: false,
            next_scheduled: 0,
            seen: 0,
            hold: vec![State::default(); n],
            plan: None,
            sample: vec![0.0; 3 * n],
            incoming: vec![0.0; 2 * n],
        })
    }

    /// The mailbox through which other threads set the target ([`TargetMailbox::post`]).
    pub fn mailbox(&self) -> &Arc<TargetMailbox> {
        &self.mailbox
    }

    /// The inner joint-space law.
    pub fn inner(&self) -> &dyn Controller {
        &*self.inner
    }

    /// The reference state of coordinate `i` at time `t` (s): the plan's, or the hold before any plan.
    fn reference_state(&self, i: usize, t: Real) -> State {
        match &self.plan {
            Some(p) => p.traj.profiles()[i].eval(t - p.t0),
            None => self.hold[i],
        }
    }

    /// Plans from the reference state at `t` to the target `[q; qd]` in `self.incoming`. Allocates (a new
    /// plan): once per target change, not per step.
    fn replan(&mut self, t: Real) -> Result<()> {
        let n = self.limits.len();
        let start: Vec<State> = (0..n).map(|i| self.reference_state(i, t)).collect();
        let target: Vec<State> =
            (0..n).map(|i| State { p: self.incoming[i], v: self.incoming[n + i], a: 0.0 }).collect();
        // The reference state is within the limits up to rounding: clamp it so that no brake is planned.
        let start: Vec<State> = start
            .iter()
            .zip(&self.limits)
            .map(|(s, l)| State { p: s.p, v: s.v.clamp(-l.v_max, l.v_max), a: s.a.clamp(-l.a_max, l.a_max) })
            .collect();
        let traj = StateToState::new(&start, &target, &self.limits, Synchronize::Time, None)?;
        self.plan = Some(Plan { t0: t, traj });
        self.mailbox.replans.fetch_add(1, Ordering::AcqRel);
        Ok(())
    }
}

impl Controller for TargetFollower {
    fn name(&self) -> &'static str {
        "TargetFollower"
    }
    fn nq(&self) -> usize {
        self.limits.len()
    }
    fn compute(&mut self, input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()> {
        let n = self.limits.len();
        check_vector("q", input.q, n)?;
        if !self.started {
            // Before any target: hold q0 (or the first measured q) at rest.
            for i in 0..n {
                let p = self.initial.as_ref().map_or(input.q[i], |q0| q0[i]);
                self.hold[i] = State { p, v: 0.0, a: 0.0 };
            }
            self.started = true;
        }
        // The latest scheduled target that is due, then a newer posted one.
        let mut changed = false;
        while self.next_scheduled < self.schedule.len() && self.schedule[self.next_scheduled].t <= input.t {
            let s = &self.schedule[self.next_scheduled];
            self.incoming[..n].copy_from_slice(&s.q);
            self.incoming[n..].copy_from_slice(&s.qd);
            self.next_scheduled += 1;
            changed = true;
        }
        if changed {
            self.replan(input.t)?;
        }
        let (q, qd) = self.incoming.split_at_mut(n);
        if let Some(s) = self.mailbox.read(self.seen, q, qd) {
            self.seen = s;
            self.replan(input.t)?;
        }
        // The reference sample (q_d, qd_d, qdd_d) at t.
        for i in 0..n {
            let s = self.reference_state(i, input.t);
            self.sample[i] = s.p;
            self.sample[n + i] = s.v;
            self.sample[2 * n + i] = s.a;
        }
        let (q_d, rest) = self.sample.split_at(n);
        let (qd_d, qdd_d) = rest.split_at(n);
        self.inner.set_joint_reference(q_d, qd_d, qdd_d)?;
        self.inner.compute(input, tau)?;
        self.mailbox.time.store(input.t.to_bits(), Ordering::Release);
        Ok(())
    }
    fn reset(&mut self) {
        self.inner.reset();
        self.started = false;
        self.next_scheduled = 0;
        self.seen = 0;
        self.plan = None;
    }
    fn state(&self) -> Vec<Real> {
        let n = self.limits.len();
        let mut out = vec![
            Real::from(u8::from(self.started)),
            Real::from(u8::from(self.plan.is_some())),
            self.plan.as_ref().map_or(0.0, |p| p.t0),
            self.next_scheduled as Real,
            self.seen as Real,
        ];
        let push = |out: &mut Vec<Real>, s: &[State]| {
            out.extend(s.iter().map(|x| x.p));
            out.extend(s.iter().map(|x| x.v));
            out.extend(s.iter().map(|x| x.a));
        };
        push(&mut out, &self.hold);
        match &self.plan {
            Some(p) => {
                push(&mut out, p.traj.start());
                push(&mut out, p.traj.target());
            }
            None => out.extend(std::iter::repeat_n(0.0, 6 * n)),
        }
        out.extend(self.inner.state());
        out
    }
    fn set_state(&mut self, state: &[Real]) -> Result<()> {
        let n = self.limits.len();
        let own = HEADER + 9 * n;
        if state.len() < own {
            return Err(Error::length("TargetFollower state", own, state.len()));
        }
        check_finite("TargetFollower state", &state[..own])?;
        let states = |k: usize| -> Vec<State> {
            let b = HEADER + 3 * n * k;
            (0..n).map(|i| State { p: state[b + i], v: state[b + n + i], a: state[b + 2 * n + i] }).collect()
        };
        let plan = if state[1] != 0.0 {
            let traj = StateToState::new(&states(1), &states(2), &self.limits, Synchronize::Time, None)?;
            Some(Plan { t0: state[2], traj })
        } else {
            None
        };
        self.inner.set_state(&state[own..])?;
        self.started = state[0] != 0.0;
        self.plan = plan;
        self.next_scheduled = (state[3].max(0.0) as usize).min(self.schedule.len());
        // A fresh mailbox (after unpickling) starts at 0: never wait for a number it will not reach.
        self.seen = (state[4].max(0.0) as u64).min(self.mailbox.seq.load(Ordering::Acquire) & !1);
        self.hold = states(0);
        Ok(())
    }
    fn diagnostics(&self) -> Diagnostics<'_> {
        Diagnostics { reference: &self.sample, error: self.inner.diagnostics().error, ..Diagnostics::default() }
    }
}
