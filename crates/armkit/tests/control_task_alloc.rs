//! The task-space and interaction controllers allocate nothing per step: a counting global allocator
//! watches `compute` of every law (with a posture task through both projectors, every orientation error,
//! a force/torque reading and the filter) on the Panda, after a first call.

mod common;

use common::alloc::{allocations, Counting};

use std::sync::Arc;

use armkit::control::orientation::OrientationError;
use armkit::control::Admittance;
use armkit::control::ForceMotion;
use armkit::control::IKComputedTorque;
use armkit::control::Impedance;
use armkit::control::{ControlInput, Controller, ForceTorqueReading, PoseReference, Sensors};
use armkit::control::{OperationalSpace, TaskSpacePD};
use armkit::control::{Posture, Projector, TaskConfig};
use armkit::math::{DMat, DVec, Mat6, Vec3, Vec6};
use armkit::spatial::Se3;

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn task_space_and_interaction_controllers_allocate_nothing_per_step() {
    let model = Arc::new(armkit::models::load("panda").unwrap());
    let frame = model.end_effector;
    let q = [0.1, -0.3, 0.2, -2.2, 0.1, 1.9, 0.7];
    let qd = [0.2, -0.1, 0.3, 0.1, -0.2, 0.1, 0.3];
    let target = Se3::from_xyz_rpy(Vec3::new(0.4, 0.1, 0.4), Vec3::new(3.0, 0.2, 0.1));
    let sensors = Sensors { ft: Some(ForceTorqueReading { frame, wrench: Vec6::new(1.0, -2.0, 5.0, 0.1, 0.0, -0.1) }) };
    let k = Mat6::identity() * 100.0;
    let d = Mat6::identity() * 20.0;
    let mut laws: Vec<Box<dyn Controller>> = Vec::new();
    for orientation in ["quaternion", "angle_axis", "rotation_matrix", "euler_rpy", "euler_zyz"] {
        for projector in [Projector::Dynamic, Projector::Kinematic] {
            let mut cfg = TaskConfig::new(frame, PoseReference::Constant(target));
            cfg.orientation = orientation.parse::<OrientationError>().unwrap();
            cfg.posture = Some(Posture {
                q0: DVec::from_column_slice(&[0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785]),
                kp: DMat::identity(7, 7) * 10.0,
                kd: DMat::identity(7, 7) * 5.0,
                projector,
            });
            cfg.filter.cutoff = 20.0;
            laws.push(Box::new(TaskSpacePD::new(model.clone(), cfg.clone(), k, d).unwrap()));
            laws.push(Box::new(OperationalSpace::new(model.clone(), cfg.clone(), k, d).unwrap()));
            laws.push(Box::new(IKComputedTorque::new(model.clone(), cfg.clone(), k, d).unwrap()));
            laws.push(Box::new(Impedance::new(model.clone(), cfg.clone(), k, d, None).unwrap()));
            laws.push(Box::new(
                Impedance::new(model.clone(), cfg.clone(), k, d, Some(Mat6::identity() * 2.0)).unwrap(),
            ));
            laws.push(Box::new(
                Admittance::new(model.clone(), cfg.clone(), k, d, Mat6::identity() * 2.0, k, d, true).unwrap(),
            ));
            let (sel, f) = ForceMotion::direction(&Vec3::new(0.0, 0.0, -1.0), 10.0).unwrap();
            laws.push(Box::new(
                ForceMotion::new("DirectForce", model.clone(), cfg, k, d, sel, f, [0.1, 20.0, 300.0, 10.0]).unwrap(),
            ));
        }
    }
    let mut tau = [0.0; 7];
    for law in laws.iter_mut() {
        law.compute(&ControlInput { t: 0.0, q: &q, qd: &qd, sensors: &sensors }, &mut tau).unwrap();
        let before = allocations();
        for step in 1..5 {
            let t = step as f64 * 1e-3;
            law.compute(&ControlInput { t, q: &q, qd: &qd, sensors: &sensors }, &mut tau).unwrap();
        }
        let n = allocations() - before;
        assert_eq!(n, 0, "{} allocated {n} times in 4 steps", law.name());
        assert!(tau.iter().all(|x| x.is_finite()));
    }
}
