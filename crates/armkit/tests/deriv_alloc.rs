//! The dynamics derivatives and the LQR law allocate nothing (issue 18): a counting global allocator
//! watches `inverse_dynamics_derivatives` and `forward_dynamics_derivatives` (with and without external
//! wrenches) on every embedded model and on a random tree with mimic joints, `Lqr::compute`, DDP iterations
//! (`Ddp::solve`, `shift_and_rollout`) and the MPC's updates (`Mpc::compute`).

mod common;

use common::alloc::{allocations, Counting};
use common::random_model::{random_builder, MIMIC};

use armkit::algo::{self, ExternalWrench};
use armkit::control::{ControlInput, Controller, Lqr, Mpc, Sensors};
use armkit::math::{DMat, Mat3, Vec3};
use armkit::optimize::{Cost, CostKind, Ddp, DdpOptions, DdpProblem};
use armkit::{Data, Model};

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn derivatives_allocate_nothing() {
    let before = allocations();
    std::hint::black_box(vec![0u8; 16]);
    assert!(allocations() > before, "the counter sees allocations");
    let mut models: Vec<Model> = armkit::models::names().iter().map(|n| armkit::models::load(n).unwrap()).collect();
    models.push(random_builder(5, MIMIC).build().unwrap());
    for model in &models {
        let nq = model.nq;
        let mut data = Data::new(model);
        let q: Vec<f64> = (0..nq).map(|k| 0.3 + 0.1 * k as f64).collect();
        let qd: Vec<f64> = (0..nq).map(|k| 0.5 - 0.2 * k as f64).collect();
        let f_ext = [ExternalWrench::new(model.end_effector, Vec3::new(1.0, 2.0, 3.0), Vec3::new(0.1, 0.2, 0.3))];
        let before = allocations();
        for w in [&f_ext[..], &[]] {
            algo::inverse_dynamics_derivatives(model, &mut data, &q, &qd, &q, w);
            algo::forward_dynamics_derivatives(model, &mut data, &q, &qd, &q, w);
        }
        let n = allocations() - before;
        assert_eq!(n, 0, "{}: {n} allocations", model.name);
    }
    let model = std::sync::Arc::new(armkit::models::load("panda").unwrap());
    let nq = model.nq;
    let q = vec![0.1; nq];
    let mut lqr = Lqr::new(model, q.clone(), &DMat::identity(2 * nq, 2 * nq), &DMat::identity(nq, nq), None).unwrap();
    let mut tau = vec![0.0; nq];
    let s = Sensors::default();
    let before = allocations();
    lqr.compute(&ControlInput { t: 0.0, q: &q, qd: &q, sensors: &s }, &mut tau).unwrap();
    assert_eq!(allocations() - before, 0, "Lqr::compute allocates");

    // DDP iterations (with every cost term and torque limits) and the MPC's updates allocate nothing
    let model = std::sync::Arc::new(armkit::models::load("panda").unwrap());
    let tool = model.end_effector;
    let costs = vec![
        Cost {
            kind: CostKind::FramePosition {
                frame: tool,
                target: Vec3::new(0.4, 0.3, 0.4),
                weights: Vec3::new(1.0, 1.0, 1.0),
            },
            weight: 10.0,
            terminal_weight: 1e3,
        },
        Cost {
            kind: CostKind::FrameOrientation {
                frame: tool,
                target: Mat3::identity(),
                weights: Vec3::new(1.0, 1.0, 1.0),
            },
            weight: 1.0,
            terminal_weight: 1e2,
        },
        Cost {
            kind: CostKind::State { q_ref: q.clone(), qd_ref: vec![0.0; nq], weights: vec![0.1; 2 * nq] },
            weight: 1.0,
            terminal_weight: 1.0,
        },
        Cost {
            kind: CostKind::Control { u_ref: vec![0.0; nq], weights: vec![1.0; nq] },
            weight: 1e-3,
            terminal_weight: 0.0,
        },
        Cost {
            kind: CostKind::JointLimits {
                lower: model.lower.clone(),
                upper: model.upper.clone(),
                weights: vec![1.0; nq],
            },
            weight: 1e3,
            terminal_weight: 1e3,
        },
    ];
    let limits = Some((vec![-20.0; nq], vec![20.0; nq]));
    let problem = DdpProblem { model: model.clone(), costs, horizon: 20, dt: 0.02, limits };
    let x0: Vec<f64> = q.iter().copied().chain(vec![0.0; nq]).collect();
    let mut ddp = Ddp::new(problem.clone(), DdpOptions { max_iterations: 10, tolerance: 0.0 }, &x0).unwrap();
    let before = allocations();
    ddp.solve();
    ddp.shift_and_rollout(2, &x0).unwrap();
    ddp.solve();
    assert_eq!(allocations() - before, 0, "Ddp::solve allocates");
    assert!(ddp.iterations() > 0);
    let mut mpc = Mpc::new(problem, 100.0, 1, 5).unwrap();
    mpc.compute(&ControlInput { t: 0.0, q: &q, qd: &q, sensors: &s }, &mut tau).unwrap();
    let before = allocations();
    for k in 1..30 {
        mpc.compute(&ControlInput { t: k as f64 * 1e-3, q: &q, qd: &q, sensors: &s }, &mut tau).unwrap();
    }
    assert_eq!(allocations() - before, 0, "Mpc::compute allocates");
    assert_eq!(mpc.stats().read().0, 3, "re-solved at 0, 10 and 20 ms");
}
