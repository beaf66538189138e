//! The simulation loop allocates nothing: a counting global allocator watches `run_into` and `step` with
//! every stage active (friction, limits, saturation, contacts, sensor noise and filter, a pulse, a
//! controller in the loop), for every integrator.

mod common;

use common::alloc::{thread_allocations, Counting};
use common::pd::Pd;

use std::sync::Arc;

use armkit::math::{Vec3, Vec6};
use armkit::sim::{
    ContactPoint, Disturbance, ForceTorqueSensor, Integrator, LogContent, Plane, Pulse, SimOptions, Simulation,
};

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The tests of this crate take turns (each counts its own thread's allocations, see
/// `thread_allocations`; the harness's thread allocates when another test ends).
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[test]
fn the_loop_allocates_nothing() {
    let _turn = SERIAL.lock().unwrap_or_else(|p| p.into_inner());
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
        let before = thread_allocations();
        sim.run_into(&mut state_log, 50, Some(&mut ctrl), 1).unwrap();
        let after = thread_allocations();
        assert_eq!(after - before, 0, "{integrator:?}, state log: {} allocations", after - before);
        sim.reset(Some(&q0), None).unwrap();
        let before = thread_allocations();
        sim.run_into(&mut log, 50, Some(&mut ctrl), 1).unwrap();
        for _ in 0..10 {
            sim.step(&[1.0; 7]).unwrap();
        }
        let after = thread_allocations();
        assert_eq!(after - before, 0, "{integrator:?}: {} allocations", after - before);
        // the stages really ran
        assert!(log.contact_wrench[2] > 0.0 && log.limit_count[3] > 0, "{integrator:?}");
        assert!(log.ft.iter().any(|&x| x != 0.0));
        assert_eq!(state_log.rows, 50);
    }
}

/// `run_batch` allocates per run (its log), never per step: the count of a batch does not depend on the
/// number of steps, and grows by a few allocations per run.
#[test]
fn run_batch_allocates_per_run_not_per_step() {
    let _turn = SERIAL.lock().unwrap_or_else(|p| p.into_inner());
    use armkit::sim::{run_batch, BatchOptions};
    let model = Arc::new(armkit::models::load("panda").unwrap());
    let sim = Simulation::new(model.clone());
    let count = |runs: usize, steps: usize| {
        let q0: Vec<f64> =
            (0..runs).flat_map(|i| model.neutral().into_iter().map(move |q| q + 0.01 * i as f64)).collect();
        let mut ctrls: Vec<Option<Box<dyn armkit::control::Controller>>> =
            (0..runs).map(|_| Some(Box::new(Pd::new(model.neutral(), 100.0, 10.0)) as _)).collect();
        let options = BatchOptions { steps, record_every: 1, content: LogContent::State, parallel: false };
        // serial: every run on this thread, counted alone
        let before = thread_allocations();
        let logs = run_batch(&sim, &q0, None, &mut ctrls, options, None).unwrap();
        let after = thread_allocations();
        assert_eq!(logs.len(), runs);
        assert!(logs.iter().all(|l| l.rows == steps));
        after - before
    };
    // the first batch also reads the machine's memory size once (the log's size check)
    count(1, 1);
    let (short, long) = (count(8, 10), count(8, 1000));
    assert_eq!(short, long, "8 runs: {short} allocations for 10 steps each, {long} for 1000");
    // per run: the log's 4 buffers and the run's share of the batch's vectors (measured 65 for 8 runs)
    let (eight, sixteen) = (count(8, 100), count(16, 100));
    assert!(sixteen > eight && sixteen - eight <= 8 * 9, "{eight} allocations for 8 runs, {sixteen} for 16");
}
