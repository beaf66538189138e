//! The one place where an [`armkit::Error`] becomes a Python exception.
//!
//! Every exception derives from `armkit.ArmkitError`, itself a `ValueError`:
//!
//! | `armkit::Error`                         | Python class                |
//! |-----------------------------------------|-----------------------------|
//! | `Urdf`                                  | `armkit.UrdfError`          |
//! | `Model`                                 | `armkit.ModelError`         |
//! | `Shape`                                 | `armkit.ShapeError`         |
//! | `NonFinite`                             | `armkit.NonFiniteError`     |
//! | `UnknownName`                           | `armkit.UnknownNameError`   |
//! | `Simulation`                            | `armkit.SimulationError`    |
//! | `Invalid`, `Unsupported`, anything else | `armkit.ArmkitError`        |
//!
//! A panic inside the core (a bug) never unwinds into Python: [`catch_panic`] turns it into a
//! `RuntimeError` that says so.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(armkit, ArmkitError, PyValueError, "Base class of every error armkit raises (a ValueError).");
pyo3::create_exception!(armkit, UrdfError, ArmkitError, "A URDF document could not be turned into a robot.");
pyo3::create_exception!(
    armkit,
    ModelError,
    ArmkitError,
    "A robot description (DH table, frame, model) is inconsistent."
);
pyo3::create_exception!(
    armkit,
    ShapeError,
    ArmkitError,
    "An array has the wrong shape or cannot be read as float64 numbers."
);
pyo3::create_exception!(
    armkit,
    NonFiniteError,
    ArmkitError,
    "An input contains NaN or infinity, or finite inputs gave a non-finite result (an overflow)."
);
pyo3::create_exception!(
    armkit,
    UnknownNameError,
    ArmkitError,
    "A frame, joint, link or robot name the model does not have."
);
pyo3::create_exception!(
    armkit,
    SimulationError,
    ArmkitError,
    "A simulation could not go on (its controller failed or returned NaN, or the state diverged); the message names the time, the step and the joint."
);

/// The Python exception for a core error.
pub fn to_py(e: armkit::Error) -> PyErr {
    let msg = e.to_string();
    exception(&e, msg)
}

/// The Python exception for a core error at item `i` of a batched call (same class, message prefixed).
pub fn to_py_at(e: armkit::Error, i: usize) -> PyErr {
    let msg = format!("batch item {i}: {e}");
    exception(&e, msg)
}

/// The exception of `e`'s class (see the module table) carrying `msg`.
fn exception(e: &armkit::Error, msg: String) -> PyErr {
    match e {
        armkit::Error::Urdf { .. } => UrdfError::new_err(msg),
        armkit::Error::Model { .. } => ModelError::new_err(msg),
        armkit::Error::Shape { .. } => ShapeError::new_err(msg),
        armkit::Error::NonFinite { .. } => NonFiniteError::new_err(msg),
        armkit::Error::UnknownName { .. } => UnknownNameError::new_err(msg),
        armkit::Error::Simulation { .. } => SimulationError::new_err(msg),
        armkit::Error::OutOfMemory { .. } => pyo3::exceptions::PyMemoryError::new_err(msg),
        _ => ArmkitError::new_err(msg),
    }
}

/// `Result<T, armkit::Error>` to `PyResult<T>`: `core_call()?` style via `.py()`.
pub trait IntoPyResult<T> {
    /// Maps the error with [`to_py`].
    fn py(self) -> PyResult<T>;
}

impl<T> IntoPyResult<T> for armkit::Result<T> {
    #[inline]
    fn py(self) -> PyResult<T> {
        self.map_err(to_py)
    }
}

/// A `ShapeError` with a message (for checks done in the binding itself).
pub fn shape_err(msg: impl Into<String>) -> PyErr {
    ShapeError::new_err(msg.into())
}

/// A `NonFiniteError` with a message (the binding's one finiteness check, `convert`).
pub fn non_finite_err(msg: impl Into<String>) -> PyErr {
    NonFiniteError::new_err(msg.into())
}

/// An `ArmkitError` (a ValueError) with a message.
pub fn value_err(msg: impl Into<String>) -> PyErr {
    ArmkitError::new_err(msg.into())
}

/// The message of a caught panic payload.
pub fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

/// The `RuntimeError` for a panic caught at the boundary (an armkit bug, never bad input).
pub fn panic_err(payload: &(dyn std::any::Any + Send)) -> PyErr {
    internal_err(&panic_message(payload))
}

/// The `RuntimeError` for an internal failure described by `msg`.
pub fn internal_err(msg: &str) -> PyErr {
    PyRuntimeError::new_err(format!("internal error in armkit (please report it): {msg}"))
}

/// Runs `f`, turning a panic into a `RuntimeError` instead of unwinding into Python.
#[inline]
pub fn catch_panic<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => Err(panic_err(&*payload)),
    }
}

/// Registers the exception classes on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ArmkitError", py.get_type::<ArmkitError>())?;
    m.add("UrdfError", py.get_type::<UrdfError>())?;
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("ShapeError", py.get_type::<ShapeError>())?;
    m.add("NonFiniteError", py.get_type::<NonFiniteError>())?;
    m.add("UnknownNameError", py.get_type::<UnknownNameError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    Ok(())
}
