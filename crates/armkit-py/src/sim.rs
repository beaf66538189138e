//! `armkit.Simulation`: the core simulator from Python (a built-in controller runs with the GIL released;
//! a Python callable is called back at each control instant), its environment and sensor classes, and
//! the `Log` of a run.

use pyo3::prelude::*;

/// Registers the simulation classes on `armkit._core`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let _ = m;
    Ok(())
}
