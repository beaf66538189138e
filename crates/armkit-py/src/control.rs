//! `armkit.control.Controller`: the base Python class of every controller law. It owns the core law
//! ([`Law`]: a `Box<dyn armkit::control::Controller>`, or a `Box<dyn TaskLaw>` for the task-space and
//! interaction laws, whose frame quantities `task_diagnostics()` reads through the trait) behind the
//! try-only lock of [`crate::lock`]. Each law is its own typed subclass (`#[pyclass(extends =
//! PyController)]`, its signature in `#[pyo3(signature = ...)]`): the joint-space ones in
//! [`crate::control_joint`], the task-space and interaction ones in [`crate::control_task`]. Those files
//! build on this one (the argument readers below); this one knows none of them.
//!
//! The simulator (`crate::sim`) runs the inner controller with the GIL released; `ctrl(t, q, qd, ft=None)`
//! calls it once from Python. `name`, `nq` and `repr` read values stored outside the lock; every other
//! accessor either works or raises "the controller is in use" (never waits).

use std::sync::Arc;

use numpy::{PyArray1, PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use armkit::control::{ControlInput, Controller, ForceTorqueReading, JointReference, PoseReference, Sensors, TaskLaw};
use armkit::math::{DMat, Real, Vec6};
use armkit::Model;

use crate::convert;
use crate::errors::{catch_panic, shape_err, value_err, IntoPyResult};
use crate::lock::{Busy, BusyGuard};
use crate::robot::Robot;
use crate::trajectory::{PyCartesianTrajectory, PyJointTrajectory};

/// A number parameter: a `TypeError` for text (`kp="100"`), a bool, or anything that is not a real number.
pub fn number(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Real> {
    if obj.is_instance_of::<PyString>() || obj.is_instance_of::<pyo3::types::PyBool>() {
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "{what}: expected a number, got {}",
            obj.get_type().name()?
        )));
    }
    obj.extract::<Real>().map_err(|_| pyo3::exceptions::PyTypeError::new_err(format!("{what}: expected a number")))
}

/// A numeric array parameter as float64: a `TypeError` for text or objects (`kp="100"`, `["1", "2"]`),
/// which `numpy.asarray(..., dtype=float)` would silently convert.
pub fn numeric_array<'py>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if obj.cast::<PyArrayDyn<f64>>().is_err() {
        let raw = obj.py().import("numpy")?.call_method1("asarray", (obj,))?;
        let kind: String = raw.getattr("dtype")?.getattr("kind")?.extract()?;
        if !matches!(kind.as_str(), "b" | "i" | "u" | "f") {
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "{what}: expected numbers, got an array of dtype kind '{kind}'"
            )));
        }
    }
    convert::f64_array(obj, what)
}

/// A gain as an `n x n` matrix from a scalar (`k I`), a vector of `n` (`diag(k)`) or an `n x n` matrix.
/// Every entry finite; a diagonal gain must be >= 0 (`ShapeError` / `ArmkitError` naming `what`).
pub fn gain_matrix(obj: &Bound<'_, PyAny>, n: usize, what: &str) -> PyResult<DMat> {
    let a = numeric_array(obj, what)?;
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

/// A joint-space reference: a `JointTrajectory` of `nq` coordinates, or a configuration `(nq,)`.
pub fn joint_reference(obj: &Bound<'_, PyAny>, nq: usize, what: &str) -> PyResult<JointReference> {
    if let Ok(t) = obj.cast::<PyJointTrajectory>() {
        let inner = t.get().inner.clone();
        if inner.dof() != nq {
            return Err(shape_err(format!("{what}: the trajectory has {} coordinates, the robot {nq}", inner.dof())));
        }
        return Ok(JointReference::Trajectory(inner));
    }
    Ok(JointReference::Constant(convert::single_vec(obj, what, &[nq])?))
}

/// A task-space reference: a `CartesianTrajectory`, or a pose `(4, 4)` (a rigid transform, checked).
pub fn pose_reference(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<PoseReference> {
    if let Ok(t) = obj.cast::<PyCartesianTrajectory>() {
        return Ok(PoseReference::Trajectory(t.get().inner.clone()));
    }
    Ok(PoseReference::Constant(convert::pose(obj, what)?))
}

/// The core law a [`PyController`] owns.
#[derive(Clone, Debug)]
pub enum Law {
    /// A joint-space law (or any other core controller).
    Joint(Box<dyn Controller>),
    /// A task-space or interaction law (its frame quantities are readable).
    Task(Box<dyn TaskLaw>),
}

impl Law {
    /// A copy with the same parameters and internal state, as a plain controller (for batches).
    pub fn box_clone(&self) -> Box<dyn Controller> {
        match self {
            Law::Joint(c) => c.clone(),
            Law::Task(c) => {
                let b: Box<dyn TaskLaw> = c.clone();
                b
            }
        }
    }
    /// The task-space law, if it is one.
    pub fn task(&self) -> Option<&dyn TaskLaw> {
        match self {
            Law::Joint(_) => None,
            Law::Task(c) => Some(&**c),
        }
    }
}

impl std::ops::Deref for Law {
    type Target = dyn Controller;
    fn deref(&self) -> &(dyn Controller + 'static) {
        match self {
            Law::Joint(c) => &**c,
            Law::Task(c) => &**c,
        }
    }
}

impl std::ops::DerefMut for Law {
    fn deref_mut(&mut self) -> &mut (dyn Controller + 'static) {
        match self {
            Law::Joint(c) => &mut **c,
            Law::Task(c) => &mut **c,
        }
    }
}

/// The base class of every armkit controller (see `armkit.control`); not constructible itself.
#[pyclass(module = "armkit.control", name = "Controller", subclass, frozen)]
pub struct PyController {
    /// The core law; held while a simulation or a call runs it.
    pub inner: Busy<Law>,
    /// The law's name (read without the lock).
    name: &'static str,
    /// Whether the law needs a force/torque sensor (fixed at construction).
    needs_ft: bool,
    /// The model of the robot it was built for (frame names of `ft_frame`, the default plant of
    /// `closed_loop_poles`, `nq`).
    pub model: Arc<Model>,
    /// The integral gain of a law with integral action (`PID`, `Decentralized`), for `closed_loop_matrix`.
    integral_gain: Option<DMat>,
    /// The robot and a snapshot (deep copy) of the keyword arguments it was built from (for `__reduce__`).
    recipe: (Py<Robot>, Py<PyDict>),
}

impl PyController {
    /// The base part of a law's class: `law` for `robot`, rebuilt on unpickling from `kwargs` (the class's
    /// keyword arguments; deep-copied here, so that later changes to the caller's arrays change nothing).
    pub fn build(robot: &Bound<'_, Robot>, law: Law, kwargs: &[(&str, Option<&Bound<'_, PyAny>>)]) -> PyResult<Self> {
        let py = robot.py();
        let deepcopy = py.import("copy")?.getattr("deepcopy")?;
        let recipe = PyDict::new(py);
        for (k, v) in kwargs {
            let v = match *v {
                // trajectories are immutable: shared; everything else is a deep copy
                Some(v) if v.cast::<PyJointTrajectory>().is_ok() || v.cast::<PyCartesianTrajectory>().is_ok() => {
                    v.clone()
                }
                Some(v) => deepcopy.call1((v,))?,
                None => py.None().into_bound(py),
            };
            recipe.set_item(*k, v)?;
        }
        let model = robot.borrow().model_arc();
        Ok(PyController {
            name: law.name(),
            needs_ft: law.needs_ft_sensor(),
            inner: Busy::new(law),
            model,
            integral_gain: None,
            recipe: (robot.clone().unbind(), recipe.unbind()),
        })
    }

    /// With the integral gain `Ki` of a PID-type law (`closed_loop_matrix` then adds the integral states).
    pub fn with_integral_gain(mut self, ki: DMat) -> Self {
        self.integral_gain = Some(ki);
        self
    }

    /// The law, or `ArmkitError("the controller is in use ...")` when a simulation or a call holds it
    /// (never waits: see [`crate::lock`]). A lock poisoned by a panic is taken over after a reset.
    pub fn lock(&self) -> PyResult<BusyGuard<'_, Law>> {
        self.inner.lock_or("controller", |c| c.reset())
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

    /// One evaluation with an optional reading `ft` in frame `frame`.
    fn evaluate(&self, t: Real, q: &[Real], qd: &[Real], ft: Option<(usize, Vec6)>) -> PyResult<Vec<Real>> {
        if !t.is_finite() {
            return Err(value_err("t must be finite"));
        }
        let sensors = Sensors { ft: ft.map(|(frame, wrench)| ForceTorqueReading { frame, wrench }) };
        let mut tau = vec![0.0; self.model.nq];
        let mut law = self.lock()?;
        catch_panic(|| {
            let input = ControlInput { t, q, qd, sensors: &sensors };
            law.compute(&input, &mut tau).py()
        })?;
        Ok(tau)
    }
}

#[pymethods]
impl PyController {
    /// Pickling: rebuilds the same class from its robot and (snapshot) keyword arguments, then restores the
    /// internal state (`get_state`), so that an unpickled PID continues with the same integral.
    /// `copy.copy` and `copy.deepcopy` go the same way (independent copies).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        let this = slf.get();
        let state = convert::vector_to_py(py, &this.lock()?.state());
        let rebuild = py.import("armkit.control")?.getattr("_rebuild")?;
        let args = (slf.get_type(), this.recipe.0.clone_ref(py), this.recipe.1.bind(py).copy()?, state);
        Ok((rebuild, args).into_pyobject(py)?.into_any())
    }

    /// `ctrl(t, q, qd, ft=None, ft_frame=None) -> tau`: one control instant, as a real robot's loop calls
    /// it. `t` time (s; a PID integrates over the difference between successive calls' `t`, the first
    /// call integrating nothing), `q`, `qd` measured positions and velocities `(nq,)`, `ft` an optional
    /// force/torque reading `[f; n]` `(6,)` (N, N m) in the sensor frame `ft_frame` (a frame name or
    /// index; `None`: the end effector). Returns the commanded torques `tau` `(nq,)` (N m or N) and
    /// updates the internal state. Raises `ShapeError` for wrong shapes, `NonFiniteError`/`ShapeError`
    /// for non-finite inputs or a non-finite torque, `ArmkitError` for a bad time or a controller in use.
    /// `armkit.Simulation` runs the built-in law directly (no Python per step): overriding `__call__` in
    /// a Python subclass changes calls from Python only; pass a plain callable to `Simulation.run` to
    /// simulate a Python law.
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
        let q = convert::single(q, "q", &[nq])?;
        let qd = convert::single(qd, "qd", &[nq])?;
        let ft = match ft.filter(|f| !f.is_none()) {
            Some(ft) => {
                Some((self.frame_of(ft_frame)?, Vec6::from_column_slice(convert::single(ft, "ft", &[6])?.as_slice())))
            }
            None => None,
        };
        let tau = self.evaluate(t, q.as_slice(), qd.as_slice(), ft)?;
        Ok(convert::vector_to_py(py, &tau))
    }

    /// One evaluation of a task-space or interaction controller: `tau` `(nq,)` for time `t` (s), `q`, `qd`
    /// `(nq,)` and, optionally, a force/torque reading `wrench` `(6,)` `[f; n]` (the wrench the environment
    /// exerts on the tool, in the axes of `sensor_frame` (a frame index; default: the controlled frame),
    /// moment about its origin). The same evaluation as `ctrl(t, q, qd, ft=wrench, ft_frame=sensor_frame)`
    /// except for the default sensor frame. `ShapeError` for wrong shapes, `ArmkitError` for a failing law
    /// (e.g. an Euler-angle representation singularity, or a force law without `wrench`).
    #[pyo3(signature = (t, q, qd, wrench=None, sensor_frame=None))]
    fn task_compute<'py>(
        &self,
        py: Python<'py>,
        t: Real,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        wrench: Option<&Bound<'py, PyAny>>,
        sensor_frame: Option<usize>,
    ) -> PyResult<Bound<'py, PyArray1<Real>>> {
        let nq = self.model.nq;
        let q = convert::single(q, "q", &[nq])?;
        let qd = convert::single(qd, "qd", &[nq])?;
        let ft = match wrench.filter(|w| !w.is_none()) {
            Some(w) => {
                let w = Vec6::from_column_slice(convert::single(w, "wrench", &[6])?.as_slice());
                let frame = match sensor_frame {
                    Some(f) => f,
                    None => self.lock()?.task().map_or(self.model.end_effector, |c| c.task().frame),
                };
                Some((frame, w))
            }
            None => None,
        };
        let tau = self.evaluate(t, q.as_slice(), qd.as_slice(), ft)?;
        Ok(PyArray1::from_vec(py, tau))
    }

    /// The last evaluation of a task-space or interaction controller, as a dict of numpy arrays and floats:
    /// `pose` (4x4 `world_from_frame`), `twist` (6, world axes), `error` and `error_rate` (6, the pose error
    /// `[p_d - p; e_O]` in the chosen representation), `task_inertia` (m x m `Lambda`, m = selected axes),
    /// `damping` (the damping applied to `Lambda` or the pseudo-inverse, 0 away from singularities),
    /// `sigma_min` (smallest eigenvalue of `J H^-1 J^T`, or its lower bound), `euler_det` (`|det T|` of the
    /// Euler-angle map, 1 otherwise), `wrench` (6, the filtered external wrench in world axes at the frame's
    /// origin), and for the force laws `force` (3, measured force the tool applies, world) and
    /// `force_error` (3); for `Admittance` `offset` (6, the compliant offset `dx`). `ArmkitError` for a
    /// controller that is not task-space, or one in use.
    fn task_diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let law = self.lock()?;
        let c = law.task().ok_or_else(|| value_err(format!("{} is not a task-space controller", self.name)))?;
        let (st, extras, diag) = (c.task(), c.extras(), c.diagnostics());
        let d = PyDict::new(py);
        let mut pose = [0.0; 16];
        convert::write_se3(&st.pose, &mut pose);
        d.set_item("pose", PyArray1::from_slice(py, &pose).reshape([4, 4])?)?;
        d.set_item("twist", PyArray1::from_slice(py, st.twist.as_slice()))?;
        d.set_item("error", PyArray1::from_slice(py, st.e.as_slice()))?;
        d.set_item("error_rate", PyArray1::from_slice(py, st.edot.as_slice()))?;
        let m = st.m;
        let lam: Vec<Real> = (0..m * m).map(|k| st.lambda[(k / m, k % m)]).collect();
        d.set_item("task_inertia", PyArray1::from_vec(py, lam).reshape([m, m])?)?;
        d.set_item("damping", diag.lambda_damping.unwrap_or(st.damping_applied))?;
        d.set_item("sigma_min", diag.sigma_min.unwrap_or(st.sigma_min))?;
        d.set_item("euler_det", st.maps.det)?;
        d.set_item("wrench", PyArray1::from_slice(py, st.wrench_ext.as_slice()))?;
        if let Some(f) = extras.force {
            d.set_item("force", PyArray1::from_slice(py, f.as_slice()))?;
        }
        if let Some(f) = extras.force_error {
            d.set_item("force_error", PyArray1::from_slice(py, f.as_slice()))?;
        }
        if let Some(x) = extras.offset {
            d.set_item("offset", PyArray1::from_slice(py, x.as_slice()))?;
        }
        Ok(d)
    }

    /// The reference of the last call (`(nq,)` for a joint-space law: `q_d(t)`, before the first call
    /// `q_d(0)`; the pose `[x, y, z, qw, qx, qy, qz]` for a task-space law).
    #[getter]
    fn reference<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        Ok(convert::vector_to_py(py, self.lock()?.diagnostics().reference))
    }

    /// The tracking error of the last call (`(nq,)` for a joint-space law: `q_d - q`; the 6-D pose error
    /// for a task-space law; zeros before the first call).
    #[getter]
    fn error<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        Ok(convert::vector_to_py(py, self.lock()?.diagnostics().error))
    }

    /// The internal state as a flat array (e.g. a PID's `[integral (nq); filtered rate (nq); t_last]`;
    /// empty for a stateless law), for checkpoints: `set_state(get_state())` restores it exactly.
    fn get_state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        Ok(convert::vector_to_py(py, &self.lock()?.state()))
    }

    /// Restores a state written by `get_state` (`state`: a float array; `ShapeError` for a wrong length,
    /// an `ArmkitError` subclass for non-finite entries where the state must be finite).
    fn set_state(&self, state: &Bound<'_, PyAny>) -> PyResult<()> {
        let a = numeric_array(state, "state")?;
        let v: Vec<f64> = a.to_vec().map_err(|_| shape_err("state: not contiguous"))?;
        self.lock()?.set_state(&v).py()
    }

    /// The linearised closed loop `A_cl` about the equilibrium `(q, qd = 0)` at time `t` on `robot`
    /// (`None`: the robot the controller was built for): `(2nq, 2nq)`, or `(3nq, 3nq)` with the integral
    /// states `[q; qd; z]` of a PID. `A_cl = A + B du/dx` with `(A, B) = robot.state_space(q, 0, u)`
    /// (central differences, step 1e-6; see `closed_loop_poles`). `ArmkitError` subclass when it overflows.
    #[pyo3(signature = (q, t=0.0, robot=None))]
    fn closed_loop_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        t: Real,
        robot: Option<&Robot>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let plant = robot.map(|r| r.model_arc()).unwrap_or_else(|| self.model.clone());
        let q = convert::single(q, "q", &[plant.nq])?;
        let c = self.lock()?.box_clone();
        let ki = self.integral_gain.as_ref();
        let a = catch_panic(|| armkit::control::closed_loop_matrix(&plant, &*c, t, q.as_slice(), ki).py())?;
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
        let q = convert::single(q, "q", &[plant.nq])?;
        let c = self.lock()?.box_clone();
        let ki = self.integral_gain.clone();
        let mut poles =
            catch_panic(|| armkit::control::closed_loop_poles(&plant, &*c, t, q.as_slice(), ki.as_ref()).py())?;
        poles.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        let z: Vec<numpy::Complex64> = poles.iter().map(|&(re, im)| numpy::Complex64::new(re, im)).collect();
        Ok(PyArray1::from_vec(py, z))
    }

    fn __repr__(&self) -> String {
        format!("<armkit.control.{} of '{}' ({} coordinates)>", self.name, self.model.name, self.model.nq)
    }

    /// The law's name (e.g. `"PDGravity"`).
    #[getter]
    fn name(&self) -> &'static str {
        self.name
    }

    /// Number of coordinates it controls.
    #[getter]
    fn nq(&self) -> usize {
        self.model.nq
    }

    /// Whether the law needs a force/torque sensor (a `Simulation` without one refuses it).
    #[getter]
    fn needs_ft_sensor(&self) -> bool {
        self.needs_ft
    }

    /// Clears the internal state (integrals, filters, compliant references); `ArmkitError` while in use.
    fn reset(&self) -> PyResult<()> {
        self.lock()?.reset();
        Ok(())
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

/// Registers the controller base class on `armkit._core`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyController>()?;
    Ok(())
}
