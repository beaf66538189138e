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

/// A batch of 1000 seeded states through the scalar RNEA (one call per state) and the lane kernel
/// (`RneaLanes`, dispatched and generic); criterion reports the time per state (`Throughput::Elements`).
/// `cargo bench -p armkit --bench dynamics -- lanes --warm-up-time 1 --measurement-time 2`
fn rnea_lanes(c: &mut Criterion) {
    use criterion::Throughput;
    const N: usize = 1000;
    for name in ["panda", "ur5"] {
        let model = armkit::models::load(name).unwrap();
        let nq = model.nq;
        let mut data = Data::new(&model);
        let mut ws = algo::RneaLanes::new(&model);
        let batch = |a: f64, b: f64| -> Vec<f64> { (0..N * nq).map(|k| (a + b * k as f64).sin() * 2.0).collect() };
        let (q, qd, qdd) = (batch(0.3, 0.17), batch(0.5, -0.2), batch(-0.4, 0.15));
        let mut tau = vec![0.0; N * nq];
        let mut g = c.benchmark_group(format!("lanes/{name}"));
        g.throughput(Throughput::Elements(N as u64));
        g.bench_function("scalar", |b| {
            b.iter(|| {
                for s in 0..N {
                    let r = s * nq..(s + 1) * nq;
                    let t = algo::rnea(&model, &mut data, &q[r.clone()], &qd[r.clone()], &qdd[r.clone()], &[]);
                    tau[r].copy_from_slice(t.as_slice());
                }
                black_box(&tau);
            })
        });
        g.bench_function("lanes", |b| {
            b.iter(|| {
                ws.inverse_dynamics(&model, black_box(&q), black_box(&qd), black_box(&qdd), &mut tau);
                black_box(&tau);
            })
        });
        g.bench_function("lanes_generic", |b| {
            b.iter(|| {
                ws.inverse_dynamics_generic(&model, black_box(&q), black_box(&qd), black_box(&qdd), &mut tau);
                black_box(&tau);
            })
        });
        g.finish();
    }
}

criterion_group!(lanes, rnea_lanes);
criterion_main!(benches, lanes);
