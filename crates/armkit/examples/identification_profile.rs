//! Fixed workloads for instruction counting (`valgrind --tool=callgrind`), so figures compare on a loaded
//! machine. `cargo build --release -p armkit --example identification_profile`, then
//! `valgrind --tool=callgrind target/release/examples/identification_profile MODE N [ROBOT]`:
//!
//! - `regressor` / `rnea`: `N` calls of the joint-torque regressor or of one RNEA on an embedded robot at
//!   varying states; run with `N` and with 0 and divide the difference by `N`;
//! - `identify`: `identify` on `N` seconds of 1 kHz data of the embedded Panda with friction (the bench's
//!   log); add `--toggle-collect='*identify*'` to count only the estimation.
//!
//! Prints a checksum.

use armkit::algo::{self, regressor::RegressorWorkspace};
use armkit::identification::{self, Columns, ExcitationOptions, IdentifyOptions};
use armkit::trajectory::JointTrajectory;
use armkit::Data;

fn main() -> armkit::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).map(String::as_str).unwrap_or("regressor");
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(10_000);
    let model = armkit::models::load(args.get(3).map(String::as_str).unwrap_or("panda"))?;
    if which == "identify" {
        return identify(&model, n as f64);
    }
    let nq = model.nq;
    let (mut data, mut ws) = (Data::new(&model), RegressorWorkspace::new(&model));
    let mut q: Vec<f64> = (0..nq).map(|k| 0.3 + 0.17 * k as f64).collect();
    let qd: Vec<f64> = (0..nq).map(|k| 0.5 - 0.2 * k as f64).collect();
    let qdd: Vec<f64> = (0..nq).map(|k| -0.4 + 0.15 * k as f64).collect();
    let mut sum = 0.0;
    for k in 0..n {
        q[k % nq] += 1e-4;
        sum += match which {
            "rnea" => algo::rnea(&model, &mut data, &q, &qd, &qdd, &[])[k % nq],
            _ => algo::joint_torque_regressor(&model, &mut data, &mut ws, &q, &qd, &qdd)[(k % nq, k % 60)],
        };
    }
    println!("{which} x {n}: checksum {sum:.12e}");
    Ok(())
}

/// `identify` on `duration` seconds of 1 kHz exact torques of `model` with viscous 0.5 and Coulomb 0.8
/// friction along an excitation trajectory.
fn identify(model: &armkit::Model, duration: f64) -> armkit::Result<()> {
    let cols = Columns::default();
    let base = identification::base_parameters(model, &cols, 200, 0)?;
    let mut opts = ExcitationOptions::new(duration);
    opts.iterations = 10;
    let traj = identification::excitation_trajectory(model, &base, &opts)?.trajectory;
    let mut truth = model.clone();
    truth.damping = vec![0.5; model.nq];
    truth.friction = vec![0.8; model.nq];
    let mut data = Data::new(&truth);
    let (mut t, mut q, mut tau) = (vec![], vec![], vec![]);
    let nq = model.nq;
    let (mut qi, mut qdi, mut qddi) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
    for i in 0..(duration * 1000.0).round() as usize {
        let ti = i as f64 * 1e-3;
        traj.eval(ti, &mut qi, &mut qdi, &mut qddi);
        t.push(ti);
        q.extend_from_slice(&qi);
        tau.extend_from_slice(identification::predict(&truth, &mut data, &cols, (&qi, &qdi, &qddi)));
    }
    let res = identification::identify(model, &t, &q, &tau, None, &IdentifyOptions::default())?;
    println!("identify {duration} s: checksum {:.12e}", res.base_parameters.iter().sum::<f64>());
    Ok(())
}
