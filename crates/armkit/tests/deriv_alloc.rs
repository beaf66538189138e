//! The dynamics derivatives and the LQR law allocate nothing (issue 18): a counting global allocator
//! watches `inverse_dynamics_derivatives` and `forward_dynamics_derivatives` (with and without external
//! wrenches) on every embedded model and on a random tree with mimic joints, and `Lqr::compute`.

mod common;

use common::alloc::{allocations, Counting};
use common::random_model::{random_builder, MIMIC};

use armkit::algo::{self, ExternalWrench};
use armkit::control::{ControlInput, Controller, Lqr, Sensors};
use armkit::math::{DMat, Vec3};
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
}
