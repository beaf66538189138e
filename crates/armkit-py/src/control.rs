//! `armkit.control.Controller`: the one Python class behind every controller. It owns a core
//! `Box<dyn armkit::control::Controller>`; the Python classes of `armkit.control` (`PD`, `PDGravity`, ...,
//! `OperationalSpace`, `Impedance`, ...) subclass it and call `Controller.__new__(cls, kind, robot,
//! params)`, which dispatches on `kind` to the builder of its family: [`crate::control_joint::build`]
//! (joint space) or [`crate::control_task::build`] (task space and interaction).
//!
//! The simulator (`crate::sim`) runs the inner controller with the GIL released; `ctrl(t, q, qd, ft=None)`
//! calls it once from Python.

use std::sync::Mutex;

use pyo3::prelude::*;
use pyo3::types::PyDict;

use armkit::control::{Controller, JointReference, PoseReference};
use armkit::math::{DMat, Real};

use crate::convert;
use crate::errors::{shape_err, value_err, IntoPyResult};
use crate::robot::Robot;
use crate::trajectory::{PyCartesianTrajectory, PyJointTrajectory};

/// The parameter `key` of a controller's `params` dict, `None` when absent or `None`.
pub fn param<'py>(params: &Bound<'py, PyDict>, key: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
    Ok(params.get_item(key)?.filter(|v| !v.is_none()))
}

/// A required parameter (an `ArmkitError` naming it when missing).
pub fn required<'py>(params: &Bound<'py, PyDict>, key: &str) -> PyResult<Bound<'py, PyAny>> {
    param(params, key)?.ok_or_else(|| value_err(format!("missing parameter '{key}'")))
}

/// A gain as an `n x n` matrix from a scalar (`k I`), a vector of `n` (`diag(k)`) or an `n x n` matrix.
/// Every entry finite; a diagonal gain must be >= 0 (`ShapeError` / `ArmkitError` naming `what`).
pub fn gain_matrix(obj: &Bound<'_, PyAny>, n: usize, what: &str) -> PyResult<DMat> {
    let a = convert::f64_array(obj, what)?;
    // SAFETY: a fresh or checked C-contiguous array, read while alive.
    let x = unsafe { numpy::PyArrayMethods::as_slice(&a) }.map_err(|_| shape_err(format!("{what}: not contiguous")))?;
    armkit::error::check_finite(what, x).py()?;
    let shape = numpy::PyUntypedArrayMethods::shape(&a).to_vec();
    let m = match shape.as_slice() {
        [] => DMat::from_diagonal_element(n, n, x[0]),
        [k] if *k == n => DMat::from_diagonal(&armkit::math::DVec::from_column_slice(x)),
        [r, c] if *r == n && *c == n => DMat::from_row_slice(n, n, x),
        _ => return Err(shape_err(format!("{what}: expected a scalar, shape ({n},) or ({n}, {n}), got {:?}", shape))),
    };
    if (0..n).any(|k| m[(k, k)] < 0.0) {
        return Err(value_err(format!("{what}: gains must be >= 0 on the diagonal")));
    }
    Ok(m)
}

/// An optional gain (see [`gain_matrix`]); `default` times the identity when absent.
pub fn gain_or(params: &Bound<'_, PyDict>, key: &str, n: usize, default: Real) -> PyResult<DMat> {
    match param(params, key)? {
        Some(v) => gain_matrix(&v, n, key),
        None => Ok(DMat::from_diagonal_element(n, n, default)),
    }
}

/// A joint-space reference: a `JointTrajectory` of `nq` coordinates, or a configuration `(nq,)`.
pub fn joint_reference(obj: &Bound<'_, PyAny>, nq: usize, what: &str) -> PyResult<JointReference> {
    if let Ok(t) = obj.cast::<PyJointTrajectory>() {
        let inner = t.get().inner.clone();
        if inner.dof() != nq {
            return Err(shape_err(format!("{what}: the trajectory has {} coordinates, the robot {nq}", inner.dof())));
        }
        return Ok(JointReference::Trajectory(inner));
    }
    let b = convert::batch(obj, what, &[nq])?;
    if b.batched {
        return Err(shape_err(format!("{what}: expected shape ({nq},) or a JointTrajectory")));
    }
    Ok(JointReference::Constant(b.as_slice().to_vec()))
}

/// A task-space reference: a `CartesianTrajectory`, or a pose `(4, 4)` (a rigid transform, checked).
pub fn pose_reference(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<PoseReference> {
    if let Ok(t) = obj.cast::<PyCartesianTrajectory>() {
        return Ok(PoseReference::Trajectory(t.get().inner.clone()));
    }
    let b = convert::batch(obj, what, &[4, 4])?;
    if b.batched {
        return Err(shape_err(format!("{what}: expected shape (4, 4) or a CartesianTrajectory")));
    }
    Ok(PoseReference::Constant(convert::read_se3(b.as_slice()).py()?))
}

/// The base class of every armkit controller (see `armkit.control`).
#[pyclass(module = "armkit.control", name = "Controller", subclass)]
pub struct PyController {
    /// The core controller; locked while a simulation or a call runs it.
    pub inner: Mutex<Box<dyn Controller>>,
    /// Its kind as given to the constructor (e.g. `"pd"`).
    pub kind: String,
}

impl PyController {
    /// Runs `f` on the inner controller (a poisoned lock, left by a panic, is taken over: the controller
    /// is reset first).
    pub fn with<R>(&self, f: impl FnOnce(&mut Box<dyn Controller>) -> R) -> R {
        let mut guard = match self.inner.lock() {
            Ok(g) => g,
            Err(p) => {
                let mut g = p.into_inner();
                g.reset();
                g
            }
        };
        f(&mut guard)
    }
}

#[pymethods]
impl PyController {
    /// `Controller(kind, robot, params)`: the controller of family `kind` for `robot` (the model it
    /// believes), with the keyword parameters `params` (a dict). Use the subclasses of `armkit.control`.
    #[new]
    fn new(kind: &str, robot: &Robot, params: &Bound<'_, PyDict>) -> PyResult<Self> {
        let inner = match crate::control_joint::build(kind, robot, params)? {
            Some(c) => c,
            None => match crate::control_task::build(kind, robot, params)? {
                Some(c) => c,
                None => return Err(value_err(format!("unknown controller kind '{kind}'"))),
            },
        };
        Ok(PyController { inner: Mutex::new(inner), kind: kind.to_string() })
    }

    /// The law's name (e.g. `"PDGravity"`).
    #[getter]
    fn name(&self) -> String {
        self.with(|c| c.name().to_string())
    }

    /// Number of coordinates it controls.
    #[getter]
    fn nq(&self) -> usize {
        self.with(|c| c.nq())
    }

    /// Clears the internal state (integrals, filters, compliant references).
    fn reset(&self) {
        self.with(|c| c.reset())
    }
}

/// Registers the controller base class on `armkit._core`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyController>()?;
    Ok(())
}
