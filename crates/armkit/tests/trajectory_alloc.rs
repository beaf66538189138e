//! Trajectory evaluation allocates nothing: a counting global allocator watches `eval` of every joint
//! and Cartesian trajectory type (point-to-point laws, splines, LSPB via points, lines, arcs, via poses).

mod common;

use common::alloc::{allocations, Counting};

use armkit::math::Vec3;
use armkit::spatial::rotation::rpy_to_matrix;
use armkit::spatial::Se3;
use armkit::trajectory::{
    cubic_boundary, lspb_via, spline, CartesianLimits, CartesianTrajectory, JointTrajectory, PathTrajectory,
    PointToPoint, SplineKind,
};

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn eval_allocates_nothing() {
    let q0 = [0.0, 0.5, -0.3];
    let q1 = [1.0, -0.2, 0.4];
    let times = [0.0, 0.6, 1.4, 2.0];
    let way = [0.0, 0.5, -0.3, 0.4, 0.1, 0.0, 0.9, -0.4, 0.2, 1.0, -0.2, 0.4];
    let mut joint: Vec<Box<dyn JointTrajectory>> = Vec::new();
    for p in ["cubic", "quintic", "trapezoidal", "double_s"] {
        joint.push(Box::new(PointToPoint::with_profile(&q0, &q1, p, None, &[1.0], &[2.0], &[10.0]).unwrap()));
    }
    joint.push(Box::new(cubic_boundary(&q0, &q1, 1.0, Some(&[0.1, 0.2, 0.3]), None).unwrap()));
    for kind in [SplineKind::Natural, SplineKind::Quintic { qd0: vec![], qd1: vec![] }] {
        joint.push(Box::new(spline(&times, &way, &kind).unwrap()));
    }
    joint.push(Box::new(lspb_via(&times, &way, &[20.0]).unwrap()));

    let a = Se3::new(rpy_to_matrix(0.1, 0.2, 0.3), Vec3::new(0.4, 0.0, 0.5));
    let b = Se3::new(rpy_to_matrix(-0.4, 0.5, 1.3), Vec3::new(0.1, 0.3, 0.2));
    let lim = CartesianLimits { v_max: 0.5, a_max: 1.0, j_max: 5.0, w_max: 1.0, dw_max: 2.0 };
    let cart: Vec<Box<dyn CartesianTrajectory>> = vec![
        Box::new(PathTrajectory::line(&a, &b, "double_s", None, &lim).unwrap()),
        Box::new(PathTrajectory::arc_through(&a, Vec3::new(0.3, 0.3, 0.5), &b, "quintic", Some(4.0), &lim).unwrap()),
        Box::new(PathTrajectory::via_poses(&[a, b, a], None, "trapezoidal", &lim).unwrap()),
    ];
    let (mut q, mut qd, mut qdd) = ([0.0; 3], [0.0; 3], [0.0; 3]);
    let mut acc_sum = 0.0;
    let before = allocations();
    for t in &joint {
        for i in 0..=50 {
            t.eval(-0.5 + i as f64 * 0.1, &mut q, &mut qd, &mut qdd);
            acc_sum += q[0] + qd[1] + qdd[2];
        }
    }
    for t in &cart {
        for i in 0..=50 {
            let s = t.eval(-0.5 + i as f64 * 0.1 * t.duration());
            acc_sum += s.pose.trans.x + s.twist[3] + s.acc[0];
        }
    }
    let after = allocations();
    assert!(acc_sum.is_finite());
    assert_eq!(after - before, 0, "trajectory eval allocated {} times", after - before);
}
