//! The DDP model-predictive controller in `armkit._core` (issue 18): the typed class `_MPC`, the base of
//! `armkit.control.MPC`, and `_mpc_stats` (its solve times).

use std::sync::Arc;

use armkit::control::{Mpc, MpcStats};
use armkit::optimize::DdpProblem;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::control::{number, Law, PyController};
use crate::errors::{catch_panic, IntoPyResult};
use crate::optimize::{costs_arg, tau_limits_arg, TauLimits};
use crate::robot::Robot;

/// DDP model-predictive control: re-solves the optimal-control problem from the measured state at `rate`
/// and applies the plan with its Riccati feedback in between.
///
/// Parameters: `robot` (the believed model), `costs` (cost terms of `armkit.optimize`), `horizon` (knots),
/// `dt` (knot spacing, s), `iterations` (DDP iterations per update), `rate` (updates per second, Hz),
/// `tau_limits` (as `armkit.optimize.ddp`), `first_iterations` (iterations of the first solve).
#[pyclass(extends = PyController, module = "armkit.control", name = "_MPC", subclass, frozen)]
pub struct PyMpc {
    /// The solve-time statistics, shared with the running law.
    stats: Arc<MpcStats>,
}

#[pymethods]
impl PyMpc {
    #[new]
    #[pyo3(signature = (robot, costs, horizon, dt, iterations=1, rate=100.0, tau_limits=TauLimits::Flag(true), first_iterations=50))]
    #[allow(clippy::too_many_arguments)]
    fn new<'py>(
        robot: &Bound<'py, Robot>,
        costs: &Bound<'py, PyAny>,
        horizon: i64,
        dt: &Bound<'py, PyAny>,
        iterations: i64,
        rate: f64,
        tau_limits: TauLimits<'py>,
        first_iterations: i64,
    ) -> PyResult<PyClassInitializer<Self>> {
        let horizon = crate::convert::count(horizon, "horizon")?;
        let iterations = crate::convert::count(iterations, "iterations")?;
        let first_iterations = crate::convert::count(first_iterations, "first_iterations")?;
        let model = robot.borrow().model_arc();
        let cost_terms = costs_arg(&model, costs)?;
        let limits = tau_limits_arg(&model, &tau_limits)?;
        let problem = DdpProblem { model, costs: cost_terms, horizon, dt: number(dt, "dt")?, limits };
        let hz = rate;
        let mpc = catch_panic(|| Mpc::new(problem, hz, iterations, first_iterations).py())?;
        let stats = mpc.stats();
        let py = robot.py();
        let limits_obj = tau_limits.to_object(py);
        let (h, it, fi) =
            (horizon.into_pyobject(py)?, iterations.into_pyobject(py)?, first_iterations.into_pyobject(py)?);
        let hz_obj = rate.into_pyobject(py)?;
        let kwargs = [
            ("costs", Some(costs)),
            ("horizon", Some(h.as_any())),
            ("dt", Some(dt)),
            ("iterations", Some(it.as_any())),
            ("rate", Some(hz_obj.as_any())),
            ("tau_limits", Some(&limits_obj)),
            ("first_iterations", Some(fi.as_any())),
        ];
        let base = PyController::build(robot, Law::Joint(Box::new(mpc)), &kwargs)?;
        Ok(PyClassInitializer::from(base).add_subclass(PyMpc { stats }))
    }
}

/// `_mpc_stats(ctrl) -> dict`: an `armkit.control.MPC`'s solve statistics: `solves`, `mean`, `max`, `last`
/// (wall-clock seconds per solve) and `iterations` (total DDP iterations).
#[pyfunction]
fn _mpc_stats<'py>(py: Python<'py>, ctrl: &Bound<'py, PyMpc>) -> PyResult<Bound<'py, PyDict>> {
    let (n, mean, max, last, iterations) = ctrl.get().stats.read();
    let out = PyDict::new(py);
    out.set_item("solves", n)?;
    out.set_item("mean", mean)?;
    out.set_item("max", max)?;
    out.set_item("last", last)?;
    out.set_item("iterations", iterations)?;
    Ok(out)
}

/// `_mpc_clear_stats(ctrl)`: zeroes an `armkit.control.MPC`'s solve statistics.
#[pyfunction]
fn _mpc_clear_stats(ctrl: &Bound<'_, PyMpc>) {
    ctrl.get().stats.clear();
}

/// Registers the class and functions of this file.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyMpc>()?;
    m.add_function(wrap_pyfunction!(_mpc_stats, m)?)?;
    m.add_function(wrap_pyfunction!(_mpc_clear_stats, m)?)?;
    Ok(())
}
