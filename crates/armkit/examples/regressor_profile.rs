//! A fixed workload for instruction counting (`valgrind --tool=callgrind`): `N` calls of the joint-torque
//! regressor, or of one RNEA, on an embedded robot at varying states, so the two counts compare on a
//! loaded machine. `cargo build --release -p armkit --example regressor_profile`, then
//! `valgrind --tool=callgrind target/release/examples/regressor_profile regressor|rnea N [ROBOT]`; run it
//! with `N` and with 0 and divide the difference by `N`. Prints a checksum.

use armkit::algo::{self, regressor::RegressorWorkspace};
use armkit::Data;

fn main() -> armkit::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).map(String::as_str).unwrap_or("regressor");
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(10_000);
    let model = armkit::models::load(args.get(3).map(String::as_str).unwrap_or("panda"))?;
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
