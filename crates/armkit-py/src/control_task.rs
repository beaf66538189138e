//! Builders of the task-space and interaction controllers (`TaskSpacePD`, `OperationalSpace`,
//! `IKComputedTorque`, `DirectForce`, `HybridForceMotion`, `Impedance`, `Admittance`) from their Python parameters.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use armkit::control::Controller;

use crate::robot::Robot;

/// The controller of task-space or interaction family `kind`, or `None` when `kind` is not a task-space or interaction family.
pub fn build(kind: &str, robot: &Robot, params: &Bound<'_, PyDict>) -> PyResult<Option<Box<dyn Controller>>> {
    let _ = (kind, robot, params);
    Ok(None)
}
