//! Optimal control in `armkit._core` (issue 18): the Riccati solvers (`solve_continuous_are`,
//! `solve_discrete_are`) and the `"lqr"` kind of `armkit.control.Controller` (`armkit.control.LQR`).

use numpy::{PyArray1, PyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use armkit::control::{Controller, Lqr};
use armkit::math::{DMat, Real};

use crate::control::{gain_matrix, matrix_to_py, param, required, PyController};
use crate::convert;
use crate::errors::{catch_panic, shape_err, value_err, IntoPyResult};
use crate::robot::Robot;

/// Two matrices returned together (e.g. a gain and a Riccati solution).
type MatrixPair<'py> = (Bound<'py, PyArrayDyn<f64>>, Bound<'py, PyArrayDyn<f64>>);

/// A 2-D float64 matrix argument (finite).
fn matrix_arg(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<DMat> {
    let a = convert::f64_array(obj, what)?;
    let shape = a.shape().to_vec();
    let [r, c] = shape[..] else {
        return Err(shape_err(format!("{what}: expected a 2-D array, got shape {shape:?}")));
    };
    // SAFETY: a fresh or checked C-contiguous array, read while alive.
    let x = unsafe { numpy::PyArrayMethods::as_slice(&a) }.map_err(|_| shape_err(format!("{what}: not contiguous")))?;
    armkit::error::check_finite(what, x).py()?;
    Ok(DMat::from_row_slice(r, c, x))
}

/// The keyword parameters of `LQR`.
const LQR_KEYS: &[&str] = &["reference", "Q", "R", "dt"];

/// Builds the controllers of this family (`"lqr"`) from `Controller.__new__`'s parameters; `None` for
/// another kind.
pub fn build(kind: &str, robot: &Robot, params: &Bound<'_, PyDict>) -> PyResult<Option<Box<dyn Controller>>> {
    if kind != "lqr" {
        return Ok(None);
    }
    for (key, _) in params.iter() {
        let key: String = key.extract()?;
        if !LQR_KEYS.contains(&key.as_str()) {
            return Err(value_err(format!("LQR: unknown parameter '{key}' (expected one of {LQR_KEYS:?})")));
        }
    }
    let model = robot.model_arc();
    let nq = model.nq;
    let reference = convert::batch(&required(params, "reference")?, "reference", &[nq])?;
    if reference.batched {
        return Err(shape_err(format!("reference: expected shape ({nq},)")));
    }
    let q_weight = gain_matrix(&required(params, "Q")?, 2 * nq, "Q")?;
    let r_weight = gain_matrix(&required(params, "R")?, nq, "R")?;
    let dt: Option<Real> = match param(params, "dt")? {
        Some(v) => Some(v.extract()?),
        None => None,
    };
    let q_ref = reference.as_slice().to_vec();
    let lqr = catch_panic(|| Lqr::new(model, q_ref, &q_weight, &r_weight, dt).py())?;
    Ok(Some(Box::new(lqr)))
}

/// Runs `f` on the `Lqr` inside an `armkit.control.LQR` (an `ArmkitError` for another controller).
fn with_lqr<R>(ctrl: &PyController, f: impl FnOnce(&Lqr) -> R) -> PyResult<R> {
    ctrl.try_with(|c| c.as_any().downcast_ref::<Lqr>().map(f))?.ok_or_else(|| value_err("not an LQR controller"))
}

/// `_lqr_gain(ctrl) -> K`: the gain `(nq, 2 nq)` of an `armkit.control.LQR`.
#[pyfunction]
fn _lqr_gain<'py>(py: Python<'py>, ctrl: &PyController) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    with_lqr(ctrl, |l| matrix_to_py(py, l.gain()))
}

/// `_lqr_riccati(ctrl) -> P`: the Riccati solution `(2 nq, 2 nq)` of an `armkit.control.LQR`.
#[pyfunction]
fn _lqr_riccati<'py>(py: Python<'py>, ctrl: &PyController) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    with_lqr(ctrl, |l| matrix_to_py(py, l.riccati()))
}

/// `_lqr_linearization(ctrl) -> (A, B)`: the exact linearisation an `armkit.control.LQR` was designed on.
#[pyfunction]
fn _lqr_linearization<'py>(py: Python<'py>, ctrl: &PyController) -> PyResult<MatrixPair<'py>> {
    with_lqr(ctrl, |l| {
        let (a, b) = l.linearization();
        (matrix_to_py(py, a), matrix_to_py(py, b))
    })
}

/// `_lqr_poles(ctrl) -> poles`: the closed-loop poles of an `armkit.control.LQR`, complex `(2 nq,)`.
#[pyfunction]
fn _lqr_poles<'py>(py: Python<'py>, ctrl: &PyController) -> PyResult<Bound<'py, PyArray1<numpy::Complex64>>> {
    let z = with_lqr(ctrl, |l| {
        l.closed_loop_poles().iter().map(|&(re, im)| numpy::Complex64::new(re, im)).collect::<Vec<_>>()
    })?;
    Ok(PyArray1::from_vec(py, z))
}

/// solve_continuous_are(a, b, q, r) -> P
///
/// The stabilising solution of `A^T P + P A - P B R^-1 B^T P + Q = 0` (sign function of the
/// Hamiltonian, then Newton-Kleinman steps). Parameters: `a` (n, n), `b` (n, m), `q` (n, n) symmetric
/// positive semidefinite, `r` (m, m) symmetric positive definite. Returns `P` (n, n). Raises
/// `ArmkitError` for bad shapes or values, or when no stabilising solution exists.
#[pyfunction]
pub fn solve_continuous_are<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
    r: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let (a, b, q, r) = (matrix_arg(a, "a")?, matrix_arg(b, "b")?, matrix_arg(q, "q")?, matrix_arg(r, "r")?);
    let p = py.detach(|| catch_panic(|| armkit::optimize::solve_care(&a, &b, &q, &r).py()))?;
    Ok(matrix_to_py(py, &p))
}

/// solve_discrete_are(a, b, q, r) -> P
///
/// The stabilising solution of `P = A^T P A - A^T P B (R + B^T P B)^-1 B^T P A + Q` (structure-preserving
/// doubling). Parameters and errors as `solve_continuous_are`. Returns `P` (n, n).
#[pyfunction]
pub fn solve_discrete_are<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
    r: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let (a, b, q, r) = (matrix_arg(a, "a")?, matrix_arg(b, "b")?, matrix_arg(q, "q")?, matrix_arg(r, "r")?);
    let p = py.detach(|| catch_panic(|| armkit::optimize::solve_dare(&a, &b, &q, &r).py()))?;
    Ok(matrix_to_py(py, &p))
}

/// Registers the functions of this file.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(solve_continuous_are, m)?)?;
    m.add_function(wrap_pyfunction!(solve_discrete_are, m)?)?;
    m.add_function(wrap_pyfunction!(_lqr_gain, m)?)?;
    m.add_function(wrap_pyfunction!(_lqr_riccati, m)?)?;
    m.add_function(wrap_pyfunction!(_lqr_linearization, m)?)?;
    m.add_function(wrap_pyfunction!(_lqr_poles, m)?)?;
    Ok(())
}
