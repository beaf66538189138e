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

use armkit::control::Controller;

use crate::errors::value_err;
use crate::robot::Robot;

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
