//! Runs `N` steps of one task-space / interaction law (the `control_task` bench's setup) so that
//! `valgrind --tool=callgrind` can count instructions per step: run with `N` and with 0 and divide the
//! difference by `N`. `cargo run --release -p armkit --example task_step_count -- LAW N`, LAW one of
//! `operational_space task_space_pd ik_computed_torque impedance admittance direct_force rnea crba`.

use std::sync::Arc;

use armkit::control::Admittance;
use armkit::control::ForceMotion;
use armkit::control::IKComputedTorque;
use armkit::control::Impedance;
use armkit::control::{ControlInput, Controller, ForceTorqueReading, PoseReference, Sensors};
use armkit::control::{OperationalSpace, TaskSpacePD};
use armkit::control::{Posture, Projector, TaskConfig};
use armkit::math::{DMat, DVec, Mat6, Vec3, Vec6};
use armkit::spatial::Se3;
use std::hint::black_box;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let law_name = args.get(1).map(String::as_str).unwrap_or("operational_space");
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1000);
    let model = Arc::new(armkit::models::load("panda").unwrap());
    let frame = model.end_effector;
    let q = [0.1, -0.3, 0.2, -2.2, 0.1, 1.9, 0.7];
    let qd = [0.2, -0.1, 0.3, 0.1, -0.2, 0.1, 0.3];
    let target = Se3::from_xyz_rpy(Vec3::new(0.4, 0.1, 0.4), Vec3::new(3.0, 0.2, 0.1));
    let sensors = Sensors { ft: Some(ForceTorqueReading { frame, wrench: Vec6::new(1.0, -2.0, 5.0, 0.1, 0.0, -0.1) }) };
    let mut cfg = TaskConfig::new(frame, PoseReference::Constant(target));
    cfg.posture = Some(Posture {
        q0: DVec::from_column_slice(&[0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785]),
        kp: DMat::identity(7, 7) * 10.0,
        kd: DMat::identity(7, 7) * 5.0,
        projector: Projector::Dynamic,
    });
    let k = Mat6::identity() * 100.0;
    let d = Mat6::identity() * 20.0;
    let (sel, f) = ForceMotion::direction(&Vec3::new(0.0, 0.0, -1.0), 10.0).unwrap();
    if law_name == "crba" {
        let mut data = armkit::Data::new(&model);
        let mut acc = 0.0;
        for _ in 0..n {
            acc += armkit::algo::crba::mass_matrix(&model, &mut data, black_box(&q))[(0, 0)];
        }
        println!("{acc}");
        return;
    }
    if law_name == "rnea" {
        let mut data = armkit::Data::new(&model);
        let qdd = [0.1; 7];
        let mut acc = 0.0;
        for _ in 0..n {
            acc += armkit::algo::inverse_dynamics(&model, &mut data, black_box(&q), &qd, &qdd, &[])[0];
        }
        println!("{acc}");
        return;
    }
    let mut law: Box<dyn Controller> = match law_name {
        "operational_space" => Box::new(OperationalSpace::new(model.clone(), cfg, k, d).unwrap()),
        "task_space_pd" => Box::new(TaskSpacePD::new(model.clone(), cfg, k, d).unwrap()),
        "ik_computed_torque" => Box::new(IKComputedTorque::new(model.clone(), cfg, k, d).unwrap()),
        "impedance" => Box::new(Impedance::new(model.clone(), cfg, k, d, Some(Mat6::identity() * 2.0)).unwrap()),
        "admittance" => {
            Box::new(Admittance::new(model.clone(), cfg, k, d, Mat6::identity() * 2.0, k, d, true).unwrap())
        }
        "direct_force" => Box::new(
            ForceMotion::new("DirectForce", model.clone(), cfg, k, d, sel, f, [0.0, 20.0, 300.0, 10.0]).unwrap(),
        ),
        other => panic!("unknown law {other}"),
    };
    let mut tau = [0.0; 7];
    let mut acc = 0.0;
    for i in 0..n {
        let t = 1e-3 * (i + 1) as f64;
        law.compute(&ControlInput { t, q: black_box(&q), qd: &qd, sensors: &sensors }, &mut tau).unwrap();
        acc += tau[0];
    }
    println!("{acc}");
}
