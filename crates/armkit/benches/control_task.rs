//! One step of each task-space and interaction controller on the embedded Panda (`compute` with a
//! posture task, the quaternion error and, for the interaction laws, an F/T reading): criterion ids
//! `panda/LAW`. `cargo bench -p armkit --bench control_task`.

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
use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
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
    let laws: Vec<(&str, Box<dyn Controller>)> = vec![
        ("operational_space", Box::new(OperationalSpace::new(model.clone(), cfg.clone(), k, d).unwrap())),
        ("task_space_pd", Box::new(TaskSpacePD::new(model.clone(), cfg.clone(), k, d).unwrap())),
        ("ik_computed_torque", Box::new(IKComputedTorque::new(model.clone(), cfg.clone(), k, d).unwrap())),
        (
            "impedance",
            Box::new(Impedance::new(model.clone(), cfg.clone(), k, d, Some(Mat6::identity() * 2.0)).unwrap()),
        ),
        (
            "admittance",
            Box::new(Admittance::new(model.clone(), cfg.clone(), k, d, Mat6::identity() * 2.0, k, d, true).unwrap()),
        ),
        (
            "direct_force",
            Box::new(
                ForceMotion::new("DirectForce", model.clone(), cfg, k, d, sel, f, [0.0, 20.0, 300.0, 10.0]).unwrap(),
            ),
        ),
    ];
    // full id ROBOT/ALGO (e.g. `panda/operational_space`), the key `python -m armkit.bench` reads
    let mut g = c.benchmark_group("panda");
    for (name, mut law) in laws {
        let mut tau = [0.0; 7];
        let mut t = 0.0;
        g.bench_function(name, |b| {
            b.iter(|| {
                t += 1e-3;
                law.compute(&ControlInput { t, q: black_box(&q), qd: &qd, sensors: &sensors }, &mut tau).unwrap();
                black_box(tau[0])
            })
        });
    }
    // a reference point measured in the same run: one RNEA (inverse dynamics) of the same state, so that
    // the ratio law / RNEA can be compared across loads of the machine
    let mut data = armkit::Data::new(&model);
    let qdd = [0.1; 7];
    g.bench_function("control_baseline_rnea", |b| {
        b.iter(|| black_box(armkit::algo::inverse_dynamics(&model, &mut data, black_box(&q), &qd, &qdd, &[])[0]))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
