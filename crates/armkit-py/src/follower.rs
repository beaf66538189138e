//! `armkit.control.TargetFollower` (issue 19, online trajectory generation): the core's
//! [`armkit::trajectory::TargetFollower`] around a copy of a joint-space law, as a typed controller class.
//! `set_target` writes the follower's lock-free mailbox: it works while a simulation runs the follower with
//! the GIL released, from any thread, and never waits on the controller's lock.

use std::sync::Arc;

use pyo3::prelude::*;
use pyo3::types::PyAny;

use armkit::math::Real;
use armkit::trajectory::{ScheduledTarget, TargetFollower, TargetMailbox};

use crate::control::{Law, PyController};
use crate::convert;
use crate::errors::{catch_panic, shape_err, IntoPyResult};
use crate::robot::Robot;
use crate::trajectory::vector;
use crate::trajgen::jerk_limits;

/// A reference source around a joint-space law: each step the inner law follows the sample
/// `(q_d, qd_d, qdd_d)` of a time-optimal jerk-limited motion (`state_to_state`) towards the latest
/// target, re-planned from the current *reference* state whenever the target changes, so the reference
/// keeps `|qd_d| <= v_max`, `|qdd_d| <= a_max`, `|jerk| <= j_max` through every change.
///
/// Parameters: `robot` (the believed model), `inner` (a joint-space controller, e.g. `PDGravity` or
/// `ComputedTorque`; a copy of it is driven, its own reference replaced), `v_max`, `a_max`, `j_max`
/// (scalars or `(nq,)`, > 0; `j_max` finite), `q0` (`(nq,)`, the configuration held before the first
/// target; default: the first measured `q`), `schedule` (a list of `(t, q)` or `(t, q, qd)`: targets that
/// apply from time `t`, s). `set_target(q, qd=None)` posts a new target from any thread, also while
/// `Simulation.run` is going. `reference` in the log is `[q_d, qd_d, qdd_d]` `(3 nq,)`; `error` is
/// `q_d - q`. After a plan ends the reference moves on with the target velocity (a target at rest is held).
#[pyclass(extends = PyController, module = "armkit.control", name = "TargetFollower", subclass, frozen)]
pub struct PyTargetFollower {
    /// The mailbox shared with the core follower (and with copies run in a batch).
    mailbox: Arc<TargetMailbox>,
}

/// A schedule `[(t, q), (t, q, qd), ...]`.
fn schedule_arg(obj: Option<&Bound<'_, PyAny>>, n: usize) -> PyResult<Vec<ScheduledTarget>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(Vec::new()) };
    let mut out = Vec::new();
    for item in obj.try_iter()? {
        let item = item?;
        let parts: Vec<Bound<'_, PyAny>> = item.try_iter()?.collect::<PyResult<_>>()?;
        if !(parts.len() == 2 || parts.len() == 3) {
            return Err(shape_err(format!("schedule: each entry is (t, q) or (t, q, qd), got {} items", parts.len())));
        }
        let t = crate::control::number(&parts[0], "schedule t")?;
        let q = convert::single_vec(&parts[1], "schedule q", &[n])?;
        let qd = match parts.get(2) {
            Some(v) if !v.is_none() => convert::single_vec(v, "schedule qd", &[n])?,
            _ => vec![0.0; n],
        };
        out.push(ScheduledTarget { t, q, qd });
    }
    Ok(out)
}

#[pymethods]
impl PyTargetFollower {
    #[new]
    #[pyo3(signature = (robot, inner, v_max, a_max, j_max, q0=None, schedule=None))]
    #[allow(clippy::too_many_arguments)]
    fn new<'py>(
        robot: &Bound<'py, Robot>,
        inner: &Bound<'py, PyController>,
        v_max: &Bound<'py, PyAny>,
        a_max: &Bound<'py, PyAny>,
        j_max: &Bound<'py, PyAny>,
        q0: Option<&Bound<'py, PyAny>>,
        schedule: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let n = robot.borrow().model_arc().nq;
        if inner.get().model.nq != n {
            return Err(shape_err(format!(
                "inner: a controller of {} coordinates, the robot has {n}",
                inner.get().model.nq
            )));
        }
        let law = inner.get().lock()?.box_clone();
        let lim = jerk_limits(v_max, a_max, j_max, n)?;
        let start = match q0.filter(|o| !o.is_none()) {
            Some(o) => Some(convert::single_vec(o, "q0", &[n])?),
            None => None,
        };
        let sched = schedule_arg(schedule, n)?;
        let follower = catch_panic(|| TargetFollower::new(law, lim, sched, start).py())?;
        let mailbox = follower.mailbox().clone();
        let kwargs = [
            ("inner", Some(inner.as_any())),
            ("v_max", Some(v_max)),
            ("a_max", Some(a_max)),
            ("j_max", Some(j_max)),
            ("q0", q0),
            ("schedule", schedule),
        ];
        let base = PyController::build(robot, Law::Joint(Box::new(follower)), &kwargs)?;
        Ok(PyClassInitializer::from(base).add_subclass(PyTargetFollower { mailbox }))
    }

    /// `set_target(q, qd=None)`: the new target configuration `q` `(nq,)` and velocity `qd` `(nq,)`
    /// (default 0; `|qd| <= v_max`), applied at the follower's next step (re-planned from its reference
    /// state there). Safe from any thread while a simulation runs; never waits on the controller.
    /// Raises `ShapeError`, `NonFiniteError`, or `ArmkitError` for a velocity beyond `v_max`.
    #[pyo3(signature = (q, qd=None))]
    fn set_target(&self, q: &Bound<'_, PyAny>, qd: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let n = self.mailbox.nq();
        let q = vector(q, "q")?;
        let qd = match qd.filter(|o| !o.is_none()) {
            Some(o) => vector(o, "qd")?,
            None => vec![0.0; n],
        };
        catch_panic(|| self.mailbox.post(&q, &qd).py())
    }

    /// The time (s) of the follower's last step (NaN before the first), readable while a simulation runs.
    #[getter]
    fn time(&self) -> Real {
        self.mailbox.time()
    }

    /// How many plans the follower has made (one per applied target).
    #[getter]
    fn replans(&self) -> u64 {
        self.mailbox.replans()
    }

    /// How many targets `set_target` has posted.
    #[getter]
    fn targets_posted(&self) -> u64 {
        self.mailbox.posted()
    }
}

/// Registers the class in `armkit._core`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTargetFollower>()
}
