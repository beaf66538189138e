//! Implicit joint damping (issue 14): one semi-implicit Euler step with damping `D` and armature `A` equals
//! the step solved densely here, `(H + dt D) qdd = tau - h - D qd` (H from CRBA, armature included; h from
//! RNEA; an LU solve), then `qd' = qd + dt qdd`, `q' = q + dt qd'`; the extra-diagonal ABA with a zero
//! diagonal is the plain ABA bit for bit; and explicit integrators diverge on stiff damping with an error
//! that names the cure.

mod common;

use armkit::algo;
use armkit::sim::{Integrator, JointEffects, SimOptions};
use armkit::Data;
use nalgebra::{DMatrix, DVector};

fn panda_with_armature() -> armkit::Model {
    let mut model = armkit::models::load("panda").unwrap();
    for (k, a) in model.armature.iter_mut().enumerate() {
        *a = 0.05 / (k as f64 + 1.0);
    }
    model
}

#[test]
fn a_semi_implicit_step_solves_h_plus_dt_d() {
    let model = panda_with_armature();
    let nq = model.nq;
    let damping: Vec<f64> = (0..nq).map(|k| 1.0 + 3.0 * k as f64).collect();
    let dt = 2e-3;
    let mut sim = common::sim::passive(model.clone(), dt, Integrator::SemiImplicitEuler);
    sim.set_effects(JointEffects { damping: damping.clone(), ..sim.effects().clone() }).unwrap();
    let q: Vec<f64> = (0..nq).map(|k| 0.3 * (k as f64 + 1.0).sin()).collect();
    let qd: Vec<f64> = (0..nq).map(|k| 1.5 * (2.0 * k as f64 + 0.5).cos()).collect();
    let tau: Vec<f64> = (0..nq).map(|k| 2.0 - 0.5 * k as f64).collect();
    sim.reset(Some(&q), Some(&qd)).unwrap();
    sim.step(&tau).unwrap();

    // the dense oracle
    let mut data = Data::new(&model);
    let mut a = DMatrix::from(algo::mass_matrix(&model, &mut data, &q).clone());
    let h = algo::nonlinear_effects(&model, &mut data, &q, &qd).clone();
    for k in 0..nq {
        a[(k, k)] += dt * damping[k];
    }
    let rhs = DVector::from_fn(nq, |k, _| tau[k] - h[k] - damping[k] * qd[k]);
    let qdd = a.lu().solve(&rhs).unwrap();
    for k in 0..nq {
        let qd1 = qd[k] + dt * qdd[k];
        let q1 = q[k] + dt * qd1;
        assert!((sim.qd()[k] - qd1).abs() < 1e-12 * (1.0 + qd1.abs()), "qd[{k}]: {} vs {qd1}", sim.qd()[k]);
        assert!((sim.q()[k] - q1).abs() < 1e-14 * (1.0 + q1.abs()), "q[{k}]");
        assert!((sim.qdd()[k] - qdd[k]).abs() < 1e-10 * (1.0 + qdd[k].abs()), "qdd[{k}]");
    }
    // with the damping treated explicitly (RK4's right-hand side) the acceleration differs by O(dt D)
    let explicit = algo::forward_dynamics(
        &model,
        &mut data,
        &q,
        &qd,
        &(0..nq).map(|k| tau[k] - damping[k] * qd[k]).collect::<Vec<_>>(),
        &[],
    )
    .clone();
    assert!((0..nq).any(|k| (explicit[k] - qdd[k]).abs() > 1e-3));
}

#[test]
fn a_zero_extra_diagonal_is_the_plain_aba_bit_for_bit() {
    let model = panda_with_armature();
    let nq = model.nq;
    let mut data = Data::new(&model);
    let q: Vec<f64> = (0..nq).map(|k| 0.2 * k as f64 - 0.5).collect();
    let qd: Vec<f64> = (0..nq).map(|k| 0.1 * k as f64).collect();
    let tau = vec![0.7; nq];
    let plain = algo::forward_dynamics(&model, &mut data, &q, &qd, &tau, &[]).clone();
    let extra = algo::forward_dynamics_with_diagonal(&model, &mut data, &q, &qd, &tau, &[], &vec![0.0; nq]).clone();
    assert_eq!(plain, extra);
}

#[test]
fn explicit_integrators_on_stiff_damping_say_why_and_what_to_use() {
    // 50 N m s on every joint at dt = 5 ms: dt D / H_kk >> 2 at the wrist
    let model = armkit::models::load("panda").unwrap();
    let nq = model.nq;
    for integrator in [Integrator::Euler, Integrator::Rk4] {
        let mut sim = common::sim::passive(model.clone(), 5e-3, integrator);
        sim.set_effects(JointEffects { damping: vec![50.0; nq], ..sim.effects().clone() }).unwrap();
        sim.reset(Some(&model.neutral()), Some(&vec![1.0; nq])).unwrap();
        let err = sim.run(1.0, None, 1).unwrap_err().to_string();
        assert!(err.contains("too stiff") && err.contains("semi_implicit_euler"), "{err}");
        // the semi-implicit Euler runs it
        sim.set_options(SimOptions { integrator: Integrator::SemiImplicitEuler, ..sim.options().clone() }).unwrap();
        sim.reset(Some(&model.neutral()), Some(&vec![1.0; nq])).unwrap();
        sim.run(1.0, None, 1).unwrap();
        assert!(sim.qd().iter().all(|v| v.is_finite() && v.abs() < 5.0));
    }
}
