//! Joint trajectories: time laws and point-to-point motions. Oracles: boundary conditions, central finite
//! differences of the law's own position (velocity) and velocity (acceleration), limits, and the closed
//! forms of the peaks.

use armkit::trajectory::{
    cubic_boundary, lspb_via, quintic_boundary, spline, JointTrajectory, NormalisedLimits, PointToPoint, SplineKind,
    TimeLaw,
};
use armkit::Error;

/// Central differences of `f` (value, derivative) at `t`: max error of sd and sdd.
fn fd_check_law(law: &TimeLaw, n: usize) -> (f64, f64) {
    let t_end = law.duration();
    let h = 1e-6 * t_end;
    let (mut ev, mut ea) = (0.0f64, 0.0f64);
    for i in 1..n {
        let t = t_end * i as f64 / n as f64;
        let [_, sd, sdd] = law.eval(t);
        let (p, m) = (law.eval(t + h), law.eval(t - h));
        ev = ev.max(((p[0] - m[0]) / (2.0 * h) - sd).abs());
        ea = ea.max(((p[1] - m[1]) / (2.0 * h) - sdd).abs());
    }
    (ev, ea)
}

fn laws() -> Vec<(&'static str, TimeLaw)> {
    let lim = NormalisedLimits { v: 0.8, a: 2.0, j: 9.0 };
    let short = NormalisedLimits { v: 5.0, a: 2.0, j: 9.0 }; // acceleration-limited, no cruise
    let jerky = NormalisedLimits { v: 5.0, a: 20.0, j: 3.0 }; // jerk-limited, no constant acceleration
    vec![
        ("cubic", TimeLaw::cubic(1.7).unwrap()),
        ("quintic", TimeLaw::quintic(2.3).unwrap()),
        ("trapezoidal limits", TimeLaw::trapezoidal(None, &lim).unwrap()),
        ("trapezoidal triangular", TimeLaw::trapezoidal(None, &short).unwrap()),
        ("trapezoidal duration", TimeLaw::trapezoidal(Some(2.0), &NormalisedLimits::none()).unwrap()),
        ("trapezoidal duration+a", TimeLaw::trapezoidal(Some(2.0), &lim).unwrap()),
        ("double_s cruise", TimeLaw::double_s(None, &lim).unwrap()),
        ("double_s no cruise", TimeLaw::double_s(None, &short).unwrap()),
        ("double_s jerk only", TimeLaw::double_s(None, &jerky).unwrap()),
        ("double_s stretched", TimeLaw::double_s(Some(5.0), &lim).unwrap()),
    ]
}

#[test]
fn laws_start_and_end_at_rest_exactly() {
    for (name, law) in laws() {
        let t = law.duration();
        assert_eq!(law.eval(0.0)[..2], [0.0, 0.0], "{name}");
        assert_eq!(law.eval(t)[..2], [1.0, 0.0], "{name}");
        assert_eq!(law.eval(-1.0), [0.0, 0.0, 0.0], "{name}");
        assert_eq!(law.eval(t + 3.0), [1.0, 0.0, 0.0], "{name}");
        // Approaching the ends from inside: continuous position and velocity.
        let e = 1e-9 * t;
        let [s0, v0, _] = law.eval(e);
        let [s1, v1, _] = law.eval(t - e);
        assert!(s0.abs() < 1e-8 && v0.abs() < 1e-6, "{name}: start {s0} {v0}");
        assert!((s1 - 1.0).abs() < 1e-8 && v1.abs() < 1e-6, "{name}: end {s1} {v1}");
    }
}

#[test]
fn laws_derivatives_match_finite_differences() {
    for (name, law) in laws() {
        let (ev, ea) = fd_check_law(&law, 997);
        // h = 1e-6 T: truncation ~ h^2 sddd, rounding ~ eps / h; piecewise laws may straddle a knot
        // in one of 997 samples, which bounds the error by the jump times h / (2h) for sdd.
        assert!(ev < 1e-6, "{name}: velocity error {ev}");
        let scale = law.eval(0.25 * law.duration())[2].abs().max(1.0);
        assert!(ea < 1e-4 * scale, "{name}: acceleration error {ea}");
    }
}

#[test]
fn laws_are_monotone_and_within_limits() {
    let lim = NormalisedLimits { v: 0.8, a: 2.0, j: 9.0 };
    for (name, law) in [
        ("trapezoidal", TimeLaw::trapezoidal(None, &lim).unwrap()),
        ("double_s", TimeLaw::double_s(None, &lim).unwrap()),
        ("cubic", TimeLaw::cubic_within(None, &lim).unwrap()),
        ("quintic", TimeLaw::quintic_within(None, &lim).unwrap()),
    ] {
        let n = 4000;
        let t_end = law.duration();
        let (mut vmax, mut amax, mut jmax) = (0.0f64, 0.0f64, 0.0f64);
        let mut prev = law.eval(0.0);
        let dt = t_end / n as f64;
        for i in 1..=n {
            let cur = law.eval(dt * i as f64);
            assert!(cur[0] >= prev[0] - 1e-15, "{name}: not monotone");
            assert!(cur[1] >= -1e-15, "{name}: negative velocity");
            vmax = vmax.max(cur[1]);
            amax = amax.max(cur[2].abs());
            if name == "double_s" {
                jmax = jmax.max(((cur[2] - prev[2]) / dt).abs());
            }
            prev = cur;
        }
        assert!(vmax <= lim.v * (1.0 + 1e-12), "{name}: v {vmax} > {}", lim.v);
        assert!(amax <= lim.a * (1.0 + 1e-12), "{name}: a {amax} > {}", lim.a);
        // Minimum time: some limit is reached (velocity for these limits, which allow a cruise).
        assert!(vmax > lim.v * (1.0 - 1e-3) || amax > lim.a * (1.0 - 1e-3), "{name}: limits not reached");
        if name == "double_s" {
            assert!(jmax <= lim.j * (1.0 + 1e-9), "double_s jerk {jmax} > {}", lim.j);
            assert!(jmax > lim.j * 0.99, "double_s jerk limit not reached: {jmax}");
            assert!(amax > lim.a * (1.0 - 1e-9), "double_s acceleration limit not reached: {amax}");
        }
    }
}

#[test]
fn trapezoidal_closed_forms() {
    // V = 0.5, A = 1: ta = 0.5, T = 1/V + V/A = 2.5.
    let law = TimeLaw::trapezoidal(None, &NormalisedLimits { v: 0.5, a: 1.0, j: f64::INFINITY }).unwrap();
    assert!((law.duration() - 2.5).abs() < 1e-14);
    assert!((law.eval(0.25)[0] - 0.5 * 0.25 * 0.25).abs() < 1e-15);
    assert!((law.eval(1.25)[1] - 0.5).abs() < 1e-15);
    // Triangular: A = 4: ta = 0.5, T = 1; peak velocity A ta = 2.
    let law = TimeLaw::trapezoidal(None, &NormalisedLimits { v: 10.0, a: 4.0, j: f64::INFINITY }).unwrap();
    assert!((law.duration() - 1.0).abs() < 1e-14);
    assert!((law.eval(0.5)[1] - 2.0).abs() < 1e-12);
    // Duration 2 with A = 2: ta = 1 - sqrt(16 - 8) / 4; s(ta) = A ta^2 / 2 and V (T - ta) = 1.
    let law = TimeLaw::trapezoidal(Some(2.0), &NormalisedLimits { v: 10.0, a: 2.0, j: f64::INFINITY }).unwrap();
    let ta = 1.0 - 8f64.sqrt() / 4.0;
    assert!((law.eval(ta)[0] - ta * ta).abs() < 1e-12);
    assert!((law.eval(1.0)[1] * (2.0 - ta) - 1.0).abs() < 1e-12);
}

#[test]
fn double_s_closed_forms() {
    // Jerk-only case: 1 = 2 J tj^3, T = 4 tj.
    let law = TimeLaw::double_s(None, &NormalisedLimits { v: 100.0, a: 100.0, j: 4.0 }).unwrap();
    let tj = (1.0f64 / 8.0).cbrt();
    assert!((law.duration() - 4.0 * tj).abs() < 1e-12, "{}", law.duration());
    // Cruise case: the distance covered at cruise adds up: T = 1 / V + ta with ta = A / J + V / A.
    let (v, a, j) = (0.5, 1.0, 10.0);
    let law = TimeLaw::double_s(None, &NormalisedLimits { v, a, j }).unwrap();
    assert!((law.duration() - (1.0 / v + a / j + v / a)).abs() < 1e-12);
    // A stretched law takes the asked duration.
    let law = TimeLaw::double_s(Some(7.5), &NormalisedLimits { v, a, j }).unwrap();
    assert!((law.duration() - 7.5).abs() < 1e-12);
}

#[test]
fn polynomial_peaks_set_the_minimum_duration() {
    let lim = NormalisedLimits { v: 0.4, a: 100.0, j: f64::INFINITY };
    let c = TimeLaw::cubic_within(None, &lim).unwrap();
    assert!((c.duration() - 1.5 / 0.4).abs() < 1e-12);
    assert!((c.eval(0.5 * c.duration())[1] - 0.4).abs() < 1e-12);
    let lim = NormalisedLimits { v: 100.0, a: 0.3, j: f64::INFINITY };
    let q = TimeLaw::quintic_within(None, &lim).unwrap();
    let tau = 0.5 - 3f64.sqrt() / 6.0;
    assert!((q.eval(tau * q.duration())[2] - 0.3).abs() < 1e-12);
}

fn sample_joint(t: &dyn JointTrajectory, time: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = t.dof();
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    t.eval(time, &mut q, &mut qd, &mut qdd);
    (q, qd, qdd)
}

#[test]
fn synchronised_point_to_point_respects_every_joint_limit() {
    let q0 = [0.0, 1.0, -0.5, 0.2];
    let q1 = [1.5, -0.5, -0.4, 0.2];
    let v_max = [1.0, 2.0, 0.05, 1.0];
    let a_max = [3.0, 1.0, 5.0, 1.0];
    for profile in ["cubic", "quintic", "minimum_jerk", "trapezoidal"] {
        let t = PointToPoint::with_profile(&q0, &q1, profile, None, &v_max, &a_max, &[]).unwrap();
        let n = 3000;
        let mut peak_ratio = 0.0f64;
        for i in 0..=n {
            let time = t.duration() * i as f64 / n as f64;
            let (q, qd, qdd) = sample_joint(&t, time);
            for j in 0..4 {
                assert!(qd[j].abs() <= v_max[j] * (1.0 + 1e-12), "{profile} joint {j} v {}", qd[j]);
                assert!(qdd[j].abs() <= a_max[j] * (1.0 + 1e-12), "{profile} joint {j} a {}", qdd[j]);
                peak_ratio = peak_ratio.max(qd[j].abs() / v_max[j]).max(qdd[j].abs() / a_max[j]);
                // On the straight line of joint space.
                let s = (q[0] - q0[0]) / (q1[0] - q0[0]);
                assert!((q[j] - (q0[j] + s * (q1[j] - q0[j]))).abs() < 1e-12);
            }
        }
        assert!(peak_ratio > 0.999, "{profile}: no joint reaches its limit ({peak_ratio})");
        let (q, qd, _) = sample_joint(&t, t.duration());
        assert_eq!(q, q1.to_vec(), "{profile}: end");
        assert!(qd.iter().all(|v| *v == 0.0));
    }
}

#[test]
fn cubic_and_quintic_meet_their_boundary_conditions() {
    let q0 = [0.1, -0.3];
    let q1 = [1.2, 0.4];
    let (v0, v1) = ([0.5, -1.0], [0.2, 0.3]);
    let (a0, a1) = ([1.0, 0.0], [-2.0, 0.5]);
    let big_t = 1.3;
    let c = cubic_boundary(&q0, &q1, big_t, Some(&v0), Some(&v1)).unwrap();
    let p = quintic_boundary(&q0, &q1, big_t, (Some(&v0), Some(&v1)), (Some(&a0), Some(&a1))).unwrap();
    // Just inside the ends (after T the hold is at rest by contract): the polynomial's values.
    let eps = 1e-12;
    for (traj, acc) in [(&c, false), (&p, true)] {
        let (qs, qds, qdds) = sample_joint(traj, 0.0 + eps * 0.0);
        let (qe, qde, qdde) = sample_joint(traj, big_t - eps);
        for j in 0..2 {
            assert!((qs[j] - q0[j]).abs() < 1e-15);
            assert!((qe[j] - q1[j]).abs() < 1e-10);
            assert!((qde[j] - v1[j]).abs() < 1e-9, "end velocity {} vs {}", qde[j], v1[j]);
            if acc {
                assert!((qdde[j] - a1[j]).abs() < 1e-8, "end acceleration {} vs {}", qdde[j], a1[j]);
            }
        }
        let _ = (qds, qdds);
        let (_, qds, qdds) = sample_joint(traj, eps);
        for j in 0..2 {
            assert!((qds[j] - v0[j]).abs() < 1e-9);
            if acc {
                assert!((qdds[j] - a0[j]).abs() < 1e-9);
            }
        }
        // Finite differences inside.
        let h = 1e-6;
        for i in 1..50 {
            let time = big_t * i as f64 / 50.0;
            let (_, qd, qdd) = sample_joint(traj, time);
            let (qp, qdp, _) = sample_joint(traj, time + h);
            let (qm, qdm, _) = sample_joint(traj, time - h);
            for j in 0..2 {
                assert!(((qp[j] - qm[j]) / (2.0 * h) - qd[j]).abs() < 1e-7);
                assert!(((qdp[j] - qdm[j]) / (2.0 * h) - qdd[j]).abs() < 1e-6);
            }
        }
        // Held at the goal, at rest, after the end and at the start before 0.
        let (q, qd, qdd) = sample_joint(traj, big_t + 1.0);
        assert!((q[0] - q1[0]).abs() < 1e-12 && qd == vec![0.0; 2] && qdd == vec![0.0; 2]);
        let (q, qd, _) = sample_joint(traj, -1.0);
        assert!(q == q0.to_vec() && qd == vec![0.0; 2]);
    }
}

#[test]
fn bad_inputs_are_typed_errors() {
    let lim = NormalisedLimits::none();
    assert!(matches!(TimeLaw::cubic(0.0), Err(Error::Invalid { .. })));
    assert!(matches!(TimeLaw::quintic(-1.0), Err(Error::Invalid { .. })));
    assert!(matches!(TimeLaw::cubic(f64::NAN), Err(Error::Invalid { .. })));
    assert!(matches!(TimeLaw::double_s(None, &lim), Err(Error::Invalid { .. })));
    assert!(matches!(TimeLaw::trapezoidal(None, &lim), Err(Error::Invalid { .. })));
    assert!(matches!(TimeLaw::named("septic", Some(1.0), &lim), Err(Error::Invalid { .. })));
    assert!(matches!(
        PointToPoint::with_profile(&[0.0], &[1.0, 2.0], "cubic", Some(1.0), &[], &[], &[]),
        Err(Error::Shape { .. })
    ));
    assert!(matches!(
        PointToPoint::with_profile(&[f64::NAN], &[1.0], "cubic", Some(1.0), &[], &[], &[]),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        PointToPoint::with_profile(&[0.0], &[1.0], "cubic", None, &[0.0], &[], &[]),
        Err(Error::Invalid { .. })
    ));
    assert!(matches!(
        PointToPoint::with_profile(&[0.0], &[1.0], "cubic", None, &[-1.0], &[], &[]),
        Err(Error::Invalid { .. })
    ));
    assert!(matches!(
        PointToPoint::with_profile(&[0.0, 0.0], &[1.0, 1.0], "cubic", None, &[1.0, 1.0, 1.0], &[], &[]),
        Err(Error::Shape { .. })
    ));
    // A duration too short for the limits.
    assert!(matches!(
        PointToPoint::with_profile(&[0.0], &[1.0], "quintic", Some(0.1), &[1.0], &[], &[]),
        Err(Error::Invalid { .. })
    ));
    assert!(matches!(
        PointToPoint::with_profile(&[0.0], &[1.0], "trapezoidal", Some(1.0), &[], &[1.0], &[]),
        Err(Error::Invalid { .. })
    ));
    assert!(matches!(cubic_boundary(&[0.0], &[1.0], 0.0, None, None), Err(Error::Invalid { .. })));
    assert!(matches!(cubic_boundary(&[0.0], &[1.0], 1.0, Some(&[1.0, 2.0]), None), Err(Error::Shape { .. })));
    // Not moving: duration 0, held.
    let still = PointToPoint::with_profile(&[0.3, 0.4], &[0.3, 0.4], "double_s", None, &[1.0], &[1.0], &[1.0]).unwrap();
    assert_eq!(still.duration(), 0.0);
    assert_eq!(sample_joint(&still, 0.5).0, vec![0.3, 0.4]);
}

mod properties {
    use super::sample_joint;
    use armkit::trajectory::{JointTrajectory, PointToPoint};
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// Random displacements and limits: every coordinate within its limits, all arrive together at
        /// the goal, and the slowest one is at a limit (minimum time).
        #[test]
        fn synchronised_laws_respect_random_limits(
            q0 in prop::collection::vec(-3.0f64..3.0, 3),
            dq in prop::collection::vec(-2.0f64..2.0, 3),
            v in prop::collection::vec(0.1f64..3.0, 3),
            a in prop::collection::vec(0.1f64..10.0, 3),
            j in prop::collection::vec(0.5f64..50.0, 3),
            which in 0usize..4,
        ) {
            prop_assume!(dq.iter().any(|d| d.abs() > 1e-3));
            let profile = ["cubic", "quintic", "trapezoidal", "double_s"][which];
            let q1: Vec<f64> = q0.iter().zip(&dq).map(|(a, b)| a + b).collect();
            let t = PointToPoint::with_profile(&q0, &q1, profile, None, &v, &a, &j).unwrap();
            let n = 2000;
            let mut peak = 0.0f64;
            let mut prev_qdd = vec![0.0; 3];
            let dt = t.duration() / n as f64;
            for i in 0..=n {
                let (_, qd, qdd) = sample_joint(&t, dt * i as f64);
                for k in 0..3 {
                    prop_assert!(qd[k].abs() <= v[k] * (1.0 + 1e-9));
                    prop_assert!(qdd[k].abs() <= a[k] * (1.0 + 1e-9));
                    peak = peak.max(qd[k].abs() / v[k]).max(qdd[k].abs() / a[k]);
                    if profile == "double_s" && i > 0 && i < n {
                        prop_assert!((qdd[k] - prev_qdd[k]).abs() <= j[k] * dt * (1.0 + 1e-6) + 1e-12);
                    }
                }
                prev_qdd = qdd;
            }
            if profile != "double_s" {
                prop_assert!(peak > 0.99, "peak ratio {}", peak);
            }
            let (q, _, _) = sample_joint(&t, t.duration());
            prop_assert_eq!(q, q1);
        }
    }
}

/// The acceleration each law ends with, from its closed form (issue 14 item 4): the cubic
/// `s = 3 x^2 - 2 x^3` has `sdd(T) = -6 / T^2`; the trapezoid decelerates at `A = V / ta` up to `T`;
/// the quintic and the double-S end with zero acceleration.
fn end_acceleration(law: &TimeLaw) -> f64 {
    match *law {
        TimeLaw::Cubic { duration } => -6.0 / (duration * duration),
        TimeLaw::Trapezoidal { duration, blend } => -1.0 / ((duration - blend) * blend),
        _ => 0.0,
    }
}

#[test]
fn laws_return_their_end_state_at_t_equals_duration_then_hold() {
    for (name, law) in laws() {
        let t = law.duration();
        let [s, sd, sdd] = law.eval(t);
        let want = end_acceleration(&law);
        assert_eq!([s, sd], [1.0, 0.0], "{name}");
        assert!((sdd - want).abs() <= 1e-9 * want.abs().max(1.0), "{name}: sdd(T) = {sdd}, closed form {want}");
        // The left limit agrees (the end belongs to the motion), the hold after T is a rest.
        let [_, _, left] = law.eval(t * (1.0 - 1e-12));
        assert!((left - sdd).abs() < 1e-6 * sdd.abs().max(1.0), "{name}: left limit {left} vs {sdd}");
        assert_eq!(law.eval(t * (1.0 + 1e-12)), [1.0, 0.0, 0.0], "{name}");
    }
    // The trapezoid's qdd(T) = -a exactly as designed: V = 0.5, A = 1 (ta = 0.5, T = 2.5).
    let law = TimeLaw::trapezoidal(None, &NormalisedLimits { v: 0.5, a: 1.0, j: f64::INFINITY }).unwrap();
    assert_eq!(law.eval(2.5), [1.0, 0.0, -1.0]);
}

#[test]
fn joint_trajectories_end_in_their_end_state() {
    // quintic(1, 2, 10, qd0 = -1, qd1 = 1): qd(10) = 1, q(10) = 2, qdd(10) = qdd1 (issue 14's example).
    let p = quintic_boundary(&[1.0], &[2.0], 10.0, (Some(&[-1.0]), Some(&[1.0])), (None, Some(&[0.25]))).unwrap();
    let (q, qd, qdd) = sample_joint(&p, 10.0);
    assert!((q[0] - 2.0).abs() < 1e-12 && (qd[0] - 1.0).abs() < 1e-12 && (qdd[0] - 0.25).abs() < 1e-12);
    assert_eq!(sample_joint(&p, 10.0 + 1e-9), (vec![q[0]], vec![0.0], vec![0.0]), "the hold after T is at rest");
    let (_, qd0, _) = sample_joint(&p, 0.0);
    assert!((qd0[0] + 1.0).abs() < 1e-15);
    // cubic with qd1 = 0.5: qd(T) = qd1 and qdd(T) = -6 h / T^2 + (2 qd0 + 4 qd1) / T (q'' of the cubic at T).
    let c = cubic_boundary(&[0.0], &[1.0], 2.0, Some(&[0.0]), Some(&[0.5])).unwrap();
    let (q, qd, qdd) = sample_joint(&c, 2.0);
    assert!((q[0] - 1.0).abs() < 1e-12 && (qd[0] - 0.5).abs() < 1e-12);
    assert!((qdd[0] - (-6.0 / 4.0 + 2.0 / 2.0)).abs() < 1e-12, "cubic qdd(T) = {}", qdd[0]);
    // A synchronised trapezoid of h = (0.6, -0.3): qdd(T) = -A h, the end exactly q1.
    let lim = NormalisedLimits { v: 0.5, a: 1.0, j: f64::INFINITY };
    let t = PointToPoint::new(&[0.1, 0.2], &[0.7, -0.1], TimeLaw::trapezoidal(None, &lim).unwrap()).unwrap();
    let (q, qd, qdd) = sample_joint(&t, t.duration());
    assert_eq!(q, vec![0.7, -0.1]);
    assert_eq!(qd, vec![0.0, 0.0]);
    assert!((qdd[0] + 0.6).abs() < 1e-12 && (qdd[1] - 0.3).abs() < 1e-12, "{qdd:?}");
    // Splines: the clamped spline ends with qd1, the natural one with qdd = 0 and its own end slope; the
    // value at T is the left limit of the last piece.
    let times = [0.0, 1.0, 2.5, 3.0];
    let way = [0.0, 1.0, 0.5, 2.0];
    for kind in [SplineKind::Natural, SplineKind::Clamped { qd0: vec![0.3], qd1: vec![-0.7] }] {
        let sp = spline(&times, &way, &kind).unwrap();
        let end = sample_joint(&sp, 3.0);
        let left = sample_joint(&sp, 3.0 - 1e-9);
        assert!((end.0[0] - 2.0).abs() < 1e-12, "{kind:?}");
        assert!((end.1[0] - left.1[0]).abs() < 1e-6 && (end.2[0] - left.2[0]).abs() < 1e-6, "{kind:?}");
        match kind {
            SplineKind::Natural => assert!(end.2[0].abs() < 1e-12 && end.1[0].abs() > 0.5, "{end:?}"),
            _ => assert!((end.1[0] + 0.7).abs() < 1e-12, "{end:?}"),
        }
        assert_eq!(sample_joint(&sp, 3.0 + 1e-9).1, vec![0.0]);
    }
    // LSPB through via points ends at rest decelerating at a_max: the last segment rises (2.0 > 0.5), so
    // qdd(T) = -a_max.
    let l = lspb_via(&times, &way, &[20.0]).unwrap();
    let (q, qd, qdd) = sample_joint(&l, 3.0);
    assert!((q[0] - 2.0).abs() < 1e-12 && qd[0].abs() < 1e-12 && (qdd[0] + 20.0).abs() < 1e-12, "{q:?} {qd:?} {qdd:?}");
}
