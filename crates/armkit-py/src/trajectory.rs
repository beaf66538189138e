//! `armkit.trajectory`: joint and Cartesian trajectories as Python objects wrapping the core's shared
//! (`Arc`) trajectories, so that a controller built from one follows it inside the simulation loop.
//!
//! [`PyJointTrajectory`] and [`PyCartesianTrajectory`] are the two classes; the constructors are module
//! functions `_joint_*` / `_cartesian_*` registered by [`register`] and wrapped, with their documentation,
//! by `python/armkit/trajectory.py` (`cubic`, `quintic`, `spline`, `line`, `arc`, ...). Each object
//! remembers the public call that built it (`_set_recipe`), which `__reduce__` replays for pickling.

use std::sync::{Arc, OnceLock};

use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use armkit::math::Real;
use armkit::trajectory::{self as tr, CartesianTrajectory, JointTrajectory};

use crate::convert;
use crate::errors::{catch_panic, shape_err, IntoPyResult};

/// A joint-space trajectory: `traj(t) -> (q, qd, qdd)`, `traj.sample(ts)`, `traj.duration`.
#[pyclass(module = "armkit.trajectory", name = "JointTrajectory", frozen)]
pub struct PyJointTrajectory {
    /// The core trajectory (shared with every controller that follows it).
    pub inner: Arc<dyn armkit::trajectory::JointTrajectory>,
    /// `(function name, args, kwargs)` of the `armkit.trajectory` call that built it (for pickling).
    pub recipe: OnceLock<Py<PyAny>>,
}

/// A Cartesian trajectory of a frame: `traj(t) -> (T (4, 4), twist (6,), acc (6,))`, world axes.
#[pyclass(module = "armkit.trajectory", name = "CartesianTrajectory", frozen)]
pub struct PyCartesianTrajectory {
    /// The core trajectory (shared with every controller that follows it).
    pub inner: Arc<dyn armkit::trajectory::CartesianTrajectory>,
    /// `(function name, args, kwargs)` of the `armkit.trajectory` call that built it (for pickling).
    pub recipe: OnceLock<Py<PyAny>>,
}

impl PyJointTrajectory {
    /// Wraps a core trajectory.
    pub fn new(inner: Arc<dyn JointTrajectory>) -> Self {
        PyJointTrajectory { inner, recipe: OnceLock::new() }
    }
}

impl PyCartesianTrajectory {
    /// Wraps a core trajectory.
    pub fn new(inner: Arc<dyn CartesianTrajectory>) -> Self {
        PyCartesianTrajectory { inner, recipe: OnceLock::new() }
    }
}

type Arr<'py> = Bound<'py, PyArrayDyn<f64>>;

/// Times `ts` as a flat vector (a scalar or a 1-D array, all finite).
fn read_times(ts: &Bound<'_, PyAny>, what: &str) -> PyResult<(Vec<Real>, bool)> {
    let a = convert::f64_array(ts, what)?;
    let ndim = a.ndim();
    if ndim > 1 {
        return Err(shape_err(format!("{what}: expected a scalar or shape (n,), got {:?}", a.shape())));
    }
    // SAFETY: a C-contiguous float64 array (from f64_array), read while alive.
    let x = unsafe { a.as_slice() }.map_err(|_| shape_err(format!("{what}: not contiguous")))?.to_vec();
    armkit::error::check_finite(what, &x).py()?;
    Ok((x, ndim == 0))
}

fn reduce(py: Python<'_>, recipe: &OnceLock<Py<PyAny>>, class: &str) -> PyResult<Py<PyAny>> {
    let recipe = recipe.get().ok_or_else(|| {
        PyTypeError::new_err(format!(
            "this {class} was not built by an armkit.trajectory function and cannot be pickled"
        ))
    })?;
    let rebuild = py.import("armkit.trajectory")?.getattr("_rebuild")?;
    Ok(PyTuple::new(py, [rebuild.unbind(), recipe.clone_ref(py)])?.into_any().unbind())
}

#[pymethods]
impl PyJointTrajectory {
    /// `traj(t) -> (q, qd, qdd)`: each `(dof,)` (rad or m, /s, /s^2) at time `t` (s); held at the start
    /// before 0 and at the end after `duration` (zero velocity and acceleration). An array of times gives
    /// `(len(ts), dof)` arrays, as `sample`.
    fn __call__<'py>(&self, py: Python<'py>, t: &Bound<'py, PyAny>) -> PyResult<(Arr<'py>, Arr<'py>, Arr<'py>)> {
        let (ts, scalar) = read_times(t, "t")?;
        self.eval_many(py, &ts, scalar)
    }

    /// `traj.sample(ts) -> (q, qd, qdd)`: each `(len(ts), dof)`, evaluated at the times `ts` (s, shape
    /// `(n,)`, any order).
    fn sample<'py>(&self, py: Python<'py>, ts: &Bound<'py, PyAny>) -> PyResult<(Arr<'py>, Arr<'py>, Arr<'py>)> {
        let (ts, _) = read_times(ts, "ts")?;
        self.eval_many(py, &ts, false)
    }

    /// The time (s) at which the motion ends.
    #[getter]
    fn duration(&self) -> Real {
        self.inner.duration()
    }

    /// Number of coordinates.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    fn __repr__(&self) -> String {
        format!("JointTrajectory(dof={}, duration={})", self.inner.dof(), self.inner.duration())
    }

    /// Records the call that built it (used by `armkit.trajectory`; set once).
    fn _set_recipe(&self, recipe: Py<PyAny>) {
        let _ = self.recipe.set(recipe);
    }

    fn __reduce__(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        reduce(py, &self.recipe, "JointTrajectory")
    }
}

impl PyJointTrajectory {
    fn eval_many<'py>(&self, py: Python<'py>, ts: &[Real], scalar: bool) -> PyResult<(Arr<'py>, Arr<'py>, Arr<'py>)> {
        let n = self.inner.dof();
        let lead = (!scalar).then_some(ts.len());
        let (q, qd, qdd) =
            (convert::output(py, lead, &[n]), convert::output(py, lead, &[n]), convert::output(py, lead, &[n]));
        catch_panic(|| {
            // SAFETY: fresh arrays, not yet visible to Python.
            let (a, b, c) =
                unsafe { (convert::output_slice(&q), convert::output_slice(&qd), convert::output_slice(&qdd)) };
            for (i, t) in ts.iter().enumerate() {
                let r = i * n..(i + 1) * n;
                self.inner.eval(*t, &mut a[r.clone()], &mut b[r.clone()], &mut c[r]);
            }
            Ok(())
        })?;
        Ok((q, qd, qdd))
    }
}

#[pymethods]
impl PyCartesianTrajectory {
    /// `traj(t) -> (T, twist, acc)`: the pose `world_from_target` `(4, 4)`, the twist `[v; w]` `(6,)` and
    /// its derivative `[a; alpha]` `(6,)`, world axes (`v` = velocity of the frame's origin), at time `t`
    /// (s); held before 0 and after `duration`. An array of times gives `(n, 4, 4)`, `(n, 6)`, `(n, 6)`.
    fn __call__<'py>(&self, py: Python<'py>, t: &Bound<'py, PyAny>) -> PyResult<(Arr<'py>, Arr<'py>, Arr<'py>)> {
        let (ts, scalar) = read_times(t, "t")?;
        self.eval_many(py, &ts, scalar)
    }

    /// `traj.sample(ts) -> (T, twist, acc)`: `(n, 4, 4)`, `(n, 6)`, `(n, 6)` at the times `ts` (s, `(n,)`).
    fn sample<'py>(&self, py: Python<'py>, ts: &Bound<'py, PyAny>) -> PyResult<(Arr<'py>, Arr<'py>, Arr<'py>)> {
        let (ts, _) = read_times(ts, "ts")?;
        self.eval_many(py, &ts, false)
    }

    /// The time (s) at which the motion ends.
    #[getter]
    fn duration(&self) -> Real {
        self.inner.duration()
    }

    fn __repr__(&self) -> String {
        format!("CartesianTrajectory(duration={})", self.inner.duration())
    }

    /// Records the call that built it (used by `armkit.trajectory`; set once).
    fn _set_recipe(&self, recipe: Py<PyAny>) {
        let _ = self.recipe.set(recipe);
    }

    fn __reduce__(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        reduce(py, &self.recipe, "CartesianTrajectory")
    }
}

impl PyCartesianTrajectory {
    fn eval_many<'py>(&self, py: Python<'py>, ts: &[Real], scalar: bool) -> PyResult<(Arr<'py>, Arr<'py>, Arr<'py>)> {
        let lead = (!scalar).then_some(ts.len());
        let (pose, twist, acc) =
            (convert::output(py, lead, &[4, 4]), convert::output(py, lead, &[6]), convert::output(py, lead, &[6]));
        catch_panic(|| {
            // SAFETY: fresh arrays, not yet visible to Python.
            let (p, v, a) =
                unsafe { (convert::output_slice(&pose), convert::output_slice(&twist), convert::output_slice(&acc)) };
            for (i, t) in ts.iter().enumerate() {
                let s = self.inner.eval(*t);
                convert::write_se3(&s.pose, &mut p[16 * i..16 * (i + 1)]);
                v[6 * i..6 * (i + 1)].copy_from_slice(s.twist.as_slice());
                a[6 * i..6 * (i + 1)].copy_from_slice(s.acc.as_slice());
            }
            Ok(())
        })?;
        Ok((pose, twist, acc))
    }
}

// ---------------------------------------------------------------------------------------------------------
// Input readers
// ---------------------------------------------------------------------------------------------------------

/// A 1-D vector (a scalar gives one entry), finite.
fn vector(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<Real>> {
    let v = limits(obj, what)?;
    armkit::error::check_finite(what, &v).py()?;
    Ok(v)
}

/// A limit: a scalar or a 1-D vector; `+inf` allowed (no limit), NaN rejected.
fn limits(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<Real>> {
    let a = convert::f64_array(obj, what)?;
    if a.ndim() > 1 {
        return Err(shape_err(format!("{what}: expected a scalar or shape (n,), got {:?}", a.shape())));
    }
    // SAFETY: a C-contiguous float64 array, read while alive.
    let x = unsafe { a.as_slice() }.map_err(|_| shape_err(format!("{what}: not contiguous")))?.to_vec();
    if let Some(k) = x.iter().position(|v| v.is_nan()) {
        return Err(shape_err(format!("{what} contains NaN at index {k}")));
    }
    Ok(x)
}

fn opt_limits(obj: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Vec<Real>> {
    match obj {
        Some(o) if !o.is_none() => limits(o, what),
        _ => Ok(Vec::new()),
    }
}

fn opt_vector(obj: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Option<Vec<Real>>> {
    match obj {
        Some(o) if !o.is_none() => Ok(Some(vector(o, what)?)),
        _ => Ok(None),
    }
}

/// A 2-D array `(rows, cols)` as row-major data, finite.
#[allow(dead_code)]
fn matrix(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<(Vec<Real>, usize, usize)> {
    let a = convert::f64_array(obj, what)?;
    let shape = a.shape().to_vec();
    let (r, c) = match shape.as_slice() {
        [r, c] => (*r, *c),
        [r] => (*r, 1),
        _ => return Err(shape_err(format!("{what}: expected shape (n, dof), got {shape:?}"))),
    };
    // SAFETY: a C-contiguous float64 array, read while alive.
    let x = unsafe { a.as_slice() }.map_err(|_| shape_err(format!("{what}: not contiguous")))?.to_vec();
    armkit::error::check_finite(what, &x).py()?;
    Ok((x, r, c))
}

fn joint(py: Python<'_>, t: impl JointTrajectory + 'static) -> PyResult<Py<PyJointTrajectory>> {
    Py::new(py, PyJointTrajectory::new(Arc::new(t)))
}

// ---------------------------------------------------------------------------------------------------------
// Joint constructors
// ---------------------------------------------------------------------------------------------------------

/// Rest-to-rest synchronised motion along a named time law (see `armkit.trajectory`).
#[pyfunction]
#[pyo3(signature = (q0, q1, profile, duration=None, v_max=None, a_max=None, j_max=None))]
#[allow(clippy::too_many_arguments)]
fn _joint_profile(
    py: Python<'_>,
    q0: &Bound<'_, PyAny>,
    q1: &Bound<'_, PyAny>,
    profile: &str,
    duration: Option<Real>,
    v_max: Option<&Bound<'_, PyAny>>,
    a_max: Option<&Bound<'_, PyAny>>,
    j_max: Option<&Bound<'_, PyAny>>,
) -> PyResult<Py<PyJointTrajectory>> {
    let (q0, q1) = (vector(q0, "q0")?, vector(q1, "q1")?);
    let (v, a, j) = (opt_limits(v_max, "v_max")?, opt_limits(a_max, "a_max")?, opt_limits(j_max, "j_max")?);
    let t = catch_panic(|| tr::PointToPoint::with_profile(&q0, &q1, profile, duration, &v, &a, &j).py())?;
    joint(py, t)
}

/// A cubic (degree 3) or quintic (degree 5) per coordinate with boundary velocities (and accelerations).
#[pyfunction]
#[pyo3(signature = (q0, q1, duration, degree, qd0=None, qd1=None, qdd0=None, qdd1=None))]
#[allow(clippy::too_many_arguments)]
fn _joint_polynomial(
    py: Python<'_>,
    q0: &Bound<'_, PyAny>,
    q1: &Bound<'_, PyAny>,
    duration: Real,
    degree: u32,
    qd0: Option<&Bound<'_, PyAny>>,
    qd1: Option<&Bound<'_, PyAny>>,
    qdd0: Option<&Bound<'_, PyAny>>,
    qdd1: Option<&Bound<'_, PyAny>>,
) -> PyResult<Py<PyJointTrajectory>> {
    let (q0, q1) = (vector(q0, "q0")?, vector(q1, "q1")?);
    let (v0, v1) = (opt_vector(qd0, "qd0")?, opt_vector(qd1, "qd1")?);
    let (a0, a1) = (opt_vector(qdd0, "qdd0")?, opt_vector(qdd1, "qdd1")?);
    let t = catch_panic(|| match degree {
        3 => tr::cubic_boundary(&q0, &q1, duration, v0.as_deref(), v1.as_deref()).py(),
        5 => tr::quintic_boundary(&q0, &q1, duration, (v0.as_deref(), v1.as_deref()), (a0.as_deref(), a1.as_deref()))
            .py(),
        d => Err(crate::errors::value_err(format!("degree must be 3 or 5, got {d}"))),
    })?;
    joint(py, t)
}

/// Registers the trajectory classes and constructors on `armkit._core`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyJointTrajectory>()?;
    m.add_class::<PyCartesianTrajectory>()?;
    m.add_function(wrap_pyfunction!(_joint_profile, m)?)?;
    m.add_function(wrap_pyfunction!(_joint_polynomial, m)?)?;
    Ok(())
}
