//! Optimal control in `armkit._core` (issue 18): the Riccati solvers (`solve_continuous_are`,
//! `solve_discrete_are`), the typed LQR controller class (`_LQR`, the base of `armkit.control.LQR`), and
//! control-limited DDP (`_ddp`, behind `armkit.optimize.ddp`) with the reading of its cost terms
//! (`armkit.optimize`'s cost classes, also used by `armkit.control.MPC`).

use armkit::control::Lqr;
use armkit::math::{DMat, Mat3, Real, Vec3};
use armkit::optimize::{Cost, CostKind, Ddp, DdpOptions, DdpProblem};
use armkit::Model;
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::control::{gain_matrix, matrix_to_py, number, numeric_array, Law, PyController};
use crate::convert;
use crate::errors::{catch_panic, shape_err, value_err, IntoPyResult};
use crate::robot::{frame_index_in, Robot};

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

/// A cost term's weights: a number (every residual) or an array of `n`, finite and `>= 0`.
fn weights_arg(obj: &Bound<'_, PyAny>, n: usize, what: &str) -> PyResult<Vec<Real>> {
    let a = numeric_array(obj, what)?;
    // SAFETY: a fresh or checked C-contiguous array, read while alive.
    let x = unsafe { numpy::PyArrayMethods::as_slice(&a) }.map_err(|_| shape_err(format!("{what}: not contiguous")))?;
    let w = match (a.ndim(), x.len()) {
        (0, 1) => vec![x[0]; n],
        (1, len) if len == n => x.to_vec(),
        _ => return Err(shape_err(format!("{what}: expected a number or shape ({n},), got shape {:?}", a.shape()))),
    };
    armkit::error::check_finite(what, &w).py()?;
    if w.iter().any(|v| *v < 0.0) {
        return Err(value_err(format!("{what}: weights must be >= 0")));
    }
    Ok(w)
}

/// An optional joint vector (`None`: `default`).
fn vector_or(obj: &Bound<'_, PyAny>, n: usize, what: &str, default: Real) -> PyResult<Vec<Real>> {
    if obj.is_none() {
        Ok(vec![default; n])
    } else {
        convert::single_vec(obj, what, &[n])
    }
}

/// The core cost term of one of `armkit.optimize`'s cost objects, read through its `_spec()`:
/// `(kind, frame, a, b, weights, weight, terminal_weight)` with `kind` one of `"state"` (`a = q_ref`,
/// `b = qd_ref`), `"control"` (`a = u_ref`), `"frame_position"` (`a = target (3,)`),
/// `"frame_orientation"` (`a = target (3, 3)`), `"joint_limits"` (`a = lower`, `b = upper`, `None`: the
/// model's limits).
pub fn cost_arg(model: &Model, obj: &Bound<'_, PyAny>) -> PyResult<Cost> {
    let spec = obj.call_method0("_spec").map_err(|_| {
        PyTypeError::new_err("costs: each entry must be a cost of armkit.optimize (StateCost, ControlCost, ...)")
    })?;
    type Spec<'py> = (
        String,
        Bound<'py, PyAny>,
        Bound<'py, PyAny>,
        Bound<'py, PyAny>,
        Bound<'py, PyAny>,
        Bound<'py, PyAny>,
        Bound<'py, PyAny>,
    );
    let (kind, frame, a, b, weights, weight, terminal): Spec<'_> = spec.extract()?;
    let nq = model.nq;
    let weight = number(&weight, "cost weight")?;
    let terminal_weight = number(&terminal, "cost terminal_weight")?;
    let kind = match kind.as_str() {
        "state" => CostKind::State {
            q_ref: convert::single_vec(&a, "StateCost q_ref", &[nq])?,
            qd_ref: vector_or(&b, nq, "StateCost qd_ref", 0.0)?,
            weights: weights_arg(&weights, 2 * nq, "StateCost weights")?,
        },
        "control" => CostKind::Control {
            u_ref: vector_or(&a, nq, "ControlCost reference", 0.0)?,
            weights: weights_arg(&weights, nq, "ControlCost weights")?,
        },
        "frame_position" => CostKind::FramePosition {
            frame: frame_index_in(model, Some(&frame))?,
            target: Vec3::from_column_slice(convert::single(&a, "FramePositionCost target", &[3])?.as_slice()),
            weights: Vec3::from_column_slice(&weights_arg(&weights, 3, "FramePositionCost weights")?),
        },
        "frame_orientation" => {
            let r = convert::single(&a, "FrameOrientationCost target", &[3, 3])?;
            CostKind::FrameOrientation {
                frame: frame_index_in(model, Some(&frame))?,
                target: Mat3::from_row_slice(r.as_slice()),
                weights: Vec3::from_column_slice(&weights_arg(&weights, 3, "FrameOrientationCost weights")?),
            }
        }
        "joint_limits" => CostKind::JointLimits {
            lower: if a.is_none() {
                model.lower.clone()
            } else {
                convert::single_vec(&a, "JointLimitCost lower", &[nq])?
            },
            upper: if b.is_none() {
                model.upper.clone()
            } else {
                convert::single_vec(&b, "JointLimitCost upper", &[nq])?
            },
            weights: weights_arg(&weights, nq, "JointLimitCost weights")?,
        },
        other => return Err(value_err(format!("unknown cost kind '{other}'"))),
    };
    let cost = Cost { kind, weight, terminal_weight };
    cost.validate(model).py()?;
    Ok(cost)
}

/// The cost terms of a `costs=` list.
pub fn costs_arg(model: &Model, costs: &Bound<'_, PyAny>) -> PyResult<Vec<Cost>> {
    let mut out = Vec::new();
    for c in costs.try_iter()? {
        out.push(cost_arg(model, &c?)?);
    }
    if out.is_empty() {
        return Err(value_err("costs: give at least one cost term"));
    }
    Ok(out)
}

/// A `tau_limits=` argument as received (a bool, `None` or an array; see [`tau_limits_arg`]), with a
/// Rust default (`TauLimits::Flag(true)`) for signatures.
pub enum TauLimits<'py> {
    /// `True` / `False` (`None` reads as `False`).
    Flag(bool),
    /// A number or array of bounds.
    Value(Bound<'py, PyAny>),
}

impl<'py> FromPyObject<'_, 'py> for TauLimits<'py> {
    type Error = PyErr;

    fn extract(obj: pyo3::Borrowed<'_, 'py, PyAny>) -> PyResult<Self> {
        if obj.is_none() {
            return Ok(TauLimits::Flag(false));
        }
        if let Ok(b) = obj.cast::<pyo3::types::PyBool>() {
            return Ok(TauLimits::Flag(b.is_true()));
        }
        Ok(TauLimits::Value(obj.to_owned()))
    }
}

impl<'py> TauLimits<'py> {
    /// The argument as a Python object (for a controller's pickling recipe).
    pub fn to_object(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        match self {
            TauLimits::Flag(b) => pyo3::types::PyBool::new(py, *b).to_owned().into_any(),
            TauLimits::Value(v) => v.clone(),
        }
    }
}

/// A `tau_limits=` argument: `True` (the model's effort limits, which must be finite and positive), `False`
/// or `None` (unbounded), a number or `(nq,)` array `l` (`-l <= tau <= l`), or a `(2, nq)` array
/// `[lower, upper]`.
pub fn tau_limits_arg(model: &Model, arg: &TauLimits<'_>) -> PyResult<Option<(Vec<Real>, Vec<Real>)>> {
    let nq = model.nq;
    let obj = match arg {
        TauLimits::Flag(false) => return Ok(None),
        TauLimits::Value(v) => v,
        TauLimits::Flag(true) => {
            let e = &model.effort_limits;
            if e.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(value_err(
                    "tau_limits=True: the robot's effort limits are not all finite and > 0; pass them",
                ));
            }
            return Ok(Some((e.iter().map(|v| -v).collect(), e.clone())));
        }
    };
    let a = numeric_array(obj, "tau_limits")?;
    // SAFETY: a fresh or checked C-contiguous array, read while alive.
    let x = unsafe { numpy::PyArrayMethods::as_slice(&a) }.map_err(|_| shape_err("tau_limits: not contiguous"))?;
    armkit::error::check_finite("tau_limits", x).py()?;
    let (lo, hi): (Vec<Real>, Vec<Real>) = match (a.ndim(), x.len()) {
        (0, 1) => (vec![-x[0]; nq], vec![x[0]; nq]),
        (1, n) if n == nq => (x.iter().map(|v| -v).collect(), x.to_vec()),
        (2, n) if n == 2 * nq && a.shape()[0] == 2 => (x[..nq].to_vec(), x[nq..].to_vec()),
        _ => {
            return Err(shape_err(format!("tau_limits: expected a number, ({nq},) or (2, {nq}), got {:?}", a.shape())))
        }
    };
    if lo.iter().zip(&hi).any(|(l, h)| l > h) {
        return Err(value_err("tau_limits: lower must be <= upper"));
    }
    Ok(Some((lo, hi)))
}

/// The solution of a [`Ddp`] as the dict `armkit.optimize.DDPResult` is built from.
pub fn ddp_result<'py>(py: Python<'py>, ddp: &Ddp) -> PyResult<Bound<'py, PyDict>> {
    let nq = ddp.problem().model.nq;
    let t = ddp.problem().horizon;
    let out = PyDict::new(py);
    let xs = convert::array(py, Some(t + 1), &[2 * nq], false)?;
    let us = convert::array(py, Some(t), &[nq], false)?;
    let ks = convert::array(py, Some(t), &[nq, 2 * nq], false)?;
    {
        // SAFETY: fresh C-contiguous arrays owned here.
        let (x, u, k) = unsafe { (xs.as_slice_mut()?, us.as_slice_mut()?, ks.as_slice_mut()?) };
        for (i, s) in ddp.states().iter().enumerate() {
            x[i * 2 * nq..(i + 1) * 2 * nq].copy_from_slice(s.as_slice());
        }
        for (i, s) in ddp.controls().iter().enumerate() {
            u[i * nq..(i + 1) * nq].copy_from_slice(s.as_slice());
        }
        for (i, g) in ddp.gains().iter().enumerate() {
            convert::write_matrix(g, &mut k[i * 2 * nq * nq..(i + 1) * 2 * nq * nq]);
        }
    }
    out.set_item("states", xs)?;
    out.set_item("tau", us)?;
    out.set_item("gains", ks)?;
    out.set_item("cost", ddp.cost())?;
    out.set_item("costs", ddp.cost_history().to_vec())?;
    out.set_item("iterations", ddp.iterations())?;
    out.set_item("reason", ddp.stop_reason().as_str())?;
    out.set_item("stop", ddp.stop_criterion())?;
    Ok(out)
}

/// `_ddp(robot, q0, qd0, horizon, dt, costs, tau_limits, iterations, tolerance, warm_tau, warm_states,
/// warm_gains) -> dict`: the core of `armkit.optimize.ddp` (see there).
#[pyfunction]
#[pyo3(signature = (robot, q0, qd0, horizon, dt, costs, tau_limits, iterations, tolerance, warm_tau=None, warm_states=None, warm_gains=None))]
#[allow(clippy::too_many_arguments)]
fn _ddp<'py>(
    py: Python<'py>,
    robot: &Bound<'py, Robot>,
    q0: &Bound<'py, PyAny>,
    qd0: &Bound<'py, PyAny>,
    horizon: i64,
    dt: &Bound<'py, PyAny>,
    costs: &Bound<'py, PyAny>,
    tau_limits: TauLimits<'py>,
    iterations: i64,
    tolerance: &Bound<'py, PyAny>,
    warm_tau: Option<&Bound<'py, PyAny>>,
    warm_states: Option<&Bound<'py, PyAny>>,
    warm_gains: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let horizon = crate::convert::count(horizon, "horizon")?;
    let iterations = crate::convert::count(iterations, "iterations")?;
    let model = robot.borrow().model_arc();
    let nq = model.nq;
    let mut x0 = convert::single_vec(q0, "q0", &[nq])?;
    x0.extend(convert::single_vec(qd0, "qd0", &[nq])?);
    let dt = number(dt, "dt")?;
    let tolerance = number(tolerance, "tolerance")?;
    if !(tolerance.is_finite() && tolerance >= 0.0) {
        return Err(value_err("tolerance must be finite and >= 0"));
    }
    if iterations > 100_000 {
        return Err(value_err("iterations must be <= 100000"));
    }
    let costs = costs_arg(&model, costs)?;
    let limits = tau_limits_arg(&model, &tau_limits)?;
    let problem = DdpProblem { model, costs, horizon, dt, limits };
    let options = DdpOptions { max_iterations: iterations, tolerance };
    let warm_tau = warm_tau
        .filter(|v| !v.is_none())
        .map(|v| convert::single_vec(v, "warm_start tau", &[horizon, nq]))
        .transpose()?;
    let warm_states = warm_states
        .filter(|v| !v.is_none())
        .map(|v| convert::single_vec(v, "warm_start states", &[horizon + 1, 2 * nq]))
        .transpose()?;
    let warm_gains = warm_gains
        .filter(|v| !v.is_none())
        .map(|v| convert::single_vec(v, "warm_start gains", &[horizon, nq, 2 * nq]))
        .transpose()?;
    let ddp = py.detach(|| {
        catch_panic(|| {
            let mut ddp = Ddp::new(problem, options, &x0).py()?;
            if let Some(us) = &warm_tau {
                ddp.warm_start(&x0, us, warm_states.as_deref(), warm_gains.as_deref()).py()?;
            }
            ddp.solve();
            Ok(ddp)
        })
    })?;
    ddp_result(py, &ddp)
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
    m.add_function(wrap_pyfunction!(_ddp, m)?)?;
    Ok(())
}
