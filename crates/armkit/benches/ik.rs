//! One numerical IK solve (full pose to 1e-5 from the mid-limit seed) on the embedded Panda, UR5 and
//! iiwa14, cycling over fixed reachable targets; and one closed-form UR5 solve.
//! `cargo bench -p armkit --bench ik -- --warm-up-time 1 --measurement-time 3`

use armkit::ik::{self, analytic::AnalyticIk, IkOptions, IkWorkspace, SplitMix64};
use armkit::{algo, Data};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn targets(model: &armkit::Model, n: usize) -> Vec<armkit::spatial::Se3> {
    let mut rng = SplitMix64::new(17);
    let mut data = Data::new(model);
    (0..n)
        .map(|_| {
            let q: Vec<f64> = (0..model.nq).map(|k| rng.uniform(model.lower[k], model.upper[k])).collect();
            algo::forward_kinematics(model, &mut data, &q);
            algo::frame_placement(model, &data, model.end_effector)
        })
        .collect()
}

fn bench_ik(c: &mut Criterion) {
    let opts = IkOptions { position_tolerance: 1e-5, rotation_tolerance: 1e-5, ..IkOptions::default() };
    for name in ["panda", "ur5", "iiwa14"] {
        let model = armkit::models::load(name).unwrap();
        let mut ws = IkWorkspace::new(&model);
        let ts = targets(&model, 256);
        let seed = ik::mid_limits(&model);
        let mut i = 0;
        c.bench_function(&format!("{name}/ik_solve"), |b| {
            b.iter(|| {
                i = (i + 1) % ts.len();
                let s = ik::solve_in_place(&model, &mut ws, &ts[i], model.end_effector, Some(&seed), &opts).unwrap();
                black_box(s.success)
            })
        });
    }
    let model = armkit::models::load("ur5").unwrap();
    let solver = AnalyticIk::new(&model, model.end_effector).unwrap();
    let ts = targets(&model, 256);
    let mut i = 0;
    c.bench_function("ur5/ik_analytic_branches", |b| {
        b.iter(|| {
            i = (i + 1) % ts.len();
            black_box(solver.branches(&ts[i]).len())
        })
    });
}

criterion_group!(benches, bench_ik);
criterion_main!(benches);
