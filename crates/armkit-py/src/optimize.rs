//! Optimal control in `armkit._core` (issue 18): the Riccati solvers (`solve_continuous_are`,
//! `solve_discrete_are`) and the typed LQR controller class (`_LQR`, the base of `armkit.control.LQR`).

use armkit::control::Lqr;
use armkit::math::DMat;
use numpy::{PyArray1, PyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::control::{gain_matrix, matrix_to_py, number, Law, PyController};
use crate::convert;
use crate::errors::{catch_panic, shape_err, IntoPyResult};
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

/// The linear-quadratic regulator `u = u_eq - K (x - x_ref)`, `x = [q; qd]`, about `(q_ref, 0, g(q_ref))`.
///
/// Parameters: `robot` (the believed model), `reference` (`q_ref`, `(nq,)`), `Q` (scalar, `(2 nq,)` or
/// `(2 nq, 2 nq)`, PSD), `R` (scalar, `(nq,)` or `(nq, nq)`, PD), `dt` (`None`: continuous design, else the
/// sampling period in s). `armkit.control.LQR` adds the design's read-outs (`gain`, `riccati`,
/// `linearization`, `closed_loop_poles`).
#[pyclass(extends = PyController, module = "armkit.control", name = "_LQR", subclass, frozen)]
pub struct PyLqr {
    /// The design (immutable after construction; the law in the base holds the running copy).
    design: Lqr,
}

#[pymethods]
impl PyLqr {
    #[new]
    #[pyo3(signature = (robot, reference, Q, R, dt=None))]
    #[allow(non_snake_case)]
    fn new<'py>(
        robot: &Bound<'py, Robot>,
        reference: &Bound<'py, PyAny>,
        Q: &Bound<'py, PyAny>,
        R: &Bound<'py, PyAny>,
        dt: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let model = robot.borrow().model_arc();
        let nq = model.nq;
        let q_ref = convert::single_vec(reference, "reference", &[nq])?;
        let q_weight = gain_matrix(Q, 2 * nq, "Q")?;
        let r_weight = gain_matrix(R, nq, "R")?;
        let period = dt.filter(|v| !v.is_none()).map(|v| number(v, "dt")).transpose()?;
        let lqr = catch_panic(|| Lqr::new(model, q_ref, &q_weight, &r_weight, period).py())?;
        let kwargs = [("reference", Some(reference)), ("Q", Some(Q)), ("R", Some(R)), ("dt", dt)];
        let base = PyController::build(robot, Law::Joint(Box::new(lqr.clone())), &kwargs)?;
        Ok(PyClassInitializer::from(base).add_subclass(PyLqr { design: lqr }))
    }
}

/// Runs `f` on the design of an `armkit.control.LQR`.
fn with_lqr<R>(ctrl: &Bound<'_, PyLqr>, f: impl FnOnce(&Lqr) -> R) -> PyResult<R> {
    Ok(f(&ctrl.get().design))
}

/// `_lqr_gain(ctrl) -> K`: the gain `(nq, 2 nq)` of an `armkit.control.LQR`.
#[pyfunction]
fn _lqr_gain<'py>(py: Python<'py>, ctrl: &Bound<'py, PyLqr>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    with_lqr(ctrl, |l| matrix_to_py(py, l.gain()))
}

/// `_lqr_riccati(ctrl) -> P`: the Riccati solution `(2 nq, 2 nq)` of an `armkit.control.LQR`.
#[pyfunction]
fn _lqr_riccati<'py>(py: Python<'py>, ctrl: &Bound<'py, PyLqr>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    with_lqr(ctrl, |l| matrix_to_py(py, l.riccati()))
}

/// `_lqr_linearization(ctrl) -> (A, B)`: the exact linearisation an `armkit.control.LQR` was designed on.
#[pyfunction]
fn _lqr_linearization<'py>(py: Python<'py>, ctrl: &Bound<'py, PyLqr>) -> PyResult<MatrixPair<'py>> {
    with_lqr(ctrl, |l| {
        let (a, b) = l.linearization();
        (matrix_to_py(py, a), matrix_to_py(py, b))
    })
}

/// `_lqr_poles(ctrl) -> poles`: the closed-loop poles of an `armkit.control.LQR`, complex `(2 nq,)`.
#[pyfunction]
fn _lqr_poles<'py>(py: Python<'py>, ctrl: &Bound<'py, PyLqr>) -> PyResult<Bound<'py, PyArray1<numpy::Complex64>>> {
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
    m.add_class::<PyLqr>()?;
    m.add_function(wrap_pyfunction!(solve_continuous_are, m)?)?;
    m.add_function(wrap_pyfunction!(solve_discrete_are, m)?)?;
    m.add_function(wrap_pyfunction!(_lqr_gain, m)?)?;
    m.add_function(wrap_pyfunction!(_lqr_riccati, m)?)?;
    m.add_function(wrap_pyfunction!(_lqr_linearization, m)?)?;
    m.add_function(wrap_pyfunction!(_lqr_poles, m)?)?;
    Ok(())
}
