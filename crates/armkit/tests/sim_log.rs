//! The log options: a state-only log (`LogContent::State`, what `mujoco.rollout` records) holds the same
//! states as the full log of the same run, and the derived quantities the loop reads from the forward
//! dynamics' kinematics (one-evaluation integrators) match independent energy and kinematics passes.

use std::sync::Arc;

use armkit::algo;
mod common;

use common::pd::Pd;

use armkit::sim::{Integrator, Log, LogContent, SimOptions, Simulation};

const INTEGRATORS: [Integrator; 4] =
    [Integrator::SemiImplicitEuler, Integrator::Euler, Integrator::Rk4, Integrator::Rk45];

fn panda_sim(integrator: Integrator) -> (Arc<armkit::Model>, Simulation, Vec<f64>) {
    let model = Arc::new(armkit::models::load("panda").unwrap());
    let mut sim = Simulation::new(model.clone());
    sim.set_options(SimOptions { integrator, rtol: 1e-8, atol: 1e-10, ..SimOptions::default() }).unwrap();
    let mut q0 = model.neutral();
    q0[0] += 0.4;
    q0[1] -= 0.3;
    q0[5] += 0.2;
    (model, sim, q0)
}

#[test]
fn a_state_log_holds_the_full_logs_states() {
    for integrator in INTEGRATORS {
        let (model, mut sim, q0) = panda_sim(integrator);
        let qref = model.neutral();
        for every in [1, 3] {
            let mut ctrl = Pd::new(qref.clone(), 200.0, 10.0);
            let qd0 = [0.1, -0.2, 0.3, 0.0, 0.5, -0.1, 0.2];
            sim.reset(Some(&q0), Some(&qd0)).unwrap();
            let mut full = sim.new_log(100, every, Some(&ctrl)).unwrap();
            sim.run_into(&mut full, 100, Some(&mut ctrl), every).unwrap();
            let end_full = sim.q().to_vec();
            sim.reset(Some(&q0), Some(&qd0)).unwrap();
            let mut state = sim.new_log_with(100, every, Some(&ctrl), LogContent::State).unwrap();
            sim.run_into(&mut state, 100, Some(&mut ctrl), every).unwrap();
            assert_eq!(state.content, LogContent::State);
            assert_eq!((state.rows, full.rows), (100usize.div_ceil(every), 100usize.div_ceil(every)));
            // the same run: identical states, counts and end state
            assert_eq!(state.t[..state.rows], full.t[..full.rows], "{integrator:?}");
            assert_eq!(state.q[..7 * state.rows], full.q[..7 * full.rows], "{integrator:?}");
            assert_eq!(state.qd[..7 * state.rows], full.qd[..7 * full.rows], "{integrator:?}");
            assert_eq!(state.saturation_count, full.saturation_count);
            assert_eq!(state.limit_count, full.limit_count);
            assert_eq!(sim.q(), &end_full[..]);
            // and nothing else is kept
            for buf in [&state.qdd, &state.tau, &state.tau_cmd, &state.ee_pose, &state.energy, &state.reference] {
                assert!(buf.is_empty());
            }
            // the full log's derived rows are there and finite
            assert!(full.energy[..full.rows].iter().all(|e| e.is_finite() && *e != 0.0));
        }
    }
}

#[test]
fn derived_rows_match_independent_passes() {
    for integrator in INTEGRATORS {
        let (model, mut sim, q0) = panda_sim(integrator);
        let mut ctrl = Pd::new(model.neutral(), 200.0, 10.0);
        sim.reset(Some(&q0), Some(&[0.3; 7])).unwrap();
        let log: Log = sim.run(0.05, Some(&mut ctrl), 2).unwrap();
        let ee = model.end_effector;
        let mut data = armkit::Data::new(&model);
        for i in 0..log.rows {
            let q = Log::row(&log.q, 7, i);
            let qd = Log::row(&log.qd, 7, i);
            // energy: 1/2 qd^T H qd by CRBA plus the potential of the centre of mass
            let h = algo::mass_matrix(&model, &mut data, q).clone();
            let v = armkit::math::DVec::from_column_slice(qd);
            let ke = 0.5 * v.dot(&(&h * &v));
            let pe = algo::potential_energy(&model, &mut data, q);
            let e = log.energy[i];
            assert!((e - (ke + pe)).abs() <= 1e-10 * (1.0 + e.abs()), "{integrator:?} row {i}: {e} vs {}", ke + pe);
            // pose: forward kinematics at the recorded state
            algo::forward_kinematics(&model, &mut data, q);
            let pose = algo::frame_placement(&model, &data, ee);
            let mut m = [0.0; 16];
            pose.write_row_major(&mut m);
            let row = Log::row(&log.ee_pose, 16, i);
            for k in 0..16 {
                assert!((row[k] - m[k]).abs() <= 1e-12, "{integrator:?} row {i} pose[{k}]");
            }
            // twist: the world Jacobian times qd
            algo::frame_jacobian(&model, &mut data, q, ee, algo::Reference::World);
            let tw = &data.jacobian * &v;
            let row = Log::row(&log.ee_twist, 6, i);
            for k in 0..6 {
                assert!((row[k] - tw[k]).abs() <= 1e-10, "{integrator:?} row {i} twist[{k}]: {} vs {}", row[k], tw[k]);
            }
        }
    }
}

/// Joint effects that exert no torque are skipped; switching them on and off again gives the same runs
/// as simulations built with those effects (and a damped run differs from the free one).
#[test]
fn switching_joint_effects_on_and_off() {
    let (_, mut sim, q0) = panda_sim(Integrator::Rk4);
    let free = armkit::sim::JointEffects {
        damping: vec![0.0; 7],
        friction: vec![0.0; 7],
        limits: false,
        ..sim.effects().clone()
    };
    let damped = armkit::sim::JointEffects { damping: vec![0.5; 7], friction: vec![0.2; 7], ..free.clone() };
    let run = |sim: &mut Simulation| {
        sim.reset(Some(&q0), Some(&[0.5; 7])).unwrap();
        sim.run(0.05, None, 1).unwrap()
    };
    let fresh = |fx: &armkit::sim::JointEffects| {
        let (_, mut s, _) = panda_sim(Integrator::Rk4);
        s.set_effects(fx.clone()).unwrap();
        run(&mut s)
    };
    sim.set_effects(free.clone()).unwrap();
    let a = run(&mut sim);
    sim.set_effects(damped.clone()).unwrap();
    let b = run(&mut sim);
    sim.set_effects(free.clone()).unwrap();
    let c = run(&mut sim);
    assert_eq!(a.q, fresh(&free).q);
    assert_eq!(b.q, fresh(&damped).q);
    assert_eq!(a.q, c.q);
    assert!(a.q != b.q);
    // the damped run loses energy the free one keeps (RK4, 50 ms: drift far below the loss)
    let n = a.rows - 1;
    let (ea, eb) = (a.energy[n] - a.energy[0], b.energy[n] - b.energy[0]);
    assert!(ea.abs() < 1e-6 && eb < -1e-3, "free {ea}, damped {eb}");
}
