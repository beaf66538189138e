//! The simulation loop allocates nothing: a counting global allocator watches `run_into` and `step` with
//! every stage active (friction, limits, saturation, contacts, sensor noise and filter, a pulse, a
//! controller in the loop), for every integrator.

mod common;

use common::alloc::{allocations, Counting};
use common::pd::Pd;

use std::sync::Arc;

use armkit::math::{Vec3, Vec6};
use armkit::sim::{
    ContactPoint, Disturbance, ForceTorqueSensor, Integrator, LogContent, Plane, Pulse, SimOptions, Simulation,
};

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn the_loop_allocates_nothing() {
    let model = Arc::new(armkit::models::load("panda").unwrap());
    let ee = model.end_effector;
    for integrator in [Integrator::SemiImplicitEuler, Integrator::Euler, Integrator::Rk4, Integrator::Rk45] {
        let mut sim = Simulation::new(model.clone());
        sim.set_options(SimOptions {
            integrator,
            dt: 1e-3,
            control_every: 2,
            rtol: 1e-6,
            atol: 1e-8,
            ..SimOptions::default()
        })
        .unwrap();
        let mut fx = sim.effects().clone();
        fx.friction = vec![0.5; 7];
        fx.damping = vec![0.1; 7];
        sim.set_effects(fx).unwrap();
        // the tool starts in contact with a table
        let mut data = armkit::Data::new(&model);
        let mut q0 = model.neutral();
        // joint 4 starts beyond its upper limit (-0.07 rad), so the limit spring acts
        q0[3] = 0.0;
        armkit::algo::forward_kinematics_frames(&model, &mut data, &q0);
        let z = data.world_from_frame[ee].trans.z;
        let table = Plane::new(Vec3::new(0.0, 0.0, z + 0.005), Vec3::z(), 1e4, 1.0, 0.5).unwrap();
        sim.set_environment(vec![table], vec![ContactPoint { frame: ee, offset: Vec3::zeros(), radius: 0.0 }]).unwrap();
        let s = ForceTorqueSensor::new(ee).with(Vec6::zeros(), Vec6::repeat(0.1), 30.0, 3).unwrap();
        sim.set_sensor(Some(s)).unwrap();
        let push = Pulse { wrench: Vec6::new(0.0, 5.0, 0.0, 0.0, 0.0, 0.0), start: 0.01, end: 0.02 };
        sim.add_disturbance(Disturbance { frame: ee, profile: Box::new(push) }).unwrap();
        let mut ctrl = Pd::new(q0.clone(), 400.0, 20.0);
        sim.reset(Some(&q0), None).unwrap();
        let mut log = sim.new_log(50, 1, Some(&ctrl)).unwrap();
        let mut state_log = sim.new_log_with(50, 1, Some(&ctrl), LogContent::State).unwrap();
        let before = allocations();
        sim.run_into(&mut state_log, 50, Some(&mut ctrl), 1).unwrap();
        let after = allocations();
        assert_eq!(after - before, 0, "{integrator:?}, state log: {} allocations", after - before);
        sim.reset(Some(&q0), None).unwrap();
        let before = allocations();
        sim.run_into(&mut log, 50, Some(&mut ctrl), 1).unwrap();
        for _ in 0..10 {
            sim.step(&[1.0; 7]).unwrap();
        }
        let after = allocations();
        assert_eq!(after - before, 0, "{integrator:?}: {} allocations", after - before);
        // the stages really ran
        assert!(log.contact_wrench[2] > 0.0 && log.limit_count[3] > 0, "{integrator:?}");
        assert!(log.ft.iter().any(|&x| x != 0.0));
        assert_eq!(state_log.rows, 50);
    }
}
