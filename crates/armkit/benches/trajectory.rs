//! Timings of one trajectory evaluation (`eval`): 7-coordinate point-to-point laws, a 7-coordinate spline
//! through 10 knots, LSPB via points, and Cartesian lines and arcs.

use armkit::math::Vec3;
use armkit::spatial::rotation::rpy_to_matrix;
use armkit::spatial::Se3;
use armkit::trajectory::{
    lspb_via, spline, CartesianLimits, CartesianTrajectory, JointTrajectory, PathTrajectory, PointToPoint, SplineKind,
};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn joint(c: &mut Criterion) {
    let q0 = [0.0, -0.3, 0.2, -2.0, 0.1, 1.6, 0.7];
    let q1 = [0.8, 0.2, -0.4, -1.2, 0.6, 2.1, -0.1];
    let (mut q, mut qd, mut qdd) = ([0.0; 7], [0.0; 7], [0.0; 7]);
    for p in ["quintic", "trapezoidal", "double_s"] {
        let t = PointToPoint::with_profile(&q0, &q1, p, None, &[2.0], &[5.0], &[30.0]).unwrap();
        let tm = 0.37 * t.duration();
        c.bench_function(&format!("eval_{p}_7dof"), |b| b.iter(|| t.eval(black_box(tm), &mut q, &mut qd, &mut qdd)));
    }
    let times: Vec<f64> = (0..10).map(|k| 0.5 * k as f64).collect();
    let way: Vec<f64> = (0..70).map(|i| (0.37 * i as f64).sin()).collect();
    for (name, kind) in
        [("natural", SplineKind::Natural), ("quintic", SplineKind::Quintic { qd0: vec![], qd1: vec![] })]
    {
        let t = spline(&times, &way, &kind).unwrap();
        c.bench_function(&format!("eval_spline_{name}_7dof_10knots"), |b| {
            b.iter(|| t.eval(black_box(2.13), &mut q, &mut qd, &mut qdd))
        });
    }
    let t = lspb_via(&times, &way, &[40.0]).unwrap();
    c.bench_function("eval_lspb_via_7dof_10knots", |b| b.iter(|| t.eval(black_box(2.13), &mut q, &mut qd, &mut qdd)));
    c.bench_function("build_spline_natural_7dof_10knots", |b| {
        b.iter(|| spline(black_box(&times), black_box(&way), &SplineKind::Natural).unwrap())
    });
}

fn cartesian(c: &mut Criterion) {
    let a = Se3::new(rpy_to_matrix(0.1, 0.2, 0.3), Vec3::new(0.4, 0.0, 0.5));
    let b = Se3::new(rpy_to_matrix(-0.4, 0.5, 1.3), Vec3::new(0.1, 0.3, 0.2));
    let lim = CartesianLimits::default();
    let line = PathTrajectory::line(&a, &b, "quintic", Some(2.0), &lim).unwrap();
    c.bench_function("eval_line_quintic", |bch| bch.iter(|| line.eval(black_box(0.7))));
    let arc = PathTrajectory::arc_through(&a, Vec3::new(0.3, 0.3, 0.5), &b, "quintic", Some(2.0), &lim).unwrap();
    c.bench_function("eval_arc_quintic", |bch| bch.iter(|| arc.eval(black_box(0.7))));
}

/// Planning (not evaluating) one time-optimal jerk-limited 7-DoF state-to-state motion, synchronised in
/// time, from a moving start state; and retiming a 7-DoF spline with velocity and acceleration limits.
fn planning(c: &mut Criterion) {
    use armkit::trajectory::{retime, JerkLimits, RetimeLimits, State, StateToState, Synchronize};
    let q0 = [0.0, -0.3, 0.2, -2.0, 0.1, 1.6, 0.7];
    let q1 = [0.8, 0.2, -0.4, -1.2, 0.6, 2.1, -0.1];
    let start: Vec<State> = (0..7).map(|i| State { p: q0[i], v: 0.3 - 0.1 * i as f64, a: 0.5 }).collect();
    let target: Vec<State> = (0..7).map(|i| State { p: q1[i], v: 0.0, a: 0.0 }).collect();
    let lim: Vec<JerkLimits> =
        (0..7).map(|i| JerkLimits { v_max: 1.5 + 0.1 * i as f64, a_max: 5.0, j_max: 30.0 + i as f64 }).collect();
    c.bench_function("state_to_state_7dof", |b| {
        b.iter(|| StateToState::new(black_box(&start), &target, &lim, Synchronize::Time, None).unwrap())
    });
    let times: Vec<f64> = (0..6).map(|k| 0.2 * k as f64).collect();
    let way: Vec<f64> = (0..42).map(|i| (0.37 * i as f64).sin()).collect();
    let path: std::sync::Arc<dyn JointTrajectory> =
        std::sync::Arc::new(spline(&times, &way, &SplineKind::Clamped { qd0: vec![], qd1: vec![] }).unwrap());
    let rl = RetimeLimits { v_max: vec![2.0; 7], a_max: vec![8.0; 7], tau_max: vec![] };
    c.bench_function("retime_7dof_va_grid100", |b| b.iter(|| retime(black_box(path.clone()), None, &rl, 100).unwrap()));
}

criterion_group!(benches, joint, cartesian, planning);
criterion_main!(benches);
