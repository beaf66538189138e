//! The shortcuts of the task-space controllers' hot path against independent evaluations:
//! `TaskCore::evaluate` with `Bias::Full` (pose, `J`, `Jdot qd` from the RNEA pass of `h`) against a central
//! finite difference of the twist `J(q + s qd) qd` and against `TaskCore::evaluate` with `Bias::None` (its own forward
//! pass); `IKComputedTorque`'s `u = H qdd + h` against `inverse_dynamics` of its `qdd`.

use std::sync::Arc;

use armkit::algo::jacobian::{frame_velocity, Reference};
use armkit::control::task::{Bias, Needs, WrenchUse};
use armkit::control::IKComputedTorque;
use armkit::control::{ControlInput, Controller, PoseReference, Sensors};
use armkit::control::{Posture, Projector, TaskConfig, TaskCore};
use armkit::math::{DMat, DVec, Mat6, Vec3};
use armkit::spatial::Se3;

const STATES: [([f64; 7], [f64; 7]); 3] = [
    ([0.1, -0.3, 0.2, -2.2, 0.1, 1.9, 0.7], [0.2, -0.1, 0.3, 0.1, -0.2, 0.1, 0.3]),
    ([-0.8, 0.4, -0.6, -1.5, 0.9, 1.2, -1.1], [-1.0, 0.7, 0.4, -0.9, 1.3, -0.6, 2.0]),
    ([0.5, 0.9, 1.1, -0.4, -1.6, 2.8, 0.2], [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
];

fn panda() -> Arc<armkit::Model> {
    Arc::new(armkit::models::load("panda").unwrap())
}

#[test]
fn kinematics_after_bias_matches_a_finite_difference_and_the_own_pass() {
    let model = panda();
    let frame = model.end_effector;
    let cfg = TaskConfig::new(frame, PoseReference::Constant(Se3::identity()));
    let mut a = TaskCore::new(model.clone(), cfg.clone()).unwrap();
    let mut b = TaskCore::new(model.clone(), cfg).unwrap();
    let mut data = armkit::Data::new(&model);
    for (q, qd) in STATES {
        let input = ControlInput { t: 0.0, q: &q, qd: &qd, sensors: &Sensors::default() };
        a.evaluate("test", &input, Needs { bias: Bias::Full, inertia: false, wrench: WrenchUse::Ignore }).unwrap();
        b.evaluate("test", &input, Needs { bias: Bias::None, inertia: false, wrench: WrenchUse::Ignore }).unwrap();
        let (a, b) = (a.state(), b.state());
        assert!((a.pose.trans - b.pose.trans).norm() < 1e-14);
        assert!((a.pose.rot - b.pose.rot).norm() < 1e-14);
        assert!((&a.jac - &b.jac).norm() < 1e-13);
        assert!((a.twist - b.twist).norm() < 1e-13);
        assert!((a.jdot_qd - b.jdot_qd).norm() < 1e-11, "{} vs {}", a.jdot_qd, b.jdot_qd);
        // d/ds [J(q + s qd) qd] at s = 0 (world reference)
        let h = 1e-6;
        let tw = |s: f64, data: &mut armkit::Data| {
            let qs: Vec<f64> = q.iter().zip(&qd).map(|(x, v)| x + s * v).collect();
            let m = frame_velocity(&model, data, &qs, &qd, frame, Reference::World);
            [m.lin.x, m.lin.y, m.lin.z, m.ang.x, m.ang.y, m.ang.z]
        };
        let (p, m) = (tw(h, &mut data), tw(-h, &mut data));
        for r in 0..6 {
            let fd = (p[r] - m[r]) / (2.0 * h);
            assert!((a.jdot_qd[r] - fd).abs() < 1e-6 * (1.0 + fd.abs()), "row {r}: {} vs {fd}", a.jdot_qd[r]);
        }
    }
}

#[test]
fn ik_computed_torque_dynamic_equals_inverse_dynamics_of_its_acceleration() {
    let model = panda();
    let target = Se3::from_xyz_rpy(Vec3::new(0.4, 0.1, 0.4), Vec3::new(3.0, 0.2, 0.1));
    let mut cfg = TaskConfig::new(model.end_effector, PoseReference::Constant(target));
    cfg.posture = Some(Posture {
        q0: DVec::from_column_slice(&[0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785]),
        kp: DMat::identity(7, 7) * 10.0,
        kd: DMat::identity(7, 7) * 5.0,
        projector: Projector::Dynamic,
    });
    let mut law = IKComputedTorque::new(model.clone(), cfg, Mat6::identity() * 100.0, Mat6::identity() * 20.0).unwrap();
    let mut data = armkit::Data::new(&model);
    for (q, qd) in STATES {
        let mut tau = [0.0; 7];
        law.compute(&ControlInput { t: 0.0, q: &q, qd: &qd, sensors: &Sensors::default() }, &mut tau).unwrap();
        let id = armkit::algo::inverse_dynamics(&model, &mut data, &q, &qd, law.acceleration().as_slice(), &[]);
        for k in 0..7 {
            assert!((tau[k] - id[k]).abs() < 1e-9 * (1.0 + id[k].abs()), "joint {k}: {} vs {}", tau[k], id[k]);
        }
    }
}
