//! Controller calls on the embedded Panda (goal: at most 1 us per call for PDGravity and
//! ComputedTorque). Each iteration is one `compute` at a fixed state with a constant reference; the
//! `baseline_*` entries time the dynamics pass inside PDGravity (gravity) and ComputedTorque (RNEA).

use std::hint::black_box;
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion};

use armkit::control::{
    ComputedTorque, ControlInput, Controller, InverseDynamicsFeedForward, Pd, PdGravity, Pid, PidOptions, Sensors,
};
use armkit::math::{DMat, Real};

fn joint_controllers(c: &mut Criterion) {
    let model = Arc::new(armkit::models::load("panda").unwrap());
    let nq = model.nq;
    let k = |v: Real| DMat::from_diagonal_element(nq, nq, v);
    let q: Vec<Real> = (0..nq).map(|i| 0.2 + 0.1 * i as Real).collect();
    let qd: Vec<Real> = (0..nq).map(|i| 0.3 - 0.1 * i as Real).collect();
    let sensors = Sensors::default();
    let mut ctrls: Vec<Box<dyn Controller>> = vec![
        Box::new(Pd::new(model.clone(), k(100.0), k(20.0), None).unwrap()),
        Box::new(PdGravity::new(model.clone(), k(100.0), k(20.0), None).unwrap()),
        Box::new(ComputedTorque::new(model.clone(), k(100.0), k(20.0), None).unwrap()),
        Box::new(InverseDynamicsFeedForward::new(model.clone(), k(100.0), k(20.0), None).unwrap()),
        Box::new(Pid::new(model.clone(), k(100.0), k(10.0), k(20.0), None, PidOptions::default()).unwrap()),
    ];
    let mut group = c.benchmark_group("control/panda");
    // the one dynamics pass each model-based law makes, measured alongside for the overhead ratio
    let mut data = armkit::Data::new(&model);
    let zeros = vec![0.0; nq];
    group.bench_function("baseline_gravity_torques", |b| {
        b.iter(|| black_box(armkit::algo::gravity_torques(&model, &mut data, black_box(&q))[0]))
    });
    group.bench_function("baseline_rnea", |b| {
        b.iter(|| black_box(armkit::algo::inverse_dynamics(&model, &mut data, black_box(&q), &qd, &zeros, &[])[0]))
    });
    for ctrl in ctrls.iter_mut() {
        let name = ctrl.name();
        let mut tau = vec![0.0; nq];
        let mut t = 0.0;
        group.bench_function(name, |b| {
            b.iter(|| {
                t += 1e-3;
                let input = ControlInput { t, q: black_box(&q), qd: black_box(&qd), sensors: &sensors };
                ctrl.compute(&input, &mut tau).unwrap();
                black_box(&tau);
            })
        });
    }
    group.finish();
}

criterion_group!(benches, joint_controllers);
criterion_main!(benches);
