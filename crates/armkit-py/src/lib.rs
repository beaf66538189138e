//! `armkit._core`: the compiled half of the `armkit` Python package.
//!
//! One concern per file: `convert` (numpy <-> core), `errors` (core errors -> Python exceptions),
//! `batch` (the parallel, GIL-free evaluation over a leading batch axis), `robot` (the `Robot` class and
//! its kinematics), `spatial` (rotation and rigid-motion helpers), `threads` (the pool parallel batches
//! run on). Other method families add `#[pymethods] impl Robot` blocks in their own files (pyo3's
//! `multiple-pymethods`), using `Robot::{model, joint_input, frame_arg, map, with_data}`, `convert::*` and
//! `batch::run` (on the pool of `threads`): read every input through `convert`, raise every core error
//! through `errors`, evaluate every batch through `batch`.

use pyo3::prelude::*;

pub mod batch;
pub mod control;
pub mod control_joint;
pub mod control_task;
pub mod convert;
pub mod derivatives;
pub mod dynamics;
pub mod errors;
pub mod follower;
pub mod identification;
pub mod ik;
pub mod lock;
pub mod optimize;
pub mod pickle;
pub mod robot;
pub mod robot_control;
pub mod sim;
pub mod sim_callback;
pub mod spatial;
pub mod threads;
pub mod trajectory;
pub mod trajgen;

/// The extension module `armkit._core`.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    m.add_class::<robot::Robot>()?;
    m.add_class::<ik::PyIkResult>()?;
    m.add_function(wrap_pyfunction!(robot::load_model, m)?)?;
    m.add_function(wrap_pyfunction!(robot::model_names, m)?)?;
    m.add_function(wrap_pyfunction!(pickle::_robot_from_state, m)?)?;
    spatial::register(m)?;
    trajectory::register(m)?;
    trajgen::register(m)?;
    follower::register(m)?;
    control::register(m)?;
    control_joint::register(m)?;
    control_task::register(m)?;
    sim::register(m)?;
    identification::register(m)?;
    optimize::register(m)?;
    m.add_function(wrap_pyfunction!(threads::set_num_threads, m)?)?;
    m.add_function(wrap_pyfunction!(threads::get_num_threads, m)?)?;
    Ok(())
}
