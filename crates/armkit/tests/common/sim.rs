//! A passive simulation for the simulator's tests: no joint damping or friction, no limits, no
//! saturation, so that energy, contact and sensor closed forms hold exactly.

use std::sync::Arc;

use armkit::sim::{Integrator, JointEffects, SimOptions, Simulation};
use armkit::Model;

/// `model` simulated with step `dt` and `integrator`, every joint effect off.
pub fn passive(model: Model, dt: f64, integrator: Integrator) -> Simulation {
    let nq = model.nq;
    let mut sim = Simulation::new(Arc::new(model));
    sim.set_options(SimOptions { dt, integrator, ..SimOptions::default() }).unwrap();
    let effects = JointEffects {
        damping: vec![0.0; nq],
        friction: vec![0.0; nq],
        limits: false,
        saturate: false,
        ..sim.effects().clone()
    };
    sim.set_effects(effects).unwrap();
    sim
}
