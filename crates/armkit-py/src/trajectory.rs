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
pub(crate) fn vector(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<Real>> {
    let v = limits(obj, what)?;
    armkit::error::check_finite(what, &v).py()?;
    Ok(v)
}

/// A limit: a scalar or a 1-D vector; `+inf` allowed (no limit), NaN rejected.
pub(crate) fn limits(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<Real>> {
    let a = convert::f64_array(obj, what)?;
    if a.ndim() > 1 {
        return Err(shape_err(format!("{what}: expected a scalar or shape (n,), got {:?}", a.shape())));
    }
    // SAFETY: a C-contiguous float64 array, read while alive.
    let x = unsafe { a.as_slice() }.map_err(|_| shape_err(format!("{what}: not contiguous")))?.to_vec();
    if let Some(k) = x.iter().position(|v| v.is_nan()) {
        return Err(crate::errors::non_finite_err(format!("{what} contains NaN at index {k}")));
    }
    Ok(x)
}

fn opt_limits(obj: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Vec<Real>> {
    match obj {
        Some(o) if !o.is_none() => limits(o, what),
        _ => Ok(Vec::new()),
    }
}

pub(crate) fn opt_vector(obj: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Option<Vec<Real>>> {
    match obj {
        Some(o) if !o.is_none() => Ok(Some(vector(o, what)?)),
        _ => Ok(None),
    }
}

/// A 2-D array `(rows, cols)` as row-major data, finite.
pub(crate) fn matrix(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<(Vec<Real>, usize, usize)> {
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

/// A cubic or quintic spline through via points (see `armkit.trajectory.spline`).
#[pyfunction]
#[pyo3(signature = (times, waypoints, kind, qd0=None, qd1=None, velocities=None))]
fn _joint_spline(
    py: Python<'_>,
    times: &Bound<'_, PyAny>,
    waypoints: &Bound<'_, PyAny>,
    kind: &str,
    qd0: Option<&Bound<'_, PyAny>>,
    qd1: Option<&Bound<'_, PyAny>>,
    velocities: Option<&Bound<'_, PyAny>>,
) -> PyResult<Py<PyJointTrajectory>> {
    let times = vector(times, "times")?;
    let (w, rows, _) = matrix(waypoints, "waypoints")?;
    if rows != times.len() {
        return Err(shape_err(format!("waypoints: expected {} rows (one per time), got {rows}", times.len())));
    }
    let (v0, v1) = (opt_vector(qd0, "qd0")?.unwrap_or_default(), opt_vector(qd1, "qd1")?.unwrap_or_default());
    let kind = match kind {
        "natural" => tr::SplineKind::Natural,
        "clamped" => tr::SplineKind::Clamped { qd0: v0, qd1: v1 },
        "heuristic" | "via_velocities" => match velocities {
            Some(v) if !v.is_none() => tr::SplineKind::Velocities(matrix(v, "velocities")?.0),
            _ => tr::SplineKind::Heuristic { qd0: v0, qd1: v1 },
        },
        "hermite" => match velocities {
            Some(v) if !v.is_none() => tr::SplineKind::Velocities(matrix(v, "velocities")?.0),
            _ => return Err(crate::errors::value_err("kind 'hermite' needs velocities")),
        },
        "quintic" => tr::SplineKind::Quintic { qd0: v0, qd1: v1 },
        other => {
            return Err(crate::errors::value_err(format!(
                "unknown spline kind '{other}' (known: natural, clamped, heuristic, hermite, quintic)"
            )))
        }
    };
    let t = catch_panic(|| tr::spline(&times, &w, &kind).py())?;
    joint(py, t)
}

/// Linear segments with parabolic blends through via points (see `armkit.trajectory.lspb_via`).
#[pyfunction]
fn _joint_lspb_via(
    py: Python<'_>,
    times: &Bound<'_, PyAny>,
    waypoints: &Bound<'_, PyAny>,
    a_max: &Bound<'_, PyAny>,
) -> PyResult<Py<PyJointTrajectory>> {
    let times = vector(times, "times")?;
    let (w, rows, _) = matrix(waypoints, "waypoints")?;
    if rows != times.len() {
        return Err(shape_err(format!("waypoints: expected {} rows (one per time), got {rows}", times.len())));
    }
    let a = limits(a_max, "a_max")?;
    let t = catch_panic(|| tr::lspb_via(&times, &w, &a).py())?;
    joint(py, t)
}

// ---------------------------------------------------------------------------------------------------------
// Cartesian constructors
// ---------------------------------------------------------------------------------------------------------

fn pose(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<armkit::spatial::Se3> {
    let b = convert::batch(obj, what, &[4, 4])?;
    if b.batched {
        return Err(shape_err(format!("{what}: expected shape (4, 4)")));
    }
    convert::read_se3(b.as_slice()).map_err(|e| crate::errors::value_err(format!("{what}: {e}")))
}

fn point(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<armkit::math::Vec3> {
    let v = vector(obj, what)?;
    if v.len() != 3 {
        return Err(shape_err(format!("{what}: expected shape (3,), got ({},)", v.len())));
    }
    Ok(armkit::math::Vec3::new(v[0], v[1], v[2]))
}

fn scalar_limit(obj: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Real> {
    match obj {
        Some(o) if !o.is_none() => {
            let v: Real = o.extract().map_err(|_| shape_err(format!("{what}: expected a number")))?;
            if v.is_nan() || v <= 0.0 {
                return Err(crate::errors::value_err(format!("invalid {what}: limits must be > 0, got {v}")));
            }
            Ok(v)
        }
        _ => Ok(Real::INFINITY),
    }
}

fn cartesian_limits(
    v_max: Option<&Bound<'_, PyAny>>,
    a_max: Option<&Bound<'_, PyAny>>,
    j_max: Option<&Bound<'_, PyAny>>,
    w_max: Option<&Bound<'_, PyAny>>,
    dw_max: Option<&Bound<'_, PyAny>>,
) -> PyResult<tr::CartesianLimits> {
    Ok(tr::CartesianLimits {
        v_max: scalar_limit(v_max, "v_max")?,
        a_max: scalar_limit(a_max, "a_max")?,
        j_max: scalar_limit(j_max, "j_max")?,
        w_max: scalar_limit(w_max, "w_max")?,
        dw_max: scalar_limit(dw_max, "dw_max")?,
    })
}

fn cartesian(py: Python<'_>, t: tr::PathTrajectory) -> PyResult<Py<PyCartesianTrajectory>> {
    Py::new(py, PyCartesianTrajectory::new(Arc::new(t)))
}

/// A straight line with the orientation on the geodesic (see `armkit.trajectory.line`).
#[pyfunction]
#[pyo3(signature = (t0, t1, duration=None, profile="quintic", v_max=None, a_max=None, j_max=None, w_max=None, dw_max=None))]
#[allow(clippy::too_many_arguments)]
fn _cartesian_line(
    py: Python<'_>,
    t0: &Bound<'_, PyAny>,
    t1: &Bound<'_, PyAny>,
    duration: Option<Real>,
    profile: &str,
    v_max: Option<&Bound<'_, PyAny>>,
    a_max: Option<&Bound<'_, PyAny>>,
    j_max: Option<&Bound<'_, PyAny>>,
    w_max: Option<&Bound<'_, PyAny>>,
    dw_max: Option<&Bound<'_, PyAny>>,
) -> PyResult<Py<PyCartesianTrajectory>> {
    let (a, b) = (pose(t0, "T0")?, pose(t1, "T1")?);
    let lim = cartesian_limits(v_max, a_max, j_max, w_max, dw_max)?;
    let t = catch_panic(|| tr::PathTrajectory::line(&a, &b, profile, duration, &lim).py())?;
    cartesian(py, t)
}

/// A circular arc (about a centre, or through a via point) with the orientation on the geodesic.
#[pyfunction]
#[pyo3(signature = (t0, t1, duration=None, centre=None, via=None, axis=None, profile="quintic", v_max=None, a_max=None, j_max=None, w_max=None, dw_max=None))]
#[allow(clippy::too_many_arguments)]
fn _cartesian_arc(
    py: Python<'_>,
    t0: &Bound<'_, PyAny>,
    t1: &Bound<'_, PyAny>,
    duration: Option<Real>,
    centre: Option<&Bound<'_, PyAny>>,
    via: Option<&Bound<'_, PyAny>>,
    axis: Option<&Bound<'_, PyAny>>,
    profile: &str,
    v_max: Option<&Bound<'_, PyAny>>,
    a_max: Option<&Bound<'_, PyAny>>,
    j_max: Option<&Bound<'_, PyAny>>,
    w_max: Option<&Bound<'_, PyAny>>,
    dw_max: Option<&Bound<'_, PyAny>>,
) -> PyResult<Py<PyCartesianTrajectory>> {
    let (a, b) = (pose(t0, "T0")?, pose(t1, "T1")?);
    let lim = cartesian_limits(v_max, a_max, j_max, w_max, dw_max)?;
    let (centre, via, axis) =
        (centre.filter(|x| !x.is_none()), via.filter(|x| !x.is_none()), axis.filter(|x| !x.is_none()));
    let t = match (centre, via) {
        (Some(c), None) => {
            let c = point(c, "centre")?;
            let axis = axis.map(|x| point(x, "axis")).transpose()?;
            catch_panic(|| tr::PathTrajectory::arc_about(&a, &b, c, axis, profile, duration, &lim).py())?
        }
        (None, Some(v)) => {
            if axis.is_some() {
                return Err(crate::errors::value_err("arc: axis goes with centre, not with via"));
            }
            let v = point(v, "via")?;
            catch_panic(|| tr::PathTrajectory::arc_through(&a, v, &b, profile, duration, &lim).py())?
        }
        _ => return Err(crate::errors::value_err("arc: give exactly one of centre and via")),
    };
    cartesian(py, t)
}

/// Straight-line segments through via poses (see `armkit.trajectory.via_poses`).
#[pyfunction]
#[pyo3(signature = (poses, times=None, profile="quintic", v_max=None, a_max=None, j_max=None, w_max=None, dw_max=None))]
#[allow(clippy::too_many_arguments)]
fn _cartesian_via_poses(
    py: Python<'_>,
    poses: &Bound<'_, PyAny>,
    times: Option<&Bound<'_, PyAny>>,
    profile: &str,
    v_max: Option<&Bound<'_, PyAny>>,
    a_max: Option<&Bound<'_, PyAny>>,
    j_max: Option<&Bound<'_, PyAny>>,
    w_max: Option<&Bound<'_, PyAny>>,
    dw_max: Option<&Bound<'_, PyAny>>,
) -> PyResult<Py<PyCartesianTrajectory>> {
    let b = convert::batch(poses, "poses", &[4, 4])?;
    if !b.batched {
        return Err(shape_err("poses: expected shape (n, 4, 4)"));
    }
    let ps = (0..b.n)
        .map(|i| convert::read_se3(b.item(i)).map_err(|e| crate::errors::value_err(format!("poses[{i}]: {e}"))))
        .collect::<PyResult<Vec<_>>>()?;
    let ts = opt_vector(times, "times")?;
    let lim = cartesian_limits(v_max, a_max, j_max, w_max, dw_max)?;
    let t = catch_panic(|| tr::PathTrajectory::via_poses(&ps, ts.as_deref(), profile, &lim).py())?;
    cartesian(py, t)
}

/// Registers the trajectory classes and constructors on `armkit._core`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyJointTrajectory>()?;
    m.add_class::<PyCartesianTrajectory>()?;
    m.add_function(wrap_pyfunction!(_joint_profile, m)?)?;
    m.add_function(wrap_pyfunction!(_joint_polynomial, m)?)?;
    m.add_function(wrap_pyfunction!(_joint_spline, m)?)?;
    m.add_function(wrap_pyfunction!(_joint_lspb_via, m)?)?;
    m.add_function(wrap_pyfunction!(_cartesian_line, m)?)?;
    m.add_function(wrap_pyfunction!(_cartesian_arc, m)?)?;
    m.add_function(wrap_pyfunction!(_cartesian_via_poses, m)?)?;
    Ok(())
}
