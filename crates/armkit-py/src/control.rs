//! `armkit.control.Controller`: the one Python class behind every controller. It owns a core
//! `Box<dyn armkit::control::Controller>`; the Python classes of `armkit.control` (`PD`, `PDGravity`, ...,
//! `OperationalSpace`, `Impedance`, ...) subclass it and call `Controller.__new__(cls, kind, robot,
//! params)`, which dispatches on `kind` to the builder of its family: [`crate::control_joint::build`]
//! (joint space) or [`crate::control_task::build`] (task space and interaction).
//!
//! The simulator (`crate::sim`) runs the inner controller with the GIL released; `ctrl(t, q, qd, ft=None)`
//! calls it once from Python.

use std::sync::{Arc, Mutex, TryLockError};

use numpy::{PyArray1, PyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use armkit::control::{ControlInput, Controller, ForceTorqueReading, JointReference, PoseReference, Sensors};
use armkit::math::{DMat, Real, Vec6};
use armkit::Model;

use crate::convert;
use crate::errors::{catch_panic, shape_err, value_err, IntoPyResult};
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
    /// The model of the robot it was built for (frame names of `ft_frame`, the default plant of
    /// `closed_loop_poles`).
    pub model: Arc<Model>,
    /// The robot and a copy of the parameters it was built from (for `__reduce__`).
    recipe: (Py<Robot>, Py<PyDict>),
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

    /// Like [`PyController::with`], but an `ArmkitError` instead of waiting when another thread (a
    /// simulation running with the GIL released) holds the controller.
    pub fn try_with<R>(&self, f: impl FnOnce(&mut Box<dyn Controller>) -> R) -> PyResult<R> {
        match self.inner.try_lock() {
            Ok(mut g) => Ok(f(&mut g)),
            Err(TryLockError::WouldBlock) => {
                Err(value_err("the controller is in use by another thread (a running simulation)"))
            }
            Err(TryLockError::Poisoned(_)) => Ok(self.with(f)),
        }
    }

    /// The frame index named by an `ft_frame` argument (`None`: the model's end effector).
    fn frame_of(&self, frame: Option<&Bound<'_, PyAny>>) -> PyResult<usize> {
        let Some(frame) = frame.filter(|f| !f.is_none()) else { return Ok(self.model.end_effector) };
        if let Ok(s) = frame.cast::<PyString>() {
            return self.model.frame_index(&s.to_cow()?).py();
        }
        let n = self.model.frames.len() as i64;
        match frame.extract::<i64>() {
            Ok(i) if (-n..n).contains(&i) => Ok(if i < 0 { (i + n) as usize } else { i as usize }),
            Ok(i) => Err(shape_err(format!("ft_frame: index {i} out of range for {n} frames"))),
            Err(_) => Err(value_err("ft_frame must be a frame name (str), an index (int) or None")),
        }
    }
}

#[pymethods]
impl PyController {
    /// `Controller(kind, robot, params)`: the controller of family `kind` for `robot` (the model it
    /// believes), with the keyword parameters `params` (a dict). Use the subclasses of `armkit.control`.
    #[new]
    fn new(kind: &str, robot: &Bound<'_, Robot>, params: &Bound<'_, PyDict>) -> PyResult<Self> {
        let recipe = (robot.clone().unbind(), params.copy()?.unbind());
        let robot = robot.borrow();
        let inner = match crate::control_joint::build(kind, &robot, params)? {
            Some(c) => c,
            None => match crate::control_task::build(kind, &robot, params)? {
                Some(c) => c,
                None => match crate::optimize::build(kind, &robot, params)? {
                    Some(c) => c,
                    None => return Err(value_err(format!("unknown controller kind '{kind}'"))),
                },
            },
        };
        Ok(PyController { inner: Mutex::new(inner), kind: kind.to_string(), model: robot.model_arc(), recipe })
    }

    /// Pickling: rebuilds the same class from its kind, robot and parameters, then restores the internal
    /// state (`get_state`), so that an unpickled PID continues with the same integral. `copy.deepcopy`
    /// goes the same way.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        let this = slf.borrow();
        let state = this.try_with(|c| convert::vector_to_py(py, &c.state()))?;
        let rebuild = py.import("armkit.control")?.getattr("_rebuild")?;
        let args = (slf.get_type(), this.kind.clone(), this.recipe.0.clone_ref(py), this.recipe.1.clone_ref(py), state);
        Ok((rebuild, args).into_pyobject(py)?.into_any())
    }

    /// `ctrl(t, q, qd, ft=None, ft_frame=None) -> tau`: one control instant, as a real robot's loop calls
    /// it. `t` time (s; a PID integrates over the difference between successive calls' `t`, the first
    /// call integrating nothing), `q`, `qd` measured positions and velocities `(nq,)`, `ft` an optional
    /// force/torque reading `[f; n]` `(6,)` (N, N m) in the sensor frame `ft_frame` (a frame name or
    /// index; `None`: the end effector). Returns the commanded torques `tau` `(nq,)` (N m or N) and
    /// updates the internal state. Raises `ShapeError` for wrong shapes or non-finite inputs,
    /// `ArmkitError` for a bad time or a controller busy in a simulation.
    #[pyo3(signature = (t, q, qd, ft=None, ft_frame=None))]
    fn __call__<'py>(
        &self,
        py: Python<'py>,
        t: Real,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        ft: Option<&Bound<'py, PyAny>>,
        ft_frame: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let nq = self.model.nq;
        if !t.is_finite() {
            return Err(value_err("t must be finite"));
        }
        let q = single(q, nq, "q")?;
        let qd = single(qd, nq, "qd")?;
        let mut sensors = Sensors::default();
        if let Some(ft) = ft.filter(|f| !f.is_none()) {
            let w = single(ft, 6, "ft")?;
            let frame = self.frame_of(ft_frame)?;
            sensors.ft = Some(ForceTorqueReading { frame, wrench: Vec6::from_column_slice(w.as_slice()) });
        }
        let mut tau = vec![0.0; nq];
        catch_panic(|| {
            self.try_with(|c| {
                let input = ControlInput { t, q: q.as_slice(), qd: qd.as_slice(), sensors: &sensors };
                c.compute(&input, &mut tau)
            })?
            .py()
        })?;
        Ok(convert::vector_to_py(py, &tau))
    }

    /// The reference of the last call (`(nq,)` for a joint-space law: `q_d(t)`; before the first call
    /// `q_d(0)`; a task-space law documents its own).
    #[getter]
    fn reference<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.try_with(|c| convert::vector_to_py(py, c.reference()))
    }

    /// The tracking error of the last call (`(nq,)` for a joint-space law: `q_d - q`; zeros before the
    /// first call).
    #[getter]
    fn error<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.try_with(|c| convert::vector_to_py(py, c.error()))
    }

    /// The internal state as a flat array (e.g. a PID's `[integral (nq); filtered rate (nq); t_last]`;
    /// empty for a stateless law), for checkpoints: `set_state(get_state())` restores it exactly.
    fn get_state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.try_with(|c| convert::vector_to_py(py, &c.state()))
    }

    /// Restores a state written by `get_state` (`ShapeError` for a wrong length).
    fn set_state(&self, state: &Bound<'_, PyAny>) -> PyResult<()> {
        let a = convert::f64_array(state, "state")?;
        let v: Vec<f64> = numpy::PyArrayMethods::to_vec(&a).map_err(|_| shape_err("state: not contiguous"))?;
        self.try_with(|c| c.set_state(&v))?.py()
    }

    /// The linearised closed loop `A_cl` about the equilibrium `(q, qd = 0)` at time `t` on `robot`
    /// (`None`: the robot the controller was built for): `(2nq, 2nq)`, or `(3nq, 3nq)` with the integral
    /// states `[q; qd; z]` of a PID. `A_cl = A + B du/dx` with `(A, B) = robot.state_space(q, 0, u)`
    /// (central differences, step 1e-6; see `closed_loop_poles`).
    #[pyo3(signature = (q, t=0.0, robot=None))]
    fn closed_loop_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        t: Real,
        robot: Option<&Robot>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let plant = robot.map(|r| r.model_arc()).unwrap_or_else(|| self.model.clone());
        let q = single(q, plant.nq, "q")?;
        let c = self.try_with(|c| c.box_clone())?;
        let a = catch_panic(|| armkit::control::closed_loop_matrix(&plant, &*c, t, q.as_slice()).py())?;
        Ok(matrix_to_py(py, &a))
    }

    /// The closed-loop poles about the equilibrium `(q, qd = 0)` at time `t` (1/s): the eigenvalues of
    /// `closed_loop_matrix(q, t, robot)`, a complex array `(2nq,)` (`(3nq,)` with a PID's integral
    /// states), sorted by real part then imaginary part. `q` should be an equilibrium of the loop (the
    /// reference for PDGravity / ComputedTorque, `pd_equilibrium(...)` for PD). With an exact model,
    /// computed torque's poles are the roots of `s^2 + Kd s + Kp` at every `q`.
    #[pyo3(signature = (q, t=0.0, robot=None))]
    fn closed_loop_poles<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        t: Real,
        robot: Option<&Robot>,
    ) -> PyResult<Bound<'py, PyArray1<numpy::Complex64>>> {
        let plant = robot.map(|r| r.model_arc()).unwrap_or_else(|| self.model.clone());
        let q = single(q, plant.nq, "q")?;
        let c = self.try_with(|c| c.box_clone())?;
        let mut poles = catch_panic(|| armkit::control::closed_loop_poles(&plant, &*c, t, q.as_slice()).py())?;
        poles.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        let z: Vec<numpy::Complex64> = poles.iter().map(|&(re, im)| numpy::Complex64::new(re, im)).collect();
        Ok(PyArray1::from_vec(py, z))
    }

    fn __repr__(&self) -> String {
        let name = self.with(|c| c.name());
        format!("<armkit.control.{name} of '{}' ({} coordinates)>", self.model.name, self.model.nq)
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

/// A matrix as a new `(rows, cols)` float64 array (row-major).
pub fn matrix_to_py<'py>(py: Python<'py>, m: &DMat) -> Bound<'py, PyArrayDyn<f64>> {
    let (r, c) = m.shape();
    let out = convert::output_uninit(py, None, &[r, c]);
    // SAFETY: `out` is fresh and not yet visible to Python; every entry is written below.
    let buf = unsafe { convert::output_slice(&out) };
    for i in 0..r {
        for j in 0..c {
            buf[i * c + j] = m[(i, j)];
        }
    }
    out
}

/// A single (unbatched) finite vector of `n` entries.
fn single<'py>(obj: &Bound<'py, PyAny>, n: usize, what: &str) -> PyResult<convert::Batch<'py>> {
    let b = convert::batch(obj, what, &[n])?;
    if b.batched {
        return Err(shape_err(format!("{what}: expected shape ({n},), got a batch")));
    }
    Ok(b)
}

/// Registers the controller base class on `armkit._core`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyController>()?;
    Ok(())
}
