//! `armkit.trajectory.state_to_state` (time-optimal jerk-limited motion between arbitrary states) and
//! `armkit.trajectory.retime` (time-optimal path parameterisation): constructors returning the
//! `JointTrajectory` class of [`crate::trajectory`], wrapped with their documentation by
//! `python/armkit/trajectory.py`.

use std::sync::Arc;

use pyo3::prelude::*;

use armkit::data::Data;
use armkit::math::Real;
use armkit::trajectory::retime::{retime, RetimeLimits};
use armkit::trajectory::state_to_state::{JerkLimits, State, StateToState, Synchronize};
use armkit::trajectory::waypoints::{WaypointMode, Waypoints};

use crate::errors::{catch_panic, shape_err, value_err, IntoPyResult};
use crate::robot::Robot;
use crate::trajectory::{limits, opt_vector, vector, PyJointTrajectory};

/// `x` broadcast to `n` entries (a scalar or `(n,)`).
fn broadcast(x: Vec<Real>, n: usize, what: &str) -> PyResult<Vec<Real>> {
    match x.len() {
        1 => Ok(vec![x[0]; n]),
        m if m == n => Ok(x),
        m => Err(shape_err(format!("{what}: expected a scalar or shape ({n},), got ({m},)"))),
    }
}

fn opt_state(obj: Option<&Bound<'_, PyAny>>, n: usize, what: &str) -> PyResult<Vec<Real>> {
    match opt_vector(obj, what)? {
        Some(v) => broadcast(v, n, what),
        None => Ok(vec![0.0; n]),
    }
}

/// Per-coordinate jerk limits from `v_max`, `a_max`, `j_max` (each a scalar or `(n,)`).
pub(crate) fn jerk_limits(
    v_max: &Bound<'_, PyAny>,
    a_max: &Bound<'_, PyAny>,
    j_max: &Bound<'_, PyAny>,
    n: usize,
) -> PyResult<Vec<JerkLimits>> {
    let v = broadcast(limits(v_max, "v_max")?, n, "v_max")?;
    let a = broadcast(limits(a_max, "a_max")?, n, "a_max")?;
    let j = broadcast(limits(j_max, "j_max")?, n, "j_max")?;
    Ok((0..n).map(|i| JerkLimits { v_max: v[i], a_max: a[i], j_max: j[i] }).collect())
}

/// The start and target states `(q0, qd0, qdd0)`, `(q1, qd1, qdd1)` of `dof` coordinates (velocities and
/// accelerations default to 0, scalars broadcast).
fn boundary(
    q0: &Bound<'_, PyAny>,
    q1: &Bound<'_, PyAny>,
    [qd0, qdd0, qd1, qdd1]: [Option<&Bound<'_, PyAny>>; 4],
) -> PyResult<(Vec<State>, Vec<State>)> {
    let p0 = vector(q0, "q0")?;
    let n = p0.len();
    let p1 = vector(q1, "q1")?;
    if p1.len() != n {
        return Err(shape_err(format!("q1: expected shape ({n},), got ({},)", p1.len())));
    }
    let (v0, a0) = (opt_state(qd0, n, "qd0")?, opt_state(qdd0, n, "qdd0")?);
    let (v1, a1) = (opt_state(qd1, n, "qd1")?, opt_state(qdd1, n, "qdd1")?);
    let start = (0..n).map(|i| State { p: p0[i], v: v0[i], a: a0[i] }).collect();
    let target = (0..n).map(|i| State { p: p1[i], v: v1[i], a: a1[i] }).collect();
    Ok((start, target))
}

/// Time-optimal jerk-limited motion from `(q0, qd0, qdd0)` to `(q1, qd1, qdd1)` (see
/// `armkit.trajectory.state_to_state`).
#[pyfunction]
#[pyo3(signature = (q0, q1, qd0=None, qdd0=None, qd1=None, qdd1=None, *, v_max, a_max, j_max, synchronize="time", duration=None))]
#[allow(clippy::too_many_arguments)]
pub fn _state_to_state(
    py: Python<'_>,
    q0: &Bound<'_, PyAny>,
    q1: &Bound<'_, PyAny>,
    qd0: Option<&Bound<'_, PyAny>>,
    qdd0: Option<&Bound<'_, PyAny>>,
    qd1: Option<&Bound<'_, PyAny>>,
    qdd1: Option<&Bound<'_, PyAny>>,
    v_max: &Bound<'_, PyAny>,
    a_max: &Bound<'_, PyAny>,
    j_max: &Bound<'_, PyAny>,
    synchronize: &str,
    duration: Option<Real>,
) -> PyResult<Py<PyJointTrajectory>> {
    let (start, target) = boundary(q0, q1, [qd0, qdd0, qd1, qdd1])?;
    let lim = jerk_limits(v_max, a_max, j_max, start.len())?;
    let sync = match synchronize {
        "time" => Synchronize::Time,
        "phase" => Synchronize::Phase,
        "none" => Synchronize::None,
        other => return Err(value_err(format!("unknown synchronize '{other}' (known: time, phase, none)"))),
    };
    if let Some(d) = duration {
        if !d.is_finite() {
            return Err(crate::errors::to_py(armkit::Error::NonFinite { what: "duration".into(), index: 0 }));
        }
    }
    let t = py.detach(|| catch_panic(|| StateToState::new(&start, &target, &lim, sync, duration).py()))?;
    Py::new(py, PyJointTrajectory::new(Arc::new(t)))
}

/// Jerk-limited motion from `q0` through the rows of `via` to `q1`, stopping at each or passing through
/// (see `armkit.trajectory.state_to_state`).
#[pyfunction]
#[pyo3(signature = (q0, via, q1, qd0=None, qdd0=None, qd1=None, qdd1=None, *, v_max, a_max, j_max, pass_through=false))]
#[allow(clippy::too_many_arguments)]
pub fn _state_to_state_via(
    py: Python<'_>,
    q0: &Bound<'_, PyAny>,
    via: &Bound<'_, PyAny>,
    q1: &Bound<'_, PyAny>,
    qd0: Option<&Bound<'_, PyAny>>,
    qdd0: Option<&Bound<'_, PyAny>>,
    qd1: Option<&Bound<'_, PyAny>>,
    qdd1: Option<&Bound<'_, PyAny>>,
    v_max: &Bound<'_, PyAny>,
    a_max: &Bound<'_, PyAny>,
    j_max: &Bound<'_, PyAny>,
    pass_through: bool,
) -> PyResult<Py<PyJointTrajectory>> {
    let (start, target) = boundary(q0, q1, [qd0, qdd0, qd1, qdd1])?;
    let n = start.len();
    let lim = jerk_limits(v_max, a_max, j_max, n)?;
    let (rows, r, c) = crate::trajectory::matrix(via, "via")?;
    // a 1-D `via` of `dof` numbers is one waypoint
    let (r, c) = if c == 1 && n > 1 && r == n { (1, n) } else { (r, c) };
    if c != n && r > 0 {
        return Err(shape_err(format!("via: expected shape (m, {n}), got ({r}, {c})")));
    }
    let mut points: Vec<Real> = start.iter().map(|x| x.p).collect();
    points.extend_from_slice(&rows);
    points.extend(target.iter().map(|x| x.p));
    let field = |s: &[State], f: fn(&State) -> Real| s.iter().map(f).collect::<Vec<Real>>();
    let (v0, a0) = (field(&start, |x| x.v), field(&start, |x| x.a));
    let (v1, a1) = (field(&target, |x| x.v), field(&target, |x| x.a));
    let mode = if pass_through { WaypointMode::PassThrough } else { WaypointMode::Stop };
    let t = py.detach(|| catch_panic(|| Waypoints::new(&points, n, &v0, &a0, &v1, &a1, &lim, mode).py()))?;
    Py::new(py, PyJointTrajectory::new(Arc::new(t)))
}

fn opt_limit(obj: Option<&Bound<'_, PyAny>>, n: usize, what: &str) -> PyResult<Vec<Real>> {
    match obj {
        Some(o) if !o.is_none() => broadcast(limits(o, what)?, n, what),
        _ => Ok(Vec::new()),
    }
}

/// The time-optimal retiming of a joint path under velocity, acceleration and torque limits (see
/// `armkit.trajectory.retime`).
#[pyfunction]
#[pyo3(signature = (path, robot=None, v_max=None, a_max=None, tau_max=None, grid=None))]
pub fn _retime(
    py: Python<'_>,
    path: &Bound<'_, PyJointTrajectory>,
    robot: Option<PyRef<'_, Robot>>,
    v_max: Option<&Bound<'_, PyAny>>,
    a_max: Option<&Bound<'_, PyAny>>,
    tau_max: Option<&Bound<'_, PyAny>>,
    grid: Option<usize>,
) -> PyResult<Py<PyJointTrajectory>> {
    let inner = path.get().inner.clone();
    let n = inner.dof();
    let lim = RetimeLimits {
        v_max: opt_limit(v_max, n, "v_max")?,
        a_max: opt_limit(a_max, n, "a_max")?,
        tau_max: opt_limit(tau_max, n, "tau_max")?,
    };
    let model = robot.map(|r| r.model_arc());
    let grid = grid.unwrap_or(100);
    let t = py.detach(|| {
        catch_panic(|| {
            let mut data = model.as_ref().map(|m| Data::new(m));
            let md = match (&model, data.as_mut()) {
                (Some(m), Some(d)) => Some((&**m, d)),
                _ => None,
            };
            retime(inner, md, &lim, grid).py()
        })
    })?;
    Py::new(py, PyJointTrajectory::new(Arc::new(t)))
}

/// Registers the constructors in `armkit._core`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_state_to_state, m)?)?;
    m.add_function(wrap_pyfunction!(_retime, m)?)?;
    m.add_function(wrap_pyfunction!(_state_to_state_via, m)?)?;
    Ok(())
}
