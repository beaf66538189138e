//! The TRAC-IK evaluation protocol (Beeson and Ames, "TRAC-IK: An open-source library for improved
//! solving of generic inverse kinematics", Humanoids 2015): sample `N` configurations uniformly within
//! the joint limits, compute their end-effector pose by FK, and solve the full 6-D pose back to `1e-5`
//! (m and rad) with a 5 ms budget, once from the mid-limit seed and once from a random seed. Every solve,
//! failures included, counts in the timings. Besides wall-clock times it reports each solve's on-CPU time
//! (thread CPU clock) and the failures that hit the wall-clock budget while on a CPU for less than half of
//! it (the thread was preempted: machine load, not the solver).
//!
//! `cargo run --release -p armkit --example ik_protocol -- panda 10000` (robots: the embedded `panda`,
//! `iiwa14`, `ur5`; the DH-table arms `panda_dh`, `iiwa14_dh`, `ur5_dh`, `puma560`, `kuka_kr`; or a path to
//! a URDF file, optionally followed by the tip link: `-- path/ur5.urdf 10000 tool0`).

#[path = "../tests/ik_common/mod.rs"]
mod ik_common;

use armkit::ik::{self, IkOptions, IkWorkspace, SplitMix64};
use armkit::{algo, Data, Model};
use std::time::{Duration, Instant};

fn load(name: &str, tip: Option<&str>) -> Model {
    match name {
        "panda_dh" => ik_common::panda(),
        "iiwa14_dh" => ik_common::iiwa14(),
        "ur5_dh" => ik_common::ur5(),
        "puma560" => ik_common::puma560(),
        "kuka_kr" => ik_common::kuka_kr(),
        path if path.ends_with(".urdf") => {
            let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
            let b = armkit::io::urdf::parse_urdf(&text).unwrap_or_else(|e| panic!("{e}"));
            let mut m = b.build_chain(None, tip).unwrap_or_else(|e| panic!("{e}"));
            if let Some(t) = tip {
                m.set_end_effector(t).unwrap_or_else(|e| panic!("{e}"));
            }
            m
        }
        other => armkit::models::load(other).unwrap_or_else(|e| panic!("{e}")),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map(String::as_str).unwrap_or("panda");
    let n: usize = args.get(2).map(|s| s.parse().expect("N must be an integer")).unwrap_or(10_000);
    let model = load(name, args.get(3).map(String::as_str));
    let frame = model.end_effector;
    let mut data = Data::new(&model);
    let mut ws = IkWorkspace::new(&model);
    let opts = IkOptions {
        position_tolerance: 1e-5,
        rotation_tolerance: 1e-5,
        // the protocol's budget is wall-clock time (5 ms), with the iteration bound set out of its way
        max_time: Some(Duration::from_millis(5)),
        max_iterations: 100_000,
        ..IkOptions::default()
    };
    let mut opts = opts;
    if let Ok(v) = std::env::var("IK_PER_RESTART") {
        opts.iterations_per_restart = v.parse().unwrap();
    }
    if let Ok(v) = std::env::var("IK_BUDGET_MS") {
        // a long budget makes a run deterministic (e.g. under valgrind), never for the protocol's figures
        opts.max_time = Some(Duration::from_millis(v.parse().unwrap()));
    }
    if let Ok(v) = std::env::var("IK_DAMPING") {
        opts.initial_damping = v.parse().unwrap();
    }
    let mut rng = SplitMix64::new(42);
    let mid = ik::mid_limits(&model);
    let samples: Vec<_> = (0..n).map(|_| ik_common::random_q(&model, &mut rng)).collect();
    println!(
        "robot {} (nq = {}), {} targets, tolerance 1e-5, budget {} ms",
        model.name,
        model.nq,
        n,
        opts.max_time.map_or(0, |t| t.as_millis())
    );
    for variant in ["mid-limit seed", "random seed"] {
        let mut times = Vec::with_capacity(n);
        let (mut ok, mut violations, mut iters, mut restarts, mut preempted) = (0, 0, 0, 0, 0);
        let mut solve_cpu = 0.0;
        for (i, q) in samples.iter().enumerate() {
            algo::forward_kinematics(&model, &mut data, q);
            let target = algo::frame_placement(&model, &data, frame);
            let seed = if variant == "random seed" { ik_common::random_q(&model, &mut rng) } else { mid.clone() };
            let o = IkOptions { rng_seed: i as u64, ..opts.clone() };
            let c0 = thread_cpu_us();
            let t0 = Instant::now();
            let s = ik::solve_in_place(&model, &mut ws, &target, frame, Some(&seed), &o).unwrap();
            let wall = t0.elapsed().as_secs_f64() * 1e6;
            let on_cpu = thread_cpu_us().zip(c0).map(|(a, b)| a - b);
            times.push(wall);
            solve_cpu += on_cpu.unwrap_or(f64::NAN);
            // a failure that ran out of wall-clock budget while on a CPU for less than half of it
            if !s.success
                && o.max_time.is_some_and(|t| wall >= 1e6 * t.as_secs_f64())
                && on_cpu.is_some_and(|c| 2.0 * c < wall)
            {
                preempted += 1;
            }
            let sol = ws.solution();
            if (0..model.nq).any(|k| sol[k] < model.lower[k] || sol[k] > model.upper[k]) {
                violations += 1;
            }
            if !s.success && std::env::var("IK_VERBOSE").is_ok() {
                println!(
                    "    fail #{i}: q_true {q:.3?} err ({:.1e}, {:.1e}) restarts {}",
                    s.position_error, s.rotation_error, s.restarts
                );
            }
            ok += s.success as usize;
            iters += s.iterations;
            restarts += s.restarts;
        }
        let mean = times.iter().sum::<f64>() / n as f64;
        times.sort_by(|a, b| a.partial_cmp(b).unwrap());
        println!(
            "  {variant:15}: success {:.2} % ({ok}/{n}), limit violations {violations}, mean {:.1} us, median {:.1} us, \
             p99 {:.1} us, mean iterations {:.1}, mean restarts {:.2}; on-CPU mean per solve {:.1} us; \
             failures timed out while preempted {preempted}",
            100.0 * ok as f64 / n as f64,
            mean,
            times[n / 2],
            times[(n * 99) / 100],
            iters as f64 / n as f64,
            restarts as f64 / n as f64,
            solve_cpu / n as f64,
        );
    }
}

/// This thread's time on a CPU so far (us), `clock_gettime(CLOCK_THREAD_CPUTIME_ID)` (Linux; `None`
/// elsewhere): wall-clock timings on a loaded machine include time spent waiting for a core.
#[cfg(target_os = "linux")]
fn thread_cpu_us() -> Option<f64> {
    #[repr(C)]
    struct Timespec {
        sec: i64,
        nsec: i64,
    }
    extern "C" {
        fn clock_gettime(clock: i32, ts: *mut Timespec) -> i32;
    }
    const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
    let mut ts = Timespec { sec: 0, nsec: 0 };
    // SAFETY: `ts` is a valid, writable timespec (64-bit Linux layout) and the clock id is a constant.
    let rc = unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    (rc == 0).then_some(ts.sec as f64 * 1e6 + ts.nsec as f64 * 1e-3)
}

#[cfg(not(target_os = "linux"))]
fn thread_cpu_us() -> Option<f64> {
    None
}
