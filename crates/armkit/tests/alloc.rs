//! The hot paths allocate nothing once `Data::new` has run: a counting global allocator watches FK,
//! frame Jacobians in the three references, their time derivatives, frame velocities and accelerations,
//! analytic (Euler-rate) Jacobians, RNEA, CRBA, ABA, gravity, nonlinear effects, the Coriolis matrix, the inverse mass
//! matrix, energies and the task-space inertia on every embedded model and on a mimic model.

mod common;

use common::alloc::{allocations, Counting};

use armkit::algo::{self, Euler, ExternalWrench, Reference, TaskSelection};
use armkit::math::Vec3;
use armkit::model::{InertialSpec, JointSpec, JointType, LinkSpec, ModelBuilder};
use armkit::spatial::Se3;
use armkit::{Data, Model};

#[global_allocator]
static GLOBAL: Counting = Counting;

/// A small tree with a mimic joint (to cover the Cholesky path of forward dynamics).
fn mimic_model() -> Model {
    let mut b = ModelBuilder::new("mimic");
    let inertial = || InertialSpec {
        mass: 1.0,
        origin: Se3::from_translation(Vec3::new(0.1, 0.0, 0.05)),
        inertia: armkit::math::Mat3::from_diagonal(&Vec3::new(0.01, 0.02, 0.015)),
    };
    for name in ["base", "a", "b", "c"] {
        let i = if name == "base" { None } else { Some(inertial()) };
        b.add_link(LinkSpec { name: name.into(), inertial: i, meshes: vec![] });
    }
    let off = Se3::from_xyz_rpy(Vec3::new(0.0, 0.1, 0.3), Vec3::new(0.2, 0.0, 0.1));
    b.add_joint(JointSpec::new("j1", JointType::Revolute, "base", "a", off));
    let mut j2 = JointSpec::new("j2", JointType::Revolute, "a", "b", off);
    j2.axis = Vec3::y();
    b.add_joint(j2);
    let mut j3 = JointSpec::new("j3", JointType::Prismatic, "a", "c", off);
    j3.mimic = Some(("j2".into(), 0.5, 0.1));
    b.add_joint(j3);
    b.build().unwrap()
}

/// Runs every hot path once and returns how many allocations they made.
fn count_allocations(model: &Model, data: &mut Data) -> usize {
    let nq = model.nq;
    let q: Vec<f64> = (0..nq).map(|k| 0.3 + 0.1 * k as f64).collect();
    let qd: Vec<f64> = (0..nq).map(|k| 0.5 - 0.2 * k as f64).collect();
    let qdd: Vec<f64> = (0..nq).map(|k| -0.4 + 0.15 * k as f64).collect();
    let frame = model.end_effector;
    let f_ext = [ExternalWrench::new(frame, Vec3::new(1.0, 2.0, 3.0), Vec3::new(0.1, 0.2, 0.3))];
    let before = allocations();
    algo::forward_kinematics_frames(model, data, &q);
    for r in [Reference::World, Reference::Local, Reference::Spatial] {
        algo::frame_jacobian(model, data, &q, frame, r);
        algo::frame_jacobian_dot(model, data, &q, &qd, frame, r);
        std::hint::black_box(algo::frame_velocity(model, data, &q, &qd, frame, r));
        std::hint::black_box(algo::frame_acceleration(model, data, &q, &qd, &qdd, frame, r));
    }
    let mut error_allocations = 0;
    for e in [Euler::Rpy, Euler::Zyz] {
        // at an Euler singularity (ZYZ on a planar arm) the error carries its message: only the success
        // path is a hot path
        let at = allocations();
        if algo::analytic_jacobian(model, data, &q, frame, e).is_err() {
            error_allocations += allocations() - at;
        }
    }
    algo::inverse_dynamics(model, data, &q, &qd, &qdd, &f_ext);
    algo::mass_matrix(model, data, &q);
    algo::forward_dynamics(model, data, &q, &qd, &qdd, &f_ext);
    algo::forward_dynamics(model, data, &q, &qd, &qdd, &[]);
    algo::gravity_torques(model, data, &q);
    algo::nonlinear_effects(model, data, &q, &qd);
    algo::coriolis_matrix(model, data, &q, &qd);
    algo::inverse_mass_matrix(model, data, &q);
    std::hint::black_box(algo::kinetic_energy(model, data, &q, &qd));
    std::hint::black_box(algo::potential_energy(model, data, &q));
    std::hint::black_box(algo::center_of_mass_jacobian(model, data, &q));
    algo::task_space_inertia(model, data, &q, frame, Reference::World, TaskSelection::POSITION, 1e-4);
    algo::task_space_inertia(model, data, &q, frame, Reference::World, TaskSelection::FULL, 1e-4);
    allocations() - before - error_allocations
}

#[test]
fn hot_paths_allocate_nothing() {
    // the counter sees allocations
    let before = allocations();
    std::hint::black_box(vec![0u8; 16]);
    assert!(allocations() > before);
    let mut models: Vec<Model> = armkit::models::names().iter().map(|n| armkit::models::load(n).unwrap()).collect();
    models.push(mimic_model());
    for model in &models {
        let mut data = Data::new(model);
        let n = count_allocations(model, &mut data);
        assert_eq!(n, 0, "{}: {n} allocations in the hot paths", model.name);
    }
}
