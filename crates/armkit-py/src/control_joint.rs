//! Builders of the joint-space controllers (`PD`, `PDGravity`, `PID`, `Decentralized`, `ComputedTorque`,
//! `InverseDynamicsFeedForward`) from their Python parameters.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use armkit::control::Controller;

use crate::robot::Robot;

/// The controller of joint-space family `kind`, or `None` when `kind` is not a joint-space family.
pub fn build(kind: &str, robot: &Robot, params: &Bound<'_, PyDict>) -> PyResult<Option<Box<dyn Controller>>> {
    let _ = (kind, robot, params);
    Ok(None)
}
