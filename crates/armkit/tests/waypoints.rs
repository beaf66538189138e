//! Motion through waypoints (issue 19): stopping at each is exactly the chain of state-to-state legs;
//! passing through is never slower than stopping, matches a brute-force choice of the waypoint velocity
//! on small cases, passes every waypoint exactly, is continuous in (q, qd, qdd) at the leg boundaries and
//! keeps every limit at 1 kHz.

use armkit::math::Real;
use armkit::trajectory::{JerkLimits, JointTrajectory, State, StateToState, Synchronize, WaypointMode, Waypoints};

fn lim(n: usize) -> Vec<JerkLimits> {
    (0..n)
        .map(|i| JerkLimits { v_max: 1.0 + 0.3 * i as Real, a_max: 2.0 + i as Real, j_max: 10.0 + 5.0 * i as Real })
        .collect()
}

fn plan(points: &[Real], n: usize, mode: WaypointMode) -> Waypoints {
    let z = vec![0.0; n];
    Waypoints::new(points, n, &z, &z, &z, &z, &lim(n), mode).unwrap()
}

fn sample(t: &dyn JointTrajectory, time: Real) -> (Vec<Real>, Vec<Real>, Vec<Real>) {
    let n = t.dof();
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    t.eval(time, &mut q, &mut qd, &mut qdd);
    (q, qd, qdd)
}

/// The limits on a 1 kHz grid (jerk as the difference of accelerations), and no jump in q, qd.
fn check_limits(t: &dyn JointTrajectory, l: &[JerkLimits]) {
    let dt = 1e-3;
    let steps = (t.duration() / dt).ceil() as usize;
    let mut prev = sample(t, 0.0);
    for k in 1..=steps {
        let s = sample(t, (k as Real * dt).min(t.duration()));
        for i in 0..l.len() {
            assert!(s.1[i].abs() <= l[i].v_max * (1.0 + 1e-9), "v at {k}");
            assert!(s.2[i].abs() <= l[i].a_max * (1.0 + 1e-9), "a at {k}");
            assert!((s.2[i] - prev.2[i]).abs() <= l[i].j_max * dt * (1.0 + 1e-6), "jerk at {k}");
            assert!((s.1[i] - prev.1[i]).abs() <= l[i].a_max * dt * (1.0 + 1e-6), "v jump at {k}");
            assert!((s.0[i] - prev.0[i]).abs() <= l[i].v_max * dt * (1.0 + 1e-6), "q jump at {k}");
        }
        prev = s;
    }
}

const POINTS3: [Real; 15] = [0.0, 0.0, 0.0, 0.8, -0.4, 0.5, 1.5, -0.6, 1.0, 1.2, 0.3, 1.6, 2.0, 0.5, 2.5];

#[test]
fn stop_at_each_is_the_chain_of_legs() {
    let n = 3;
    let w = plan(&POINTS3, n, WaypointMode::Stop);
    let mut total = 0.0;
    for k in 0..4 {
        let st = |r: usize| -> Vec<State> { (0..n).map(|i| State { p: POINTS3[r * n + i], v: 0.0, a: 0.0 }).collect() };
        let leg = StateToState::new(&st(k), &st(k + 1), &lim(n), Synchronize::Time, None).unwrap();
        assert_eq!(leg.duration(), w.legs()[k].duration());
        assert_eq!(w.starts()[k], total);
        // the waypoint exactly, at rest
        let (q, qd, qdd) = sample(&w, total);
        for i in 0..n {
            assert!((q[i] - POINTS3[k * n + i]).abs() < 1e-12 && qd[i].abs() < 1e-12 && qdd[i].abs() < 1e-12);
        }
        total += leg.duration();
    }
    assert!((w.duration() - total).abs() < 1e-12);
    assert!(w.velocities().iter().all(|&v| v == 0.0));
    check_limits(&w, &lim(n));
}

#[test]
fn pass_through_is_faster_exact_at_the_waypoints_and_within_the_limits() {
    let n = 3;
    let stop = plan(&POINTS3, n, WaypointMode::Stop);
    let pass = plan(&POINTS3, n, WaypointMode::PassThrough);
    assert!(pass.duration() <= stop.duration());
    // a monotone path: passing through is much faster (measured 0.71x)
    assert!(pass.duration() < 0.85 * stop.duration(), "{} vs {}", pass.duration(), stop.duration());
    for k in 1..4 {
        let (q, qd, qdd) = sample(&pass, pass.starts()[k]);
        for i in 0..n {
            assert!((q[i] - POINTS3[k * n + i]).abs() < 1e-9, "waypoint {k} joint {i}");
            assert!((qd[i] - pass.velocities()[(k - 1) * n + i]).abs() < 1e-9 && qdd[i].abs() < 1e-9);
        }
    }
    let (q, qd, _) = sample(&pass, pass.duration());
    for i in 0..n {
        assert!((q[i] - POINTS3[12 + i]).abs() < 1e-12 && qd[i].abs() < 1e-12);
    }
    check_limits(&pass, &lim(n));
}

/// The total time of `points` with the intermediate velocities `v` (brute force).
fn total_with(points: &[Real], n: usize, v: &[Real]) -> Real {
    let l = lim(n);
    let m = points.len() / n;
    let st = |r: usize| -> Vec<State> {
        (0..n)
            .map(|i| State {
                p: points[r * n + i],
                v: if r == 0 || r == m - 1 { 0.0 } else { v[(r - 1) * n + i] },
                a: 0.0,
            })
            .collect()
    };
    (0..m - 1)
        .map(|k| {
            StateToState::new(&st(k), &st(k + 1), &l, Synchronize::Time, None).map_or(Real::INFINITY, |t| t.duration())
        })
        .sum()
}

#[test]
fn pass_through_matches_brute_force_on_small_cases() {
    // one coordinate, one waypoint: a 2001-point grid of the waypoint velocity
    for points in [[0.0, 1.0, 3.0], [0.0, 2.0, 1.0], [0.0, 0.1, 2.5], [1.0, -0.5, -0.6]] {
        let w = plan(&points, 1, WaypointMode::PassThrough);
        let brute =
            (0..=2000).map(|k| total_with(&points, 1, &[-1.0 + k as Real * 1e-3])).fold(Real::INFINITY, Real::min);
        assert!(w.duration() <= brute * (1.0 + 1e-6), "{points:?}: {} vs brute {brute}", w.duration());
        assert!((total_with(&points, 1, w.velocities()) - w.duration()).abs() < 1e-12);
    }
    // two coordinates, one waypoint: an 81 x 81 grid
    for points in [[0.0, 0.0, 1.0, 0.5, 2.0, 0.7], [0.0, 0.0, 0.6, -0.8, 1.5, -1.0], [0.0, 0.0, 1.0, 1.0, 0.5, 2.0]] {
        let w = plan(&points, 2, WaypointMode::PassThrough);
        let l = lim(2);
        let mut brute = Real::INFINITY;
        for a in 0..=80 {
            for b in 0..=80 {
                let v = [l[0].v_max * (a as Real / 40.0 - 1.0), l[1].v_max * (b as Real / 40.0 - 1.0)];
                brute = brute.min(total_with(&points, 2, &v));
            }
        }
        assert!(w.duration() <= brute * (1.0 + 1e-6), "{points:?}: {} vs brute {brute}", w.duration());
    }
}

#[test]
fn refuses_bad_inputs() {
    let z = [0.0; 2];
    let l = lim(2);
    assert!(Waypoints::new(&[0.0, 1.0], 2, &z, &z, &z, &z, &l, WaypointMode::Stop).is_err());
    assert!(Waypoints::new(&[0.0, 1.0, 2.0], 2, &z, &z, &z, &z, &l, WaypointMode::Stop).is_err());
    assert!(Waypoints::new(&[0.0, Real::NAN, 1.0, 1.0], 2, &z, &z, &z, &z, &l, WaypointMode::Stop).is_err());
    assert!(Waypoints::new(&[0.0, 0.0, 1.0, 1.0], 2, &z, &z, &[5.0, 0.0], &z, &l, WaypointMode::Stop).is_err());
    assert!(Waypoints::new(&[0.0, 0.0, 1.0, 1.0], 2, &z, &z, &z, &z, &l[..1], WaypointMode::Stop).is_err());
}
