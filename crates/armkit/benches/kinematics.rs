//! Forward kinematics with frames and the frame Jacobian on the embedded Panda and UR5.
//! `cargo bench -p armkit --bench kinematics -- --warm-up-time 1 --measurement-time 2`

use armkit::algo::{self, Reference};
use armkit::Data;
use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn configuration(nq: usize) -> Vec<f64> {
    (0..nq).map(|k| 0.3 + 0.17 * k as f64).collect()
}

fn kinematics(c: &mut Criterion) {
    for name in ["panda", "ur5"] {
        let model = armkit::models::load(name).unwrap();
        let mut data = Data::new(&model);
        let q = configuration(model.nq);
        let ee = model.end_effector;
        c.bench_function(&format!("{name}/fk_frames"), |b| {
            b.iter(|| algo::forward_kinematics_frames(&model, &mut data, black_box(&q)))
        });
        c.bench_function(&format!("{name}/frame_jacobian"), |b| {
            b.iter(|| black_box(algo::frame_jacobian(&model, &mut data, black_box(&q), ee, Reference::World)))
        });
        c.bench_function(&format!("{name}/frame_jacobian_local"), |b| {
            b.iter(|| black_box(algo::frame_jacobian(&model, &mut data, black_box(&q), ee, Reference::Local)))
        });
    }
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
