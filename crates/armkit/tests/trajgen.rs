//! Time-optimal jerk-limited state-to-state motion and path retiming: closed forms, the limits on the
//! segments themselves (analytic extremes), boundary states, and allocation-free evaluation.
//! (Ruckig and TOPP-RA, the independent oracles, are compared from Python: python/tests/test_trajgen.py,
//! test_retime.py.)

mod common;

use std::sync::{Arc, Mutex};

use common::alloc::{allocations, Counting};

use armkit::trajectory::state_to_state::brake;
use armkit::trajectory::{
    retime, spline, JerkLimits, JointTrajectory, RetimeLimits, SplineKind, State, StateToState, Synchronize,
};

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The allocation counter is process-wide: the tests of this crate run one at a time so that
/// `eval_allocates_nothing` counts only its own allocations (the others allocate while planning).
static SERIAL: Mutex<()> = Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

fn plan(s: State, g: State, l: JerkLimits) -> StateToState {
    StateToState::new(&[s], &[g], &[l], Synchronize::Time, None).unwrap()
}

#[test]
fn rest_to_rest_closed_forms() {
    let _serial = serial();
    let l = JerkLimits { v_max: 1.0, a_max: 2.0, j_max: 10.0 };
    // Every limit reached: T = D / V + V / A + A / J.
    let t = plan(State::default(), State { p: 5.0, ..State::default() }, l);
    assert!((t.duration() - (5.0 + 0.5 + 0.2)).abs() < 1e-12);
    // Only the jerk limit (A, V never reached): T = 2 (4 D / J)^(1/3) ... for D small: vp = J t1^2, D = 2 J t1^3.
    let d = 1e-3;
    let t1 = (d / (2.0 * l.j_max)).cbrt();
    let t = plan(State::default(), State { p: d, ..State::default() }, l);
    assert!((t.duration() - 4.0 * t1).abs() < 1e-12, "{} vs {}", t.duration(), 4.0 * t1);
}

#[test]
fn limits_and_boundary_states_on_the_segments() {
    let _serial = serial();
    // The contract (state_to_state.rs, module docs and `brake`): when the start state is outside the limits
    // (|a0| > A, or a velocity that passes V however hard one brakes: |v0 + a0 |a0| / (2 J)| > V), a brake
    // comes first and may exceed V / A, but no more than the start state forces; from the brake's end on
    // every limit holds. The start states below have |v0| <= 0.9 V and |a0| <= 0.9 A, yet some of them
    // (large |a0|, small J) must pass V: e.g. v0 = 0.064, a0 = -3.38, J = 5.12 reaches v = -1.05 < -V = -0.66
    // at best (Ruckig's trajectory for that case has the same brake, 1.0480 s, and the same minimum).
    let mut seed = 7u64;
    let mut rnd = move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((seed >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut braked = 0;
    for _ in 0..2000 {
        let l = JerkLimits { v_max: 1.5 + rnd(), a_max: 3.0 + 2.0 * rnd(), j_max: 20.0 + 15.0 * rnd() };
        let s = State { p: 2.0 * rnd(), v: 0.9 * l.v_max * rnd(), a: 0.9 * l.a_max * rnd() };
        let g = State { p: 2.0 * rnd(), v: 0.5 * l.v_max * rnd(), a: 0.0 };
        let t = plan(s, g, l);
        let p = &t.profiles()[0];
        // The velocity at which the hardest brake (jerk towards a = 0) levels off.
        let v_level = s.v + s.a * s.a.abs() / (2.0 * l.j_max);
        let outside = s.a.abs() > l.a_max || s.v.abs() > l.v_max || v_level.abs() > l.v_max;
        let (phases, brake_time, _) = brake(s, l);
        assert_eq!(brake_time > 0.0, outside, "a brake exactly when the start is outside: {s:?} {l:?}");
        braked += usize::from(outside);
        // Inside the brake: only as far beyond the limits as the start state forces.
        let (v_lim, a_lim) = if outside {
            (l.v_max.max(v_level.abs()).max(s.v.abs()), l.a_max.max(s.a.abs()))
        } else {
            (l.v_max, l.a_max)
        };
        let segs = p.segments();
        let nb = phases.iter().filter(|ph| ph.0 > 0.0).count();
        for (seg, ph) in segs.iter().zip(phases.iter().filter(|ph| ph.0 > 0.0)) {
            assert_eq!(seg.j, ph.1, "the profile starts with the brake");
        }
        for (k, seg) in segs.iter().enumerate() {
            let in_brake = k < nb;
            let (vl, al) = if in_brake { (v_lim, a_lim) } else { (l.v_max, l.a_max) };
            assert!(seg.j.abs() <= l.j_max * (1.0 + 1e-12));
            // a is linear in a segment; v is extreme at its ends or where a = 0.
            let end = segs.get(k + 1).map_or(p.duration, |x| x.t);
            let e = seg.start.advance(end - seg.t, seg.j);
            for x in [seg.start, e] {
                assert!(x.a.abs() <= al * (1.0 + 1e-9), "segment {k}: |{}| > {al}", x.a);
                assert!(x.v.abs() <= vl * (1.0 + 1e-9), "segment {k}: |{}| > {vl}", x.v);
            }
            if seg.j != 0.0 {
                let tz = -seg.start.a / seg.j;
                if tz > 0.0 && seg.t + tz < end {
                    let v = seg.start.advance(tz, seg.j).v;
                    assert!(v.abs() <= vl * (1.0 + 1e-9), "segment {k} (brake: {in_brake}): |{v}| > {vl}");
                }
            }
        }
        // The brake ends within the limits (the next segment's start, or the end).
        let after = segs.get(nb).map_or(p.end, |x| x.start);
        assert!(after.v.abs() <= l.v_max * (1.0 + 1e-9) && after.a.abs() <= l.a_max * (1.0 + 1e-9), "{after:?}");
        let e = p.end;
        assert!((e.p - g.p).abs() < 1e-9 && (e.v - g.v).abs() < 1e-9 && e.a.abs() < 1e-9, "{e:?} vs {g:?}");
    }
    // The seeded cases do exercise the brake.
    assert!(braked > 0);
}

#[test]
fn synchronised_joints_share_the_duration_and_meet_their_targets() {
    let _serial = serial();
    let l = [
        JerkLimits { v_max: 1.0, a_max: 1.0, j_max: 1.0 },
        JerkLimits { v_max: 2.0, a_max: 2.0, j_max: 5.0 },
        JerkLimits { v_max: 0.5, a_max: 3.0, j_max: 8.0 },
    ];
    let s = [State { p: 0.0, v: 0.5, a: 0.0 }, State { p: 1.0, v: -1.5, a: 1.0 }, State { p: 0.0, v: 0.0, a: 0.0 }];
    let g = [State { p: 1.0, v: 0.0, a: 0.0 }, State { p: 1.0, v: 0.0, a: 0.0 }, State { p: -0.2, v: 0.1, a: 0.0 }];
    let t = StateToState::new(&s, &g, &l, Synchronize::Time, None).unwrap();
    for (p, g) in t.profiles().iter().zip(&g) {
        assert!((p.duration - t.duration()).abs() < 1e-9 * t.duration());
        assert!((p.end.p - g.p).abs() < 1e-9 && (p.end.v - g.v).abs() < 1e-9);
    }
}

#[test]
fn eval_allocates_nothing() {
    let _serial = serial();
    let l = JerkLimits { v_max: 1.0, a_max: 2.0, j_max: 10.0 };
    let t = StateToState::new(
        &[State::default(); 2],
        &[State { p: 1.0, ..State::default() }; 2],
        &[l; 2],
        Synchronize::Time,
        None,
    )
    .unwrap();
    let path: Arc<dyn JointTrajectory> =
        Arc::new(spline(&[0.0, 0.5, 1.0], &[0.0, 0.0, 0.5, 0.3, 1.0, -0.2], &SplineKind::Natural).unwrap());
    let rl = RetimeLimits { v_max: vec![1.0; 2], a_max: vec![3.0; 2], tau_max: vec![] };
    let r = retime(path, None, &rl, 50).unwrap();
    let (mut q, mut qd, mut qdd) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    let mut sum = 0.0;
    let before = allocations();
    for i in 0..=100 {
        t.eval(i as f64 * 0.03, &mut q, &mut qd, &mut qdd);
        sum += q[0] + qd[1] + qdd[0];
        r.eval(i as f64 * 0.03, &mut q, &mut qd, &mut qdd);
        sum += q[0] + qd[1] + qdd[0];
    }
    assert_eq!(allocations(), before);
    assert!(sum.is_finite());
}
