//! The regressor and the extended regressor (friction and armature columns) allocate nothing once their
//! workspace exists, on every embedded model.

mod common;

use common::alloc::{allocations, Counting};

use armkit::algo::regressor::{joint_torque_regressor, RegressorWorkspace};
use armkit::identification::{extended_regressor, predict, Columns};
use armkit::math::DMat;
use armkit::{models, Data};

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn regressor_allocates_nothing() {
    for name in models::names() {
        let model = models::load(name).unwrap();
        let (mut data, mut ws) = (Data::new(&model), RegressorWorkspace::new(&model));
        let cols = Columns { friction: true, armature: true, friction_velocity: 0.01 };
        let mut w = DMat::zeros(model.nq, cols.count(&model));
        let q: Vec<f64> = (0..model.nq).map(|k| 0.1 * k as f64).collect();
        let (qd, qdd) = (q.iter().map(|v| v + 0.3).collect::<Vec<_>>(), q.iter().map(|v| 0.5 - v).collect::<Vec<_>>());
        let before = allocations();
        for _ in 0..10 {
            joint_torque_regressor(&model, &mut data, &mut ws, &q, &qd, &qdd);
            extended_regressor(&model, &mut data, &mut ws, &cols, (&q, &qd, &qdd), &mut w, 0);
            predict(&model, &mut data, &cols, (&q, &qd, &qdd));
        }
        assert_eq!(allocations() - before, 0, "{name}");
    }
}
