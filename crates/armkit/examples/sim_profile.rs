//! A fixed simulator workload for profiling (`valgrind --tool=callgrind`): the embedded Panda, no joint
//! effects, 1000 steps from `q = 0.3`. `cargo run --release -p armkit --example sim_profile -- MODE`
//! with MODE one of `step`, `full`, `state`, `sparse` and an optional integrator name (default
//! `semi_implicit_euler`).

use std::sync::Arc;

use armkit::sim::{Integrator, JointEffects, LogContent, SimOptions, Simulation};

fn main() -> armkit::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let mode = args.get(1).map_or("full", |s| s.as_str());
    let integrator: Integrator = args.get(2).map_or("semi_implicit_euler", |s| s.as_str()).parse()?;
    let model = Arc::new(armkit::models::load("panda")?);
    let nq = model.nq;
    let mut s = Simulation::new(model);
    s.set_options(SimOptions { integrator, ..SimOptions::default() })?;
    let fx = JointEffects {
        damping: vec![0.0; nq],
        friction: vec![0.0; nq],
        limits: false,
        saturate: false,
        ..s.effects().clone()
    };
    s.set_effects(fx)?;
    let q0 = vec![0.3; nq];
    let n = 1000;
    s.reset(Some(&q0), None)?;
    match mode {
        "step" => {
            let tau = vec![0.0; nq];
            for _ in 0..n {
                s.step(&tau)?;
            }
        }
        _ => {
            let (every, content) = match mode {
                "full" => (1, LogContent::Full),
                "state" => (1, LogContent::State),
                _ => (n, LogContent::Full),
            };
            let mut log = s.new_log_with(n, every, None, content)?;
            s.run_into(&mut log, n, None, every)?;
            println!("{} rows, q[last] = {:?}", log.rows, &log.q[(log.rows - 1) * nq..log.rows * nq]);
        }
    }
    println!("t = {}, q = {:?}", s.t(), s.q());
    Ok(())
}
