//! The simulator on the embedded Panda: one step (semi-implicit Euler, RK4), a 1000-step run open loop
//! (full log, state-only log, one row) and with a PD law in the loop, recording every step.
//! `cargo bench -p armkit --bench sim -- --warm-up-time 1 --measurement-time 2`

use std::sync::Arc;

use armkit::control::{ControlInput, Controller};
use armkit::sim::{Integrator, JointEffects, LogContent, SimOptions, Simulation};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

/// A PD law plus gravity compensation written here (the project's controllers live elsewhere).
#[derive(Clone, Debug)]
struct PdGravity {
    model: Arc<armkit::Model>,
    data: armkit::Data,
    q_ref: Vec<f64>,
}

impl Controller for PdGravity {
    fn name(&self) -> &'static str {
        "BenchPdGravity"
    }
    fn nq(&self) -> usize {
        self.q_ref.len()
    }
    fn compute(&mut self, input: &ControlInput<'_>, tau: &mut [f64]) -> armkit::Result<()> {
        let g = armkit::algo::gravity_torques(&self.model, &mut self.data, input.q);
        for k in 0..tau.len() {
            tau[k] = 100.0 * (self.q_ref[k] - input.q[k]) - 10.0 * input.qd[k] + g[k];
        }
        Ok(())
    }
    fn reset(&mut self) {}
    fn diagnostics(&self) -> armkit::control::Diagnostics<'_> {
        armkit::control::Diagnostics { reference: &[], error: &[], ..Default::default() }
    }
}

fn sim(c: &mut Criterion) {
    let model = Arc::new(armkit::models::load("panda").unwrap());
    let nq = model.nq;
    for integrator in [Integrator::SemiImplicitEuler, Integrator::Rk4] {
        let mut s = Simulation::new(model.clone());
        s.set_options(SimOptions { integrator, ..SimOptions::default() }).unwrap();
        let fx = JointEffects {
            damping: vec![0.0; nq],
            friction: vec![0.0; nq],
            limits: false,
            saturate: false,
            ..s.effects().clone()
        };
        s.set_effects(fx).unwrap();
        let q0 = vec![0.3; nq];
        let name = integrator.name();
        s.reset(Some(&q0), None).unwrap();
        // the free Panda flails (semi-implicit Euler at 1 ms diverges after seconds): restart every 1000 steps
        let mut k = 0;
        c.bench_function(&format!("panda/sim_step_{name}"), |b| {
            b.iter(|| {
                k += 1;
                if k % 1000 == 0 {
                    s.reset(Some(&q0), None).unwrap();
                }
                s.step(black_box(&[0.0; 7])).unwrap();
            })
        });
        let mut log = s.new_log(1000, 1, None).unwrap();
        c.bench_function(&format!("panda/sim_run1000_{name}"), |b| {
            b.iter(|| {
                s.reset(Some(&q0), None).unwrap();
                s.run_into(&mut log, 1000, None, 1).unwrap();
            })
        });
        let mut state = s.new_log_with(1000, 1, None, LogContent::State).unwrap();
        c.bench_function(&format!("panda/sim_run1000_state_{name}"), |b| {
            b.iter(|| {
                s.reset(Some(&q0), None).unwrap();
                s.run_into(&mut state, 1000, None, 1).unwrap();
            })
        });
        let mut sparse = s.new_log(1000, 1000, None).unwrap();
        c.bench_function(&format!("panda/sim_run1000_record1_{name}"), |b| {
            b.iter(|| {
                s.reset(Some(&q0), None).unwrap();
                s.run_into(&mut sparse, 1000, None, 1000).unwrap();
            })
        });
        let mut ctrl = PdGravity { data: armkit::Data::new(&model), model: model.clone(), q_ref: vec![0.0; nq] };
        let mut log = s.new_log(1000, 1, Some(&ctrl)).unwrap();
        c.bench_function(&format!("panda/sim_run1000_pd_{name}"), |b| {
            b.iter(|| {
                s.reset(Some(&q0), None).unwrap();
                s.run_into(&mut log, 1000, Some(&mut ctrl), 1).unwrap();
            })
        });
    }
}

criterion_group!(benches, sim);
criterion_main!(benches);
