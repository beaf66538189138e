//! `TargetFollower` (issue 19, online): the reference it feeds its inner law keeps every velocity,
//! acceleration and jerk limit across target changes (scheduled and posted from another thread), is
//! continuous, ends exactly at the last target, reaches the inner law unchanged (a PD with `Kp = I`,
//! `Kd = 0` at `q = 0` returns `tau = q_d`), survives `state`/`set_state`, and steps without a target change
//! allocate nothing.

mod common;

use std::sync::{Arc, Mutex};

use common::alloc::{allocations, Counting};

use armkit::control::{ControlInput, Controller, Lqr, Pd, Sensors};
use armkit::math::{DMat, Real};
use armkit::trajectory::{JerkLimits, ScheduledTarget, TargetFollower};
use armkit::Model;

#[global_allocator]
static GLOBAL: Counting = Counting;

static SERIAL: Mutex<()> = Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

const DT: Real = 1e-3;

fn model() -> Arc<Model> {
    Arc::new(armkit::models::load("planar3r").unwrap())
}

fn limits() -> Vec<JerkLimits> {
    vec![
        JerkLimits { v_max: 1.0, a_max: 2.0, j_max: 10.0 },
        JerkLimits { v_max: 0.7, a_max: 3.0, j_max: 20.0 },
        JerkLimits { v_max: 1.5, a_max: 1.0, j_max: 4.0 },
    ]
}

/// A PD with `Kp = kp I`, `Kd = kd I`.
fn pd(kp: Real, kd: Real) -> Box<dyn Controller> {
    let m = model();
    let n = m.nq;
    Box::new(Pd::new(m, DMat::identity(n, n) * kp, DMat::identity(n, n) * kd, None).unwrap())
}

fn target(t: Real, q: [Real; 3], qd: [Real; 3]) -> ScheduledTarget {
    ScheduledTarget { t, q: q.to_vec(), qd: qd.to_vec() }
}

/// One step at `t` with the measured state `q = qd = 0`; returns `(tau, [q_d; qd_d; qdd_d])`.
fn step(f: &mut TargetFollower, t: Real) -> (Vec<Real>, Vec<Real>) {
    let z = [0.0; 3];
    let mut tau = [0.0; 3];
    f.compute(&ControlInput { t, q: &z, qd: &z, sensors: &Sensors::default() }, &mut tau).unwrap();
    (tau.to_vec(), f.diagnostics().reference.to_vec())
}

/// Checks the limits and the continuity of consecutive samples `[q; qd; qdd]` `dt` apart.
fn check_limits(prev: &[Real], cur: &[Real], lim: &[JerkLimits], t: Real) {
    let n = lim.len();
    for i in 0..n {
        let (q, v, a) = (cur[i], cur[n + i], cur[2 * n + i]);
        let l = lim[i];
        assert!(v.abs() <= l.v_max * (1.0 + 1e-9), "t = {t}, joint {i}: |v| = {} > {}", v.abs(), l.v_max);
        assert!(a.abs() <= l.a_max * (1.0 + 1e-9), "t = {t}, joint {i}: |a| = {} > {}", a.abs(), l.a_max);
        // Piecewise-constant jerk: |a(t) - a(t - dt)| <= J dt; velocity and position follow by integration.
        let jerk = (a - prev[2 * n + i]) / DT;
        assert!(jerk.abs() <= l.j_max * (1.0 + 1e-6), "t = {t}, joint {i}: |jerk| = {} > {}", jerk.abs(), l.j_max);
        let dv = v - prev[n + i];
        assert!(dv.abs() <= l.a_max * DT * (1.0 + 1e-6), "t = {t}, joint {i}: velocity jump {dv}");
        let dq = q - prev[i];
        assert!(dq.abs() <= l.v_max * DT * (1.0 + 1e-6), "t = {t}, joint {i}: position jump {dq}");
    }
}

#[test]
fn scheduled_targets_keep_the_limits_and_end_at_the_last() {
    let _s = serial();
    let lim = limits();
    let schedule = vec![
        target(1.3, [-0.4, 0.2, 0.3], [0.0, 0.0, 0.0]),
        target(0.0, [1.0, -0.5, 2.0], [0.0, 0.0, 0.0]),
        target(0.45, [-1.0, 0.8, -0.5], [0.5, -0.3, 0.0]),
        target(0.9, [0.3, 0.0, 1.0], [0.0, 0.6, -1.0]),
    ];
    let last = [-0.4, 0.2, 0.3];
    let mut f = TargetFollower::new(pd(1.0, 0.0), lim.clone(), schedule, Some(vec![0.1, 0.2, 0.3])).unwrap();
    let (_, mut prev) = step(&mut f, 0.0);
    assert_eq!(&prev[..3], &[0.1, 0.2, 0.3]);
    for k in 1..=8000 {
        let t = k as Real * DT;
        let (tau, cur) = step(&mut f, t);
        check_limits(&prev, &cur, &lim, t);
        // The inner PD saw q_d: tau = Kp (q_d - 0) + 0 (qd_d - 0).
        assert_eq!(&tau[..], &cur[..3]);
        prev = cur;
    }
    assert_eq!(f.mailbox().replans(), 4);
    for i in 0..3 {
        assert!((prev[i] - last[i]).abs() < 1e-9, "joint {i}: {} vs {}", prev[i], last[i]);
        assert!(prev[3 + i].abs() < 1e-9 && prev[6 + i].abs() < 1e-9);
    }
}

#[test]
fn targets_posted_from_another_thread_while_stepping() {
    let _s = serial();
    let lim = limits();
    let mut f = TargetFollower::new(pd(0.0, 1.0), lim.clone(), Vec::new(), None).unwrap();
    let mailbox = f.mailbox().clone();
    let targets = [[0.8, -0.6, 1.2], [-0.7, 0.5, 0.0], [0.2, 0.1, -0.9]];
    // The writer posts each target once the loop's clock has passed its time.
    let writer = std::thread::spawn(move || {
        for (k, q) in targets.iter().enumerate() {
            let when = 0.1 + 0.5 * k as Real;
            while !(mailbox.time() >= when) {
                std::thread::yield_now();
            }
            mailbox.post(q, &[0.0; 3]).unwrap();
        }
    });
    let (tau, mut prev) = step(&mut f, 0.0);
    assert_eq!(tau, vec![0.0; 3]);
    for k in 1..=8000 {
        let t = k as Real * DT;
        // Let the writer catch up with the clock (the loop itself never waits on the mailbox).
        if k % 500 == 110 && k < 1500 {
            let expected = (k / 500 + 1) as u64;
            while f.mailbox().posted() < expected {
                std::thread::yield_now();
            }
        }
        let (tau, cur) = step(&mut f, t);
        check_limits(&prev, &cur, &lim, t);
        // Kd = I at qd = 0: tau = qd_d.
        assert_eq!(&tau[..], &cur[3..6]);
        prev = cur;
    }
    writer.join().unwrap();
    assert_eq!(f.mailbox().replans(), 3);
    for i in 0..3 {
        assert!((prev[i] - targets[2][i]).abs() < 1e-9);
    }
}

#[test]
fn moving_target_holds_its_velocity() {
    let _s = serial();
    let lim = limits();
    let qd1 = [0.3, -0.2, 0.5];
    let mut f =
        TargetFollower::new(pd(1.0, 0.0), lim, vec![target(0.0, [0.5, 0.5, 0.5], qd1)], Some(vec![0.0; 3])).unwrap();
    step(&mut f, 0.0);
    let (_, a) = step(&mut f, 9.0);
    let (_, b) = step(&mut f, 10.0);
    for i in 0..3 {
        assert!((a[3 + i] - qd1[i]).abs() < 1e-9 && (b[i] - a[i] - qd1[i]).abs() < 1e-9);
    }
}

#[test]
fn state_round_trip_continues_identically() {
    let _s = serial();
    let schedule = vec![target(0.0, [1.0, -0.5, 2.0], [0.0; 3]), target(0.5, [-1.0, 0.8, -0.5], [0.5, -0.3, 0.0])];
    let mut a = TargetFollower::new(pd(1.0, 0.0), limits(), schedule.clone(), None).unwrap();
    for k in 0..=700 {
        step(&mut a, k as Real * DT);
    }
    let state = a.state();
    let mut b = TargetFollower::new(pd(1.0, 0.0), limits(), schedule, None).unwrap();
    b.set_state(&state).unwrap();
    for k in 701..3000 {
        let t = k as Real * DT;
        assert_eq!(step(&mut a, t).1, step(&mut b, t).1);
    }
    assert!(b.set_state(&state[..10]).is_err());
}

#[test]
fn steps_without_a_target_change_allocate_nothing() {
    let _s = serial();
    let mut f =
        TargetFollower::new(pd(1.0, 0.1), limits(), vec![target(0.0, [1.0, -0.5, 2.0], [0.0; 3])], None).unwrap();
    let z = [0.0; 3];
    let mut tau = [0.0; 3];
    let sensors = Sensors::default();
    f.compute(&ControlInput { t: 0.0, q: &z, qd: &z, sensors: &sensors }, &mut tau).unwrap();
    let before = allocations();
    for k in 1..2000 {
        f.compute(&ControlInput { t: k as Real * DT, q: &z, qd: &z, sensors: &sensors }, &mut tau).unwrap();
    }
    assert_eq!(allocations() - before, 0);
}

#[test]
fn refuses_bad_inputs() {
    let _s = serial();
    let m = model();
    let n = m.nq;
    let lqr = Lqr::new(m, vec![0.0; n], &DMat::identity(2 * n, 2 * n), &DMat::identity(n, n), None).unwrap();
    assert!(TargetFollower::new(Box::new(lqr), limits(), Vec::new(), None).is_err());
    assert!(TargetFollower::new(pd(1.0, 0.0), limits()[..2].to_vec(), Vec::new(), None).is_err());
    let mut bad = limits();
    bad[1].j_max = Real::INFINITY;
    assert!(TargetFollower::new(pd(1.0, 0.0), bad, Vec::new(), None).is_err());
    assert!(TargetFollower::new(pd(1.0, 0.0), limits(), vec![target(Real::NAN, [0.0; 3], [0.0; 3])], None).is_err());
    let f = TargetFollower::new(pd(1.0, 0.0), limits(), Vec::new(), None).unwrap();
    assert!(f.mailbox().post(&[0.0; 3], &[0.0, 0.8, 0.0]).is_err());
    assert!(f.mailbox().post(&[0.0, Real::NAN, 0.0], &[0.0; 3]).is_err());
    assert!(f.mailbox().post(&[0.0; 2], &[0.0; 3]).is_err());
    assert_eq!(f.mailbox().posted(), 0);
}
