//! The simulator's fuzz target: a robot, options (dt, integrator, tolerances, control period), joint
//! effects, contact planes and spheres, a force/torque sensor, pulse disturbances, q0/qd0, a controller
//! (any law of [`crate::control`], or none), a duration and a recording period; then a few open-loop
//! steps with fuzzed torques.

use armkit::math::Real;
use armkit::sim::{
    ContactPoint, Disturbance, ForceTorqueSensor, Integrator, LogContent, Plane, Pulse, SimOptions, Simulation,
};

use crate::control::{controller, LAWS};
use crate::gen::{assert_finite, configuration, frame, robot, Gen};

/// At most this many steps are run per input (longer runs are only sized, not run), which bounds the
/// time per input.
pub const MAX_RUN_STEPS: usize = 400;

const INTEGRATORS: [Integrator; 4] =
    [Integrator::SemiImplicitEuler, Integrator::Euler, Integrator::Rk4, Integrator::Rk45];

/// One fuzz input. The contract: no panic; `Ok` runs leave a finite state and finite logged rows.
pub fn run(bytes: &[u8]) {
    let mut g = Gen::new(bytes);
    let Some(model) = robot(&mut g) else { return };
    let nq = model.nq;
    let mut sim = Simulation::new(model.clone());
    let integrator = INTEGRATORS[g.below(4)];
    let options = SimOptions {
        dt: if g.flag() { 1e-3 } else { g.real(1e-5, 0.02) },
        integrator,
        rtol: if g.flag() { 1e-8 } else { g.real(1e-12, 1e-3) },
        atol: if g.flag() { 1e-10 } else { g.real(1e-14, 1e-3) },
        control_every: if g.below(8) == 0 { g.below(4) } else { 1 },
        max_velocity: if g.below(8) == 0 { g.real(0.0, 100.0) } else { 1e4 },
    };
    let trace = crate::gen::tracing();
    if trace {
        eprintln!("robot {} (nq {nq}), {options:?}", model.name);
    }
    let _ = sim.set_options(options);
    if g.flag() {
        let mut fx = sim.effects().clone();
        let n = if g.below(16) == 0 { nq + 1 } else { nq };
        fx.damping = g.reals(n, 0.0, 2.0);
        fx.friction = g.reals(n, 0.0, 2.0);
        fx.friction_velocity = g.real(0.0, 0.1);
        fx.limits = g.flag();
        fx.limit_time_constant = g.real(0.0, 0.1);
        fx.limit_damping_ratio = g.real(0.0, 2.0);
        fx.saturate = g.flag();
        let _ = sim.set_effects(fx);
    }
    if g.flag() {
        let mut planes = Vec::new();
        let mut points = Vec::new();
        for _ in 0..1 + g.below(2) {
            let p =
                Plane::new(g.vec3(-1.0, 1.0), g.vec3(-1.0, 1.0), g.real(0.0, 1e5), g.real(0.0, 10.0), g.real(0.0, 1.0));
            if let Ok(p) = p {
                planes.push(p);
            }
        }
        for _ in 0..1 + g.below(3) {
            points.push(ContactPoint {
                frame: frame(&mut g, &model),
                offset: g.vec3(-0.1, 0.1),
                radius: g.real(0.0, 0.1),
            });
        }
        let _ = sim.set_environment(planes, points);
    }
    if g.flag() {
        let s = ForceTorqueSensor::new(frame(&mut g, &model));
        let noise = g.vec6(0.0, 1.0);
        if let Ok(s) = s.with(g.vec6(-1.0, 1.0), noise, g.real(0.0, 200.0), g.byte() as u64) {
            let _ = sim.set_sensor(Some(s));
        }
    }
    for _ in 0..g.below(3) {
        let start = g.real(0.0, 0.2);
        let pulse = Pulse { wrench: g.vec6(-50.0, 50.0), start, end: start + g.real(-0.05, 0.2) };
        let _ = sim.add_disturbance(Disturbance { frame: frame(&mut g, &model), profile: Box::new(pulse) });
    }
    let q0 = configuration(&mut g, &model, 1.5);
    let n = if g.below(16) == 0 { nq + 1 } else { nq };
    let qd0 = g.reals(n, -2.0, 2.0);
    let reset = sim.reset(Some(&q0), g.flag().then_some(&qd0[..]));
    let mut ctrl = if g.flag() {
        let law = g.below(LAWS);
        controller(&mut g, &model, law)
    } else {
        None
    };
    let duration = g.real(0.0, 0.3);
    if trace {
        eprintln!(
            "q0 {q0:?}, reset {reset:?}, duration {duration}, {:?}, controller {:?}",
            sim.effects(),
            ctrl.as_ref().map(|c| c.name())
        );
    }
    let record_every = if g.below(8) == 0 { g.below(4) } else { 1 + g.below(3) };
    if reset.is_ok() {
        if let Ok(steps) = sim.steps_for(duration) {
            // RK45 on a hostile scenario (a 1e12 N m friction, a 1e300 stiffness) may take its full
            // RK45_MAX_SUBSTEPS per step (bounded, but ~1 s per step): one step shows it ends
            let limit = if integrator == Integrator::Rk45 && !g.plausible { 1 } else { MAX_RUN_STEPS };
            if steps <= limit {
                let content = if g.flag() { LogContent::Full } else { LogContent::State };
                if let Ok(mut log) = sim.new_log_with(steps, record_every.max(1), ctrl.as_deref(), content) {
                    let out = sim.run_into(&mut log, steps, ctrl.as_deref_mut(), record_every.max(1));
                    if trace {
                        eprintln!("run of {steps} steps -> {out:?}, {} rows", log.rows);
                    }
                    let rows = log.rows;
                    assert_finite("log q", &log.q[..rows * nq]);
                    assert_finite("log qd", &log.qd[..rows * nq]);
                    if out.is_ok() {
                        assert_finite("q after a run", sim.q());
                        assert_finite("qd after a run", sim.qd());
                    }
                }
            } else {
                // only sized: a huge run is refused or its log allocated fallibly, never an abort
                let _ = sim.new_log_with(steps.min(1 << 40), record_every.max(1), None, LogContent::State);
            }
        }
    }
    for _ in 0..g.below(4) {
        let n = if g.below(16) == 0 { nq + 1 } else { nq };
        let tau: Vec<Real> = g.reals(n, -100.0, 100.0);
        if sim.step(&tau).is_ok() {
            assert_finite("q after a step", sim.q());
        } else {
            break;
        }
    }
    let _ = (sim.contact_wrench(), sim.t(), sim.counts());
}
