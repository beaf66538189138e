//! Controller calls on the embedded Panda (goal: at most 1 us per call for PDGravity and
//! ComputedTorque). Each iteration is one `compute` at a fixed state with a constant reference.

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
