//! armkit's per-call times under the same protocol as `shared/bench/pinocchio-native/bench_pin.cpp`, so
//! that the two native figures compare directly (same URDF, same machine, run one after the other):
//! a pool of 1024 random inputs (q uniform within limits, qd and qdd uniform in [-1, 1]) is cycled
//! through; after a 0.3 s warm-up per algorithm, 25 blocks of 20,000 calls are timed; the figure is the
//! median over blocks of the per-call time. Also: RNEA over 10,000 states, median of 21 repetitions.
//!
//! `cargo bench -p armkit --bench native -- ROBOT.urdf TIP_LINK [OUT.json]` (a URDF path, or an embedded
//! robot's name); the JSON has the layout `python -m armkit.bench` reads:
//! `{"library": "armkit", "robots": {NAME: {"nq": n, "algos": {ALGO: {"median_us": x, ...}}}}}`, with
//! Pinocchio's algorithm names (`fk+updateFramePlacements`, `computeFrameJacobian`, `rnea`, `crba`, `aba`,
//! `computeGeneralizedGravity`, `computeRNEADerivatives`, `computeABADerivatives`), each the same work as bench_pin.cpp's row of that name: FK places every
//! link frame (armkit keeps one frame per link; bench_pin.cpp's row updates Pinocchio's BODY frames, one
//! per link, and prints its all-frames call beside it); the Jacobian is the world (LOCAL_WORLD_ALIGNED)
//! one; CRBA fills the whole symmetric matrix (Pinocchio's C++ fills the upper triangle only, so this row
//! does slightly more work than Pinocchio's); ABA against the faster of Pinocchio's two conventions.

use std::hint::black_box;
use std::time::Instant;

use armkit::algo::{self, Reference};
use armkit::ik::SplitMix64;
use armkit::{Data, Model};

const POOL: usize = 1024;
const CALLS: usize = 20_000;
const BLOCKS: usize = 25;
const WARMUP_S: f64 = 0.3;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// (median, mean, min) per-call microseconds of `f(i)` for `i` cycling through the pool.
fn bench(mut f: impl FnMut(usize)) -> (f64, f64, f64) {
    let t = Instant::now();
    while t.elapsed().as_secs_f64() < WARMUP_S {
        for i in 0..1000 {
            f(i & (POOL - 1));
        }
    }
    let blocks: Vec<f64> = (0..BLOCKS)
        .map(|_| {
            let t0 = Instant::now();
            for i in 0..CALLS {
                f(i & (POOL - 1));
            }
            t0.elapsed().as_secs_f64() * 1e6 / CALLS as f64
        })
        .collect();
    let mean = blocks.iter().sum::<f64>() / BLOCKS as f64;
    let min = blocks.iter().cloned().fold(f64::INFINITY, f64::min);
    (median(blocks), mean, min)
}

fn load(arg: &str, tip: &str) -> Model {
    if arg.ends_with(".urdf") {
        let text = std::fs::read_to_string(arg).unwrap_or_else(|e| panic!("{arg}: {e}"));
        armkit::io::urdf::model_from_urdf(&text, None, Some(tip)).unwrap()
    } else {
        let mut m = armkit::models::load(arg).unwrap();
        m.set_end_effector(tip).unwrap();
        m
    }
}

fn main() {
    // cargo bench passes `--bench`; keep the positional arguments
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    if args.len() < 2 {
        eprintln!("usage: cargo bench -p armkit --bench native -- ROBOT.urdf|NAME TIP_LINK [OUT.json]");
        return;
    }
    let model = load(&args[0], &args[1]);
    let frame = model.frame_index(&args[1]).unwrap();
    let nq = model.nq;
    let mut rng = SplitMix64::new(1234);
    let mut draw = |lo: f64, hi: f64| {
        let (lo, hi) =
            if lo.is_finite() && hi.is_finite() { (lo, hi) } else { (-std::f64::consts::PI, std::f64::consts::PI) };
        rng.uniform(lo, hi)
    };
    let q: Vec<Vec<f64>> = (0..POOL).map(|_| (0..nq).map(|k| draw(model.lower[k], model.upper[k])).collect()).collect();
    let v: Vec<Vec<f64>> = (0..POOL).map(|_| (0..nq).map(|_| draw(-1.0, 1.0)).collect()).collect();
    let a: Vec<Vec<f64>> = (0..POOL).map(|_| (0..nq).map(|_| draw(-1.0, 1.0)).collect()).collect();
    let mut data = Data::new(&model);
    let mut sink = 0.0;
    let mut rows: Vec<(&str, (f64, f64, f64))> = Vec::new();
    rows.push((
        "fk+updateFramePlacements",
        bench(|i| {
            algo::forward_kinematics_frames(&model, &mut data, &q[i]);
            black_box(&data.world_from_frame);
        }),
    ));
    sink += data.world_from_frame[frame].trans.x;
    rows.push((
        "computeFrameJacobian",
        bench(|i| {
            black_box(algo::frame_jacobian(&model, &mut data, &q[i], frame, Reference::World));
        }),
    ));
    sink += data.jacobian[(0, 0)];
    rows.push((
        "rnea",
        bench(|i| {
            black_box(algo::inverse_dynamics(&model, &mut data, &q[i], &v[i], &a[i], &[]));
        }),
    ));
    rows.push((
        "crba",
        bench(|i| {
            black_box(algo::mass_matrix(&model, &mut data, &q[i]));
        }),
    ));
    rows.push((
        "aba",
        bench(|i| {
            black_box(algo::forward_dynamics(&model, &mut data, &q[i], &v[i], &a[i], &[]));
        }),
    ));
    rows.push((
        "computeGeneralizedGravity",
        bench(|i| {
            black_box(algo::gravity_torques(&model, &mut data, &q[i]));
        }),
    ));
    rows.push((
        "computeRNEADerivatives",
        bench(|i| {
            black_box(algo::inverse_dynamics_derivatives(&model, &mut data, &q[i], &v[i], &a[i], &[]));
        }),
    ));
    rows.push((
        "computeABADerivatives",
        bench(|i| {
            black_box(algo::forward_dynamics_derivatives(&model, &mut data, &q[i], &v[i], &a[i], &[]));
        }),
    ));
    // RNEA over 10,000 distinct states, one thread (total ms, median of 21 repetitions after one warm-up)
    let nb = 10_000;
    let mut tau = vec![0.0; nb * nq];
    let reps: Vec<f64> = (0..22)
        .map(|_| {
            let t0 = Instant::now();
            for k in 0..nb {
                let t = algo::inverse_dynamics(
                    &model,
                    &mut data,
                    &q[k % POOL],
                    &v[(k * 7) % POOL],
                    &a[(k * 13) % POOL],
                    &[],
                );
                tau[k * nq..(k + 1) * nq].copy_from_slice(t.as_slice());
            }
            t0.elapsed().as_secs_f64() * 1e3
        })
        .skip(1)
        .collect();
    let batch_ms = median(reps);
    sink += tau[0];

    println!("armkit native (criterion-free protocol of bench_pin.cpp) | {} nq={nq} ee={}", args[0], args[1]);
    for (name, (med, mean, min)) in &rows {
        println!("  {name:<28} median {med:8.4} us  mean {mean:8.4} us  min {min:8.4} us");
    }
    println!("  batch rnea 10k (1 thread): {batch_ms:.3} ms");
    if let Some(out) = args.get(2) {
        let robot = std::path::Path::new(&args[0]).file_stem().unwrap().to_string_lossy().to_string();
        let algos: Vec<String> = rows
            .iter()
            .map(|(n, (med, mean, min))| {
                format!(
                    "\"{n}\": {{\"median_us\": {med}, \"mean_us\": {mean}, \"min_us\": {min}, \"n_calls\": {}}}",
                    CALLS * BLOCKS
                )
            })
            .collect();
        let json = format!(
            "{{\"library\": \"armkit\", \"robots\": {{\"{robot}\": {{\"nq\": {nq}, \"algos\": {{{}}}, \"batch_rnea_10k\": {{\"loop_ms\": {batch_ms}, \"n\": {nb}}}}}}}, \"sink\": {sink}}}\n",
            algos.join(", ")
        );
        std::fs::write(out, json).unwrap();
    }
}
