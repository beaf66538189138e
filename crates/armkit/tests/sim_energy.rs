//! The simulator conserves, dissipates and exchanges energy as physics says: RK4's energy error falls as
//! dt^4, the passive Panda keeps its energy within 1.5e-6 of its initial kinetic energy over 10 s at 0.1 ms, semi-implicit Euler does
//! not drift, viscous friction removes exactly the integral of `qd^T D qd`, and applied torques do
//! the work that the energy gains.

mod common;

use std::sync::Arc;

use armkit::sim::{Integrator, JointEffects, SimOptions, Simulation};

/// A passive simulation of the embedded robot `name`: no friction, no limits, no saturation.
fn passive(name: &str, dt: f64, integrator: Integrator) -> Simulation {
    common::sim::passive(armkit::models::load(name).unwrap(), dt, integrator)
}

/// A seeded pseudo-random state (q in [-1.5, 1.5], qd in [-1, 1]).
fn random_state(nq: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = armkit::sim::Rng::new(seed);
    let q = (0..nq).map(|_| 3.0 * rng.uniform() - 1.5).collect();
    let qd = (0..nq).map(|_| 2.0 * rng.uniform() - 1.0).collect();
    (q, qd)
}

fn energy(sim: &Simulation) -> f64 {
    let model = sim.model().clone();
    let mut data = armkit::Data::new(&model);
    armkit::algo::kinetic_energy(&model, &mut data, sim.q(), sim.qd())
        + armkit::algo::potential_energy(&model, &mut data, sim.q())
}

/// Max |E(t) - E(0)| over a run of `duration`.
fn energy_drift(name: &str, dt: f64, integrator: Integrator, duration: f64, seed: u64) -> (f64, f64) {
    let mut sim = passive(name, dt, integrator);
    let (q, qd) = random_state(sim.model().nq, seed);
    sim.reset(Some(&q), Some(&qd)).unwrap();
    let e0 = energy(&sim);
    let log = sim.run(duration, None, 1).unwrap();
    let mut worst = (energy(&sim) - e0).abs();
    for e in &log.energy {
        worst = worst.max((e - e0).abs());
    }
    (worst, e0)
}

#[test]
fn rk4_energy_error_falls_as_dt_to_the_fourth() {
    let dts = [4e-3, 2e-3, 1e-3];
    let errs: Vec<f64> = dts.iter().map(|&dt| energy_drift("panda", dt, Integrator::Rk4, 0.5, 3).0).collect();
    for w in 0..dts.len() - 1 {
        let slope = (errs[w] / errs[w + 1]).ln() / (dts[w] / dts[w + 1]).ln();
        assert!(slope > 3.5 && slope < 5.5, "slope {slope} between dt {} and {} (errors {errs:?})", dts[w], dts[w + 1]);
    }
}

#[test]
fn rk4_keeps_the_flailing_panda_energy_within_1_5e6_of_its_kinetic_energy_over_10_s() {
    let (worst, _) = energy_drift("panda", 1e-4, Integrator::Rk4, 10.0, 11);
    // relative to the initial kinetic energy, a scale independent of the potential's origin (issue 16
    // item 11); measured 1.4e-7 of it
    let model = armkit::models::load("panda").unwrap();
    let (q, qd) = random_state(7, 11);
    let t0 = armkit::algo::kinetic_energy(&model, &mut armkit::Data::new(&model), &q, &qd);
    assert!(worst < 1.5e-6 * t0, "energy error {worst} J, initial kinetic energy {t0} J");
}

/// A rigid pendulum on one revolute joint (constant inertia: a separable Hamiltonian, for which
/// semi-implicit Euler is symplectic).
fn pendulum(integrator: Integrator, dt: f64) -> Simulation {
    let xml = "<robot name='pendulum'><link name='base'/><link name='bob'><inertial><mass value='1.3'/>\
        <origin xyz='0 0 -0.6'/><inertia ixx='0.02' iyy='0.02' izz='0.01' ixy='0' ixz='0' iyz='0'/></inertial></link>\
        <joint name='hinge' type='continuous'><parent link='base'/><child link='bob'/><axis xyz='1 0 0'/></joint></robot>";
    let model = armkit::io::urdf::parse_urdf(xml).unwrap().build().unwrap();
    let mut sim = Simulation::new(Arc::new(model));
    sim.set_options(SimOptions { dt, integrator, ..SimOptions::default() }).unwrap();
    let fx = JointEffects {
        damping: vec![0.0],
        friction: vec![0.0],
        limits: false,
        saturate: false,
        ..sim.effects().clone()
    };
    sim.set_effects(fx).unwrap();
    sim
}

#[test]
fn semi_implicit_euler_has_no_secular_drift_and_explicit_euler_has() {
    // a large swing (2.5 rad amplitude) for 200 periods at dt = 10 ms
    let run = |integrator, duration: f64| {
        let mut sim = pendulum(integrator, 1e-2);
        sim.reset(Some(&[2.5]), Some(&[0.0])).unwrap();
        let e0 = energy(&sim);
        let log = sim.run(duration, None, 1).unwrap();
        let n = log.rows;
        let worst = |a: usize, b: usize| log.energy[a..b].iter().map(|e| (e - e0).abs()).fold(0.0, f64::max);
        let mean = |a: usize, b: usize| log.energy[a..b].iter().sum::<f64>() / (b - a) as f64 - e0;
        (worst(0, n / 10), worst(9 * n / 10, n), mean(0, n / 10), mean(9 * n / 10, n), e0)
    };
    let (w0, w1, m0, m1, e0) = run(Integrator::SemiImplicitEuler, 300.0);
    assert!(w0 > 1e-4 * e0.abs(), "a first-order method has an O(dt) energy error ({w0} J)");
    assert!(w1 < 1.5 * w0, "semi-implicit Euler: worst error {w0} J in the first 30 s, {w1} J in the last");
    assert!((m1 - m0).abs() < 0.2 * w0, "semi-implicit Euler: mean error {m0} J, then {m1} J");
    let (_, w1e, m0e, m1e, _) = run(Integrator::Euler, 30.0);
    assert!(m1e > m0e + 5.0 * w0 && w1e > 5.0 * w0, "explicit Euler gains energy: {m0e} J then {m1e} J");
}

#[test]
fn semi_implicit_euler_converges_at_first_order_on_the_panda() {
    // the Panda's mass matrix depends on q (not separable): semi-implicit Euler in velocities is not
    // symplectic there, its energy error is O(dt) and grows with time; this checks the order
    let errs: Vec<f64> = [2e-4, 1e-4, 5e-5]
        .iter()
        .map(|&dt| energy_drift("panda", dt, Integrator::SemiImplicitEuler, 0.5, 3).0)
        .collect();
    for w in 0..2 {
        let slope = (errs[w] / errs[w + 1]).log2();
        assert!(slope > 0.8 && slope < 1.3, "slope {slope} (errors {errs:?})");
    }
}

#[test]
fn viscous_friction_removes_exactly_the_integral_of_qd_d_qd() {
    let mut sim = passive("panda", 1e-4, Integrator::Rk4);
    let d: Vec<f64> = (0..7).map(|k| 0.2 + 0.1 * k as f64).collect();
    let mut fx = sim.effects().clone();
    fx.damping = d.clone();
    sim.set_effects(fx).unwrap();
    let (q, qd) = random_state(7, 21);
    sim.reset(Some(&q), Some(&qd)).unwrap();
    let e0 = energy(&sim);
    let log = sim.run(1.0, None, 1).unwrap();
    let e1 = energy(&sim);
    // trapezoid over the recorded rows and the final state
    let power = |qd: &[f64]| -> f64 { (0..7).map(|k| d[k] * qd[k] * qd[k]).sum() };
    let mut p: Vec<f64> = (0..log.rows).map(|i| power(&log.qd[7 * i..7 * i + 7])).collect();
    p.push(power(sim.qd()));
    let dissipated: f64 = p.windows(2).map(|w| 0.5 * (w[0] + w[1]) * 1e-4).sum();
    assert!(dissipated > 0.01, "too little motion to test ({dissipated} J)");
    assert!(((e0 - e1) - dissipated).abs() < 1e-6 * dissipated, "lost {} J, dissipated {dissipated} J", e0 - e1);
    // and the energy never rises
    assert!(log.energy.windows(2).all(|w| w[1] <= w[0] + 1e-9 * e0.abs()));
}

/// A test-local controller: a torque that varies in time, held between control instants.
#[derive(Clone, Debug)]
struct Wobble;

impl armkit::control::Controller for Wobble {
    fn name(&self) -> &'static str {
        "Wobble"
    }
    fn nq(&self) -> usize {
        7
    }
    fn compute(&mut self, input: &armkit::control::ControlInput<'_>, tau: &mut [f64]) -> armkit::Result<()> {
        for (k, t) in tau.iter_mut().enumerate() {
            *t = 3.0 * (2.0 * input.t + k as f64).sin();
        }
        Ok(())
    }
    fn reset(&mut self) {}
    fn reference(&self) -> &[f64] {
        &[]
    }
    fn error(&self) -> &[f64] {
        &[]
    }
    fn box_clone(&self) -> Box<dyn armkit::control::Controller> {
        Box::new(self.clone())
    }
    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

#[test]
fn applied_torques_do_the_work_the_energy_gains() {
    let mut sim = passive("panda", 2e-4, Integrator::Rk4);
    let mut opts = sim.options().clone();
    opts.control_every = 5;
    sim.set_options(opts).unwrap();
    let (q, qd) = random_state(7, 8);
    sim.reset(Some(&q), Some(&qd)).unwrap();
    let e0 = energy(&sim);
    let mut ctrl = Wobble;
    let log = sim.run(1.0, Some(&mut ctrl), 1).unwrap();
    let e1 = energy(&sim);
    // the torque is constant over each step, so its work is exactly tau_k . (q_{k+1} - q_k)
    let mut work = 0.0;
    for i in 0..log.rows {
        let q_next = if i + 1 < log.rows { &log.q[7 * (i + 1)..7 * (i + 2)] } else { sim.q() };
        for k in 0..7 {
            work += log.tau[7 * i + k] * (q_next[k] - log.q[7 * i + k]);
        }
    }
    assert!(work.abs() > 0.1, "too little work to test ({work} J)");
    assert!(((e1 - e0) - work).abs() < 1e-7 * (1.0 + work.abs()), "gained {} J, work {work} J", e1 - e0);
    // zero-order hold: the command changes only every 5 steps
    for i in 1..log.rows {
        let same = log.tau_cmd[7 * i..7 * i + 7] == log.tau_cmd[7 * (i - 1)..7 * i];
        assert_eq!(same, i % 5 != 0, "row {i}");
    }
}

#[test]
fn rk45_meets_its_tolerance_against_rk4_at_a_tiny_step() {
    let (q, qd) = random_state(7, 2);
    let mut reference = passive("panda", 2e-5, Integrator::Rk4);
    reference.reset(Some(&q), Some(&qd)).unwrap();
    reference.run(0.2, None, 1000).unwrap();
    let mut sim = passive("panda", 1e-2, Integrator::Rk45);
    let mut o = sim.options().clone();
    o.rtol = 1e-10;
    o.atol = 1e-10;
    sim.set_options(o).unwrap();
    sim.reset(Some(&q), Some(&qd)).unwrap();
    sim.run(0.2, None, 1).unwrap();
    let err = (0..7).map(|k| (sim.q()[k] - reference.q()[k]).abs()).fold(0.0, f64::max);
    assert!(err < 1e-7, "rk45 at dt = 10 ms vs rk4 at 20 us: {err} rad");
    // and a plain RK4 at 10 ms is far worse, so the sub-steps did the work
    let mut coarse = passive("panda", 1e-2, Integrator::Rk4);
    coarse.reset(Some(&q), Some(&qd)).unwrap();
    coarse.run(0.2, None, 1).unwrap();
    let err4 = (0..7).map(|k| (coarse.q()[k] - reference.q()[k]).abs()).fold(0.0, f64::max);
    assert!(err4 > 100.0 * err, "rk4 at 10 ms: {err4} rad");
}
