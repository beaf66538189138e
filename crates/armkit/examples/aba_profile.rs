//! A fixed forward-dynamics workload for instruction counting (`valgrind --tool=callgrind`): 10,000
//! calls of `algo::forward_dynamics` on the embedded Panda at varying states, no external wrenches.
//! `cargo build --release -p armkit --example aba_profile`; prints a checksum of the accelerations.

use armkit::algo::forward_dynamics;
use armkit::Data;

fn main() -> armkit::Result<()> {
    let model = armkit::models::load("panda")?;
    let nq = model.nq;
    let mut data = Data::new(&model);
    let mut q = vec![0.3; nq];
    let qd = vec![0.2; nq];
    let tau = vec![0.1; nq];
    let mut sum = 0.0;
    for k in 0..10_000 {
        q[k % nq] += 1e-4;
        let qdd = forward_dynamics(&model, &mut data, &q, &qd, &tau, &[]);
        sum += qdd[k % nq];
    }
    println!("checksum {sum:.12e}");
    Ok(())
}
