//! `armkit.trajectory`: joint and Cartesian trajectories as Python objects wrapping the core's shared
//! (`Arc`) trajectories, so that a controller built from one follows it inside the simulation loop.
//!
//! [`PyJointTrajectory`] and [`PyCartesianTrajectory`] are the two classes; the constructors (`cubic`,
//! `quintic`, `spline`, `line`, `arc`, ...) are module functions registered by [`register`].

use std::sync::Arc;

use pyo3::prelude::*;

/// A joint-space trajectory: `traj(t) -> (q, qd, qdd)`, `traj.sample(ts)`, `traj.duration`.
#[pyclass(module = "armkit.trajectory", name = "JointTrajectory", frozen)]
pub struct PyJointTrajectory {
    /// The core trajectory (shared with every controller that follows it).
    pub inner: Arc<dyn armkit::trajectory::JointTrajectory>,
}

/// A Cartesian trajectory of a frame: `traj(t) -> (T (4, 4), twist (6,), acc (6,))`, world axes.
#[pyclass(module = "armkit.trajectory", name = "CartesianTrajectory", frozen)]
pub struct PyCartesianTrajectory {
    /// The core trajectory (shared with every controller that follows it).
    pub inner: Arc<dyn armkit::trajectory::CartesianTrajectory>,
}

/// Registers the trajectory classes and constructors on `armkit._core`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyJointTrajectory>()?;
    m.add_class::<PyCartesianTrajectory>()?;
    Ok(())
}
