//! Identification on the embedded Panda: the joint-torque regressor against one RNEA (issue 17: at most
//! 3x), and `identify` on 10 s of 1 kHz data for 7 joints (issue 17: under 1 s).
//! `cargo bench -p armkit --bench identification -- --warm-up-time 1 --measurement-time 3`

use armkit::algo::{self, regressor::RegressorWorkspace};
use armkit::identification::{self, Columns, ExcitationOptions, IdentifyOptions};
use armkit::trajectory::JointTrajectory;
use armkit::Data;
use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn state(nq: usize, a: f64, b: f64) -> Vec<f64> {
    (0..nq).map(|k| a + b * k as f64).collect()
}

fn regressor(c: &mut Criterion) {
    for name in ["panda", "ur5"] {
        let model = armkit::models::load(name).unwrap();
        let (mut data, mut ws) = (Data::new(&model), RegressorWorkspace::new(&model));
        let nq = model.nq;
        let (q, qd, qdd) = (state(nq, 0.3, 0.17), state(nq, 0.5, -0.2), state(nq, -0.4, 0.15));
        c.bench_function(&format!("{name}/rnea"), |b| {
            b.iter(|| {
                algo::rnea(&model, &mut data, black_box(&q), black_box(&qd), black_box(&qdd), &[]);
            })
        });
        c.bench_function(&format!("{name}/regressor"), |b| {
            b.iter(|| {
                algo::joint_torque_regressor(
                    &model,
                    &mut data,
                    &mut ws,
                    black_box(&q),
                    black_box(&qd),
                    black_box(&qdd),
                );
            })
        });
    }
}

fn identify(c: &mut Criterion) {
    let model = armkit::models::load("panda").unwrap();
    let cols = Columns::default();
    let base = identification::base_parameters(&model, &cols, 200, 0).unwrap();
    let mut opts = ExcitationOptions::new(10.0);
    opts.iterations = 10;
    let traj = identification::excitation_trajectory(&model, &base, &opts).unwrap().trajectory;
    let mut truth = model.clone();
    truth.damping = vec![0.5; 7];
    truth.friction = vec![0.8; 7];
    let mut data = Data::new(&truth);
    let (mut t, mut q, mut tau) = (vec![], vec![], vec![]);
    let (mut qi, mut qdi, mut qddi) = (vec![0.0; 7], vec![0.0; 7], vec![0.0; 7]);
    for i in 0..10_000 {
        let ti = i as f64 * 1e-3;
        traj.eval(ti, &mut qi, &mut qdi, &mut qddi);
        t.push(ti);
        q.extend_from_slice(&qi);
        tau.extend_from_slice(identification::predict(&truth, &mut data, &cols, (&qi, &qdi, &qddi)));
    }
    let mut group = c.benchmark_group("panda");
    group.sample_size(10);
    group.bench_function("identify_10s_1kHz", |b| {
        b.iter(|| identification::identify(&model, black_box(&t), &q, &tau, None, &IdentifyOptions::default()).unwrap())
    });
    group.finish();
}

criterion_group!(benches, regressor, identify);
criterion_main!(benches);
