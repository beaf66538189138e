//! Dynamics on the embedded Panda and UR5: RNEA, CRBA, ABA, gravity, nonlinear effects, the Coriolis
//! matrix and the inverse mass matrix.
//! `cargo bench -p armkit --bench dynamics -- --warm-up-time 1 --measurement-time 2`

use armkit::algo;
use armkit::Data;
use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn state(nq: usize, a: f64, b: f64) -> Vec<f64> {
    (0..nq).map(|k| a + b * k as f64).collect()
}

fn dynamics(c: &mut Criterion) {
    for name in ["panda", "ur5"] {
        let model = armkit::models::load(name).unwrap();
        let mut data = Data::new(&model);
        let nq = model.nq;
        let (q, qd, qdd) = (state(nq, 0.3, 0.17), state(nq, 0.5, -0.2), state(nq, -0.4, 0.15));
        c.bench_function(&format!("{name}/rnea"), |b| {
            b.iter(|| {
                algo::rnea(&model, &mut data, black_box(&q), black_box(&qd), black_box(&qdd), &[]);
            })
        });
        c.bench_function(&format!("{name}/crba"), |b| {
            b.iter(|| {
                algo::crba(&model, &mut data, black_box(&q));
            })
        });
        c.bench_function(&format!("{name}/aba"), |b| {
            b.iter(|| {
                algo::aba(&model, &mut data, black_box(&q), black_box(&qd), black_box(&qdd), &[]);
            })
        });
        c.bench_function(&format!("{name}/gravity"), |b| {
            b.iter(|| {
                algo::gravity_torques(&model, &mut data, black_box(&q));
            })
        });
        c.bench_function(&format!("{name}/nle"), |b| {
            b.iter(|| {
                algo::nonlinear_effects(&model, &mut data, black_box(&q), black_box(&qd));
            })
        });
        c.bench_function(&format!("{name}/coriolis"), |b| {
            b.iter(|| {
                algo::coriolis_matrix(&model, &mut data, black_box(&q), black_box(&qd));
            })
        });
        c.bench_function(&format!("{name}/inverse_mass_matrix"), |b| {
            b.iter(|| {
                algo::inverse_mass_matrix(&model, &mut data, black_box(&q));
            })
        });
    }
}

criterion_group!(benches, dynamics);
criterion_main!(benches);
