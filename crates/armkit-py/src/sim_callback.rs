//! Python callables inside the core simulator: a controller `tau = f(t, q, qd, sensors)` and a wrench
//! `w = f(t)`, each a struct implementing the core trait that re-acquires the GIL per call
//! (`Python::attach`). A raised exception is kept (with its traceback) so that the `SimulationError`
//! raised at the end has it as `__cause__`.

use std::sync::{Arc, Mutex};

use numpy::PyArrayMethods;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use armkit::control::{ControlInput, Controller, Diagnostics};
use armkit::math::{Real, Vec6};
use armkit::sim::WrenchProfile;
use armkit::Error;

use crate::convert;

/// Where a callback leaves the Python exception it raised (shared by the clones of one callback).
pub type ErrorSlot = Arc<Mutex<Option<PyErr>>>;

/// Stores `e` in `slot` (the first one wins) and returns the core error that stops the simulation.
fn keep(slot: &ErrorSlot, py: Python<'_>, what: &str, e: PyErr) -> Error {
    let msg = format!("{what} raised {}", e.value(py).repr().map(|r| r.to_string()).unwrap_or_else(|_| e.to_string()));
    let mut guard = slot.lock().unwrap_or_else(|p| p.into_inner());
    if guard.is_none() {
        *guard = Some(e);
    }
    Error::invalid("callback", msg)
}

/// Takes the exception left in `slot`, if any.
pub fn take(slot: &ErrorSlot) -> Option<PyErr> {
    slot.lock().unwrap_or_else(|p| p.into_inner()).take()
}

/// A Python callable `tau = f(t, q, qd, sensors)` as a core [`Controller`]: `q`, `qd` are `(nq,)`
/// arrays, `sensors` a dict (`"ft"`: the `(6,)` reading when a sensor is mounted); it must return `nq`
/// finite torques.
pub struct CallableController {
    f: Py<PyAny>,
    nq: usize,
    /// The exception the callable raised, if any.
    pub error: ErrorSlot,
}

impl CallableController {
    /// Wraps `f` for a robot of `nq` coordinates.
    pub fn new(f: Py<PyAny>, nq: usize) -> Self {
        CallableController { f, nq, error: Arc::new(Mutex::new(None)) }
    }
}

impl std::fmt::Debug for CallableController {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "CallableController(nq = {})", self.nq)
    }
}

impl Controller for CallableController {
    fn name(&self) -> &'static str {
        "PythonCallable"
    }
    fn nq(&self) -> usize {
        self.nq
    }
    fn compute(&mut self, input: &ControlInput<'_>, tau: &mut [Real]) -> armkit::Result<()> {
        Python::attach(|py| {
            let mut call = || -> PyResult<Result<(), String>> {
                let q = convert::vector_to_py(py, input.q);
                let qd = convert::vector_to_py(py, input.qd);
                let sensors = PyDict::new(py);
                if let Some(ft) = input.sensors.ft {
                    sensors.set_item("ft", convert::vector_to_py(py, ft.wrench.as_slice()))?;
                }
                let out = self.f.bind(py).call1((input.t, q, qd, sensors))?;
                let a = match convert::f64_array(&out, "controller output") {
                    Ok(a) => a,
                    Err(_) => return Ok(Err("returned something that is not an array of floats".into())),
                };
                let shape = numpy::PyUntypedArrayMethods::shape(&a).to_vec();
                if shape != [self.nq] {
                    return Ok(Err(format!("returned an array of shape {shape:?}, expected ({},)", self.nq)));
                }
                // SAFETY: a C-contiguous float64 array (f64_array), read while alive.
                let x = unsafe { a.as_slice() }.map_err(|_| crate::errors::shape_err("not contiguous"))?;
                tau.copy_from_slice(x);
                Ok(Ok(()))
            };
            match call() {
                Ok(Ok(())) => Ok(()),
                Ok(Err(msg)) => Err(Error::invalid("controller", format!("the Python controller {msg}"))),
                Err(e) => Err(keep(&self.error, py, "the Python controller", e)),
            }
        })
    }
    fn reset(&mut self) {}
    fn diagnostics(&self) -> Diagnostics<'_> {
        Diagnostics::default()
    }
}

impl Clone for CallableController {
    fn clone(&self) -> Self {
        let f = Python::attach(|py| self.f.clone_ref(py));
        CallableController { f, nq: self.nq, error: self.error.clone() }
    }
}

/// A Python callable `w = f(t)` returning a `(6,)` wrench `[f; n]` (world axes, moment about the
/// frame's origin) as a core [`WrenchProfile`].
pub struct CallableWrench {
    f: Py<PyAny>,
    /// The exception the callable raised, if any.
    pub error: ErrorSlot,
}

impl CallableWrench {
    /// Wraps `f`, reporting exceptions into `error`.
    pub fn new(f: Py<PyAny>, error: ErrorSlot) -> Self {
        CallableWrench { f, error }
    }
}

impl std::fmt::Debug for CallableWrench {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "CallableWrench")
    }
}

impl WrenchProfile for CallableWrench {
    fn wrench(&self, t: Real) -> armkit::Result<Vec6> {
        Python::attach(|py| {
            let call = || -> PyResult<Result<Vec6, String>> {
                let out = self.f.bind(py).call1((t,))?;
                let a = match convert::f64_array(&out, "wrench") {
                    Ok(a) => a,
                    Err(_) => return Ok(Err("returned something that is not an array of floats".into())),
                };
                let shape = numpy::PyUntypedArrayMethods::shape(&a).to_vec();
                if shape != [6] {
                    return Ok(Err(format!("returned an array of shape {shape:?}, expected (6,)")));
                }
                // SAFETY: a C-contiguous float64 array, read while alive.
                let x = unsafe { a.as_slice() }.map_err(|_| crate::errors::shape_err("not contiguous"))?;
                Ok(Ok(Vec6::from_column_slice(x)))
            };
            match call() {
                Ok(Ok(w)) => Ok(w),
                Ok(Err(msg)) => Err(Error::invalid("disturbance", format!("the Python wrench function {msg}"))),
                Err(e) => Err(keep(&self.error, py, "the Python wrench function", e)),
            }
        })
    }
    fn box_clone(&self) -> Box<dyn WrenchProfile> {
        let f = Python::attach(|py| self.f.clone_ref(py));
        Box::new(CallableWrench { f, error: self.error.clone() })
    }
}
