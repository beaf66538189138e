//! Dynamics derivatives on the embedded Panda and UR5 (issue 18): `inverse_dynamics_derivatives`
//! (Pinocchio's `computeRNEADerivatives`) and `forward_dynamics_derivatives` (`computeABADerivatives`),
//! and the continuous Riccati solve of the Panda's LQR.
//! `cargo bench -p armkit --bench deriv -- --warm-up-time 1 --measurement-time 2`

use armkit::algo;
use armkit::Data;
use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn state(nq: usize, a: f64, b: f64) -> Vec<f64> {
    (0..nq).map(|k| a + b * k as f64).collect()
}

fn derivatives(c: &mut Criterion) {
    for name in ["panda", "ur5"] {
        let model = armkit::models::load(name).unwrap();
        let mut data = Data::new(&model);
        let nq = model.nq;
        let (q, qd, qdd) = (state(nq, 0.3, 0.17), state(nq, 0.5, -0.2), state(nq, -0.4, 0.15));
        c.bench_function(&format!("{name}/rnea_derivatives"), |b| {
            b.iter(|| {
                algo::inverse_dynamics_derivatives(
                    &model,
                    &mut data,
                    black_box(&q),
                    black_box(&qd),
                    black_box(&qdd),
                    &[],
                );
            })
        });
        c.bench_function(&format!("{name}/aba_derivatives"), |b| {
            b.iter(|| {
                algo::forward_dynamics_derivatives(
                    &model,
                    &mut data,
                    black_box(&q),
                    black_box(&qd),
                    black_box(&qdd),
                    &[],
                );
            })
        });
    }
    let model = armkit::models::load("panda").unwrap();
    let nq = model.nq;
    let q = state(nq, 0.3, -0.1);
    let mut data = Data::new(&model);
    let g = algo::gravity_torques(&model, &mut data, &q).as_slice().to_vec();
    let (a, b) = armkit::control::state_space(&model, &q, &vec![0.0; nq], &g).unwrap();
    let qw = armkit::math::DMat::identity(2 * nq, 2 * nq);
    let rw = armkit::math::DMat::identity(nq, nq) * 0.1;
    c.bench_function("panda/solve_care", |bch| {
        bch.iter(|| armkit::optimize::solve_care(black_box(&a), &b, &qw, &rw).unwrap());
    });
}

criterion_group!(benches, derivatives);
criterion_main!(benches);
