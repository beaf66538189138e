//! The task-space and interaction controller classes of `armkit.control` (`TaskSpacePD`,
//! `OperationalSpace`, `IKComputedTorque`, `DirectForce`, `HybridForceMotion`, `Impedance`, `Admittance`):
//! one typed subclass of [`PyController`] per law, its signature in `#[pyo3(signature = ...)]`. The
//! keyword arguments every task-space law shares are read by [`TaskArgs::config`].

use std::sync::Arc;

use pyo3::prelude::*;

use armkit::control::{
    Admittance, Damping, ForceFilter, ForceMotion, IKComputedTorque, Impedance, OperationalSpace, Posture, Projector,
    TaskConfig, TaskLaw, TaskSpacePD,
};
use armkit::math::{DMat, DVec, Mat3, Mat6, Real, Vec3, Vec6};
use armkit::Model;

use crate::control::{gain_matrix, number, pose_reference, Law, PyController};
use crate::convert;
use crate::errors::{shape_err, value_err, IntoPyResult};
use crate::robot::Robot;

/// An optional finite number (`default` when absent; `TypeError` for text).
fn float_or(obj: Option<&Bound<'_, PyAny>>, what: &str, default: Real) -> PyResult<Real> {
    match obj.filter(|v| !v.is_none()) {
        Some(v) => {
            let x = number(v, what)?;
            if !x.is_finite() {
                return Err(value_err(format!("{what}: must be finite")));
            }
            Ok(x)
        }
        None => Ok(default),
    }
}

fn vec3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec3> {
    Ok(Vec3::from_column_slice(convert::single(obj, what, &[3])?.as_slice()))
}

/// The axis mask: `None` (all six), `"position"`, `"orientation"`, or six booleans/0-1 values.
fn mask(obj: Option<&Bound<'_, PyAny>>) -> PyResult<[bool; 6]> {
    let Some(v) = obj.filter(|v| !v.is_none()) else { return Ok([true; 6]) };
    if let Ok(s) = v.extract::<String>() {
        return match s.as_str() {
            "position" => Ok([true, true, true, false, false, false]),
            "orientation" => Ok([false, false, false, true, true, true]),
            "full" => Ok([true; 6]),
            _ => Err(value_err(format!("mask: '{s}': expected 'full', 'position', 'orientation' or 6 booleans"))),
        };
    }
    let m: Vec<bool> = v.extract().map_err(|_| value_err("mask: expected 6 booleans"))?;
    if m.len() != 6 {
        return Err(shape_err(format!("mask: expected 6 entries, got {}", m.len())));
    }
    Ok([m[0], m[1], m[2], m[3], m[4], m[5]])
}

/// A 6x6 task gain; position-only laws also accept 3x3 (or 3-vectors), padded with zeros.
fn task_gain(obj: &Bound<'_, PyAny>, mask: &[bool; 6], what: &str) -> PyResult<Mat6> {
    match gain_matrix(obj, 6, what) {
        Ok(g) => Ok(Mat6::from_fn(|r, c| g[(r, c)])),
        Err(e) => {
            if mask[3..].iter().all(|&b| !b) {
                if let Ok(g) = gain_matrix(obj, 3, what) {
                    let mut m = Mat6::zeros();
                    for r in 0..3 {
                        for c in 0..3 {
                            m[(r, c)] = g[(r, c)];
                        }
                    }
                    return Ok(m);
                }
            }
            Err(e)
        }
    }
}

/// An optional task gain (`default` when absent; an error naming `what` when there is no default).
fn task_gain_or(obj: Option<&Bound<'_, PyAny>>, mask: &[bool; 6], what: &str, default: Option<Mat6>) -> PyResult<Mat6> {
    match (obj.filter(|v| !v.is_none()), default) {
        (Some(v), _) => task_gain(v, mask, what),
        (None, Some(d)) => Ok(d),
        (None, None) => Err(value_err(format!("missing parameter '{what}'"))),
    }
}

/// `2 sqrt(K)` per diagonal entry (critical damping of a unit mass), the default damping.
fn critical(k: &Mat6) -> Mat6 {
    Mat6::from_diagonal(&Vec6::from_fn(|r, _| 2.0 * k[(r, r)].max(0.0).sqrt()))
}

/// The keyword arguments every task-space law shares (see `armkit.control.task`).
struct TaskArgs<'a, 'py> {
    reference: Option<&'a Bound<'py, PyAny>>,
    frame: Option<&'a Bound<'py, PyAny>>,
    orientation_error: &'a str,
    mask: Option<&'a Bound<'py, PyAny>>,
    posture: Option<&'a Bound<'py, PyAny>>,
    posture_gain: Option<&'a Bound<'py, PyAny>>,
    posture_damping: Option<&'a Bound<'py, PyAny>>,
    projector: &'a str,
    damping_max: Option<&'a Bound<'py, PyAny>>,
    damping_threshold: Option<&'a Bound<'py, PyAny>>,
    euler_tolerance: Option<&'a Bound<'py, PyAny>>,
    force_filter: Option<&'a Bound<'py, PyAny>>,
    force_bias: Option<&'a Bound<'py, PyAny>>,
    /// A motion law (takes `damping_max`, `damping_threshold`, `euler_tolerance`); else a force law
    /// (takes `force_filter`, `force_bias`).
    motion: bool,
}

impl<'a, 'py> TaskArgs<'a, 'py> {
    /// The arguments every task-space law takes, in its signature's order.
    #[allow(clippy::too_many_arguments)]
    fn new(
        reference: Option<&'a Bound<'py, PyAny>>,
        frame: Option<&'a Bound<'py, PyAny>>,
        orientation_error: &'a str,
        mask: Option<&'a Bound<'py, PyAny>>,
        posture: Option<&'a Bound<'py, PyAny>>,
        posture_gain: Option<&'a Bound<'py, PyAny>>,
        posture_damping: Option<&'a Bound<'py, PyAny>>,
        projector: &'a str,
    ) -> Self {
        TaskArgs {
            reference,
            frame,
            orientation_error,
            mask,
            posture,
            posture_gain,
            posture_damping,
            projector,
            damping_max: None,
            damping_threshold: None,
            euler_tolerance: None,
            force_filter: None,
            force_bias: None,
            motion: false,
        }
    }

    /// A motion law's singularity damping and Euler tolerance.
    fn with_damping(
        self,
        damping_max: Option<&'a Bound<'py, PyAny>>,
        damping_threshold: Option<&'a Bound<'py, PyAny>>,
        euler_tolerance: Option<&'a Bound<'py, PyAny>>,
    ) -> Self {
        TaskArgs { damping_max, damping_threshold, euler_tolerance, motion: true, ..self }
    }

    /// A force law's F/T reading filter and bias.
    fn with_force(
        self,
        force_filter: Option<&'a Bound<'py, PyAny>>,
        force_bias: Option<&'a Bound<'py, PyAny>>,
    ) -> Self {
        TaskArgs { force_filter, force_bias, motion: false, ..self }
    }

    /// The settings of the law for `robot`.
    fn config(&self, robot: &Robot) -> PyResult<TaskConfig> {
        let nq = robot.model().nq;
        let frame = robot.frame_arg(self.frame.filter(|f| !f.is_none()))?;
        let reference = self
            .reference
            .filter(|r| !r.is_none())
            .ok_or_else(|| value_err("missing parameter 'reference' (a pose (4, 4) or a Cartesian trajectory)"))?;
        let mut cfg = TaskConfig::new(frame, pose_reference(reference, "reference")?);
        cfg.orientation = self.orientation_error.parse().py()?;
        cfg.mask = mask(self.mask)?;
        cfg.damping = Damping {
            max: float_or(self.damping_max, "damping_max", Damping::default().max)?,
            threshold: float_or(self.damping_threshold, "damping_threshold", Damping::default().threshold)?,
        };
        cfg.euler_tolerance = float_or(self.euler_tolerance, "euler_tolerance", cfg.euler_tolerance)?;
        let projector: Projector = self.projector.parse().py()?;
        if let Some(p) = self.posture.filter(|p| !p.is_none()) {
            let q0 = convert::single_vec(p, "posture", &[nq])?;
            let kp = match self.posture_gain.filter(|g| !g.is_none()) {
                Some(g) => gain_matrix(g, nq, "posture_gain")?,
                None => DMat::from_diagonal_element(nq, nq, 10.0),
            };
            let kd = match self.posture_damping.filter(|g| !g.is_none()) {
                Some(g) => gain_matrix(g, nq, "posture_damping")?,
                None => DMat::from_diagonal(&DVec::from_fn(nq, |k, _| 2.0 * kp[(k, k)].max(0.0).sqrt())),
            };
            cfg.posture = Some(Posture { q0: DVec::from_vec(q0), kp, kd, projector });
        }
        let mut filter =
            ForceFilter { cutoff: float_or(self.force_filter, "force_filter", 0.0)?, ..Default::default() };
        if let Some(b) = self.force_bias.filter(|b| !b.is_none()) {
            filter.bias = Vec6::from_column_slice(convert::single(b, "force_bias", &[6])?.as_slice());
        }
        cfg.filter = filter;
        Ok(cfg)
    }

    /// The shared keyword arguments for the pickling recipe (the optional groups when the law takes them),
    /// plus `extra`.
    fn kwargs(
        &self,
        py: Python<'py>,
        extra: &[(&'static str, Option<&'a Bound<'py, PyAny>>)],
    ) -> PyResult<Recipe<'py>> {
        let mut out: Vec<(&'static str, Option<Bound<'py, PyAny>>)> = vec![
            ("reference", self.reference.cloned()),
            ("frame", self.frame.cloned()),
            ("orientation_error", Some(self.orientation_error.into_pyobject(py)?.into_any())),
            ("mask", self.mask.cloned()),
            ("posture", self.posture.cloned()),
            ("posture_gain", self.posture_gain.cloned()),
            ("posture_damping", self.posture_damping.cloned()),
            ("projector", Some(self.projector.into_pyobject(py)?.into_any())),
        ];
        if self.motion {
            out.extend([
                ("damping_max", self.damping_max.cloned()),
                ("damping_threshold", self.damping_threshold.cloned()),
                ("euler_tolerance", self.euler_tolerance.cloned()),
            ]);
        } else {
            out.extend([("force_filter", self.force_filter.cloned()), ("force_bias", self.force_bias.cloned())]);
        }
        out.extend(extra.iter().map(|(k, v)| (*k, v.cloned())));
        Ok(Recipe(out))
    }

    /// The body of the three motion laws' constructors: `kp`, `kd` (default `2 sqrt(kp)`) on these
    /// settings, the core law from `make`, and the pickling recipe.
    fn motion_law<L: TaskLaw + 'static>(
        &self,
        robot: &Bound<'py, Robot>,
        kp: &'a Bound<'py, PyAny>,
        kd: Option<&'a Bound<'py, PyAny>>,
        make: fn(Arc<Model>, TaskConfig, Mat6, Mat6) -> armkit::Result<L>,
    ) -> PyResult<PyController> {
        let cfg = self.config(&robot.borrow())?;
        let kp_m = task_gain(kp, &cfg.mask, "kp")?;
        let kd_m = task_gain_or(kd, &cfg.mask, "kd", Some(critical(&kp_m)))?;
        let law = make(robot.borrow().model_arc(), cfg, kp_m, kd_m).py()?;
        self.kwargs(robot.py(), &[("kp", Some(kp)), ("kd", kd)])?.build(robot, Law::Task(Box::new(law)))
    }
}

/// Keyword arguments owned for [`PyController::build`].
struct Recipe<'py>(Vec<(&'static str, Option<Bound<'py, PyAny>>)>);

impl<'py> Recipe<'py> {
    fn build(&self, robot: &Bound<'py, Robot>, law: Law) -> PyResult<PyController> {
        let kw: Vec<(&str, Option<&Bound<'py, PyAny>>)> = self.0.iter().map(|(k, v)| (*k, v.as_ref())).collect();
        PyController::build(robot, law, &kw)
    }
}

/// The force-law defaults: motion `kp` 400 1/s^2, `kd` critical.
fn force_motion_gains(
    kp: Option<&Bound<'_, PyAny>>,
    kd: Option<&Bound<'_, PyAny>>,
    m: &[bool; 6],
) -> PyResult<(Mat6, Mat6)> {
    let kp = task_gain_or(kp, m, "kp", Some(Mat6::identity() * 400.0))?;
    let kd = task_gain_or(kd, m, "kd", Some(critical(&kp)))?;
    Ok((kp, kd))
}

/// The force PI gains `[force_kp, force_ki, force_damping, integral_limit]` (defaults 0, 20, 300, `|f|`).
fn force_gains(
    f: &Vec3,
    force_kp: Option<&Bound<'_, PyAny>>,
    force_ki: Option<&Bound<'_, PyAny>>,
    force_damping: Option<&Bound<'_, PyAny>>,
    integral_limit: Option<&Bound<'_, PyAny>>,
) -> PyResult<[Real; 4]> {
    Ok([
        float_or(force_kp, "force_kp", 0.0)?,
        float_or(force_ki, "force_ki", 20.0)?,
        float_or(force_damping, "force_damping", 300.0)?,
        float_or(integral_limit, "integral_limit", f.norm().max(1.0))?,
    ])
}

/// Jacobian-transpose PD plus gravity: `u = J^T (Kp e + Kd e_dot) + g(q) + N^T tau_0`.
///
/// The common "Cartesian impedance" of industrial controllers, without the task inertia. Parameters:
/// `robot`, `kp` (N/m and N m/rad) and `kd` (N s/m and N m s/rad, default `2 sqrt(kp)`): scalar, 6-vector or
/// `(6, 6)` (`(3, 3)` or 3-vectors with `mask="position"`). The tool converges to the reference but, because
/// the configuration-dependent `Lambda(q)` is not compensated, not along a straight line.
///
/// Shared keyword arguments (see `armkit.control.task`): `reference` (a pose `(4, 4)` `world_from_target`
/// or a Cartesian trajectory, required), `frame` (name or index, default the end effector),
/// `orientation_error` (`"quaternion"`, `"angle_axis"`, `"rotation_matrix"`, `"euler_rpy"`,
/// `"euler_zyz"`), `mask` (`None`, `"position"`, `"orientation"` or six booleans), `posture` `(nq,)`,
/// `posture_gain` (default 10), `posture_damping` (default `2 sqrt(posture_gain)`), `projector`
/// (`"dynamic"` or `"kinematic"`), `damping_max`, `damping_threshold` (0.01 both: the damping of `Lambda` near singularities),
/// `euler_tolerance` (0.02).
#[pyclass(extends = PyController, module = "armkit.control", name = "TaskSpacePD", subclass, frozen)]
pub struct PyTaskSpacePD;

#[pymethods]
impl PyTaskSpacePD {
    #[new]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (robot, kp, kd=None, reference=None, frame=None, orientation_error="quaternion",
                        posture=None, posture_gain=None, projector="dynamic", mask=None, posture_damping=None,
                        damping_max=None, damping_threshold=None, euler_tolerance=None))]
    fn new<'py>(
        robot: &Bound<'py, Robot>,
        kp: &Bound<'py, PyAny>,
        kd: Option<&Bound<'py, PyAny>>,
        reference: Option<&Bound<'py, PyAny>>,
        frame: Option<&Bound<'py, PyAny>>,
        orientation_error: &str,
        posture: Option<&Bound<'py, PyAny>>,
        posture_gain: Option<&Bound<'py, PyAny>>,
        projector: &str,
        mask: Option<&Bound<'py, PyAny>>,
        posture_damping: Option<&Bound<'py, PyAny>>,
        damping_max: Option<&Bound<'py, PyAny>>,
        damping_threshold: Option<&Bound<'py, PyAny>>,
        euler_tolerance: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let base =
            TaskArgs::new(reference, frame, orientation_error, mask, posture, posture_gain, posture_damping, projector)
                .with_damping(damping_max, damping_threshold, euler_tolerance)
                .motion_law(robot, kp, kd, TaskSpacePD::new)?;
        Ok(PyClassInitializer::from(base).add_subclass(PyTaskSpacePD))
    }
}

/// Operational-space control: `u = J^T [Lambda_hat (xdd_d + Kd e_dot + Kp e) + mu_hat] + N^T tau_0`.
///
/// Cartesian computed torque (Khatib 1987): `Lambda_hat` the (damped) task inertia of the believed robot,
/// `mu_hat = Jbar^T h - Lambda Jdot qd` the Cartesian bias. Parameters: `robot`, `kp` (1/s^2), `kd` (1/s,
/// default `2 sqrt(kp)`). With an exact model the error obeys `e'' + Kd e' + Kp e = 0` on every axis,
/// decoupled: a step is followed along a straight line.
///
/// Shared keyword arguments (see `armkit.control.task`): `reference` (a pose `(4, 4)` `world_from_target`
/// or a Cartesian trajectory, required), `frame` (name or index, default the end effector),
/// `orientation_error` (`"quaternion"`, `"angle_axis"`, `"rotation_matrix"`, `"euler_rpy"`,
/// `"euler_zyz"`), `mask` (`None`, `"position"`, `"orientation"` or six booleans), `posture` `(nq,)`,
/// `posture_gain` (default 10), `posture_damping` (default `2 sqrt(posture_gain)`), `projector`
/// (`"dynamic"` or `"kinematic"`), `damping_max`, `damping_threshold` (0.01 both: the damping of `Lambda` near singularities),
/// `euler_tolerance` (0.02).
#[pyclass(extends = PyController, module = "armkit.control", name = "OperationalSpace", subclass, frozen)]
pub struct PyOperationalSpace;

#[pymethods]
impl PyOperationalSpace {
    #[new]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (robot, kp, kd=None, reference=None, frame=None, orientation_error="quaternion",
                        posture=None, posture_gain=None, projector="dynamic", mask=None, posture_damping=None,
                        damping_max=None, damping_threshold=None, euler_tolerance=None))]
    fn new<'py>(
        robot: &Bound<'py, Robot>,
        kp: &Bound<'py, PyAny>,
        kd: Option<&Bound<'py, PyAny>>,
        reference: Option<&Bound<'py, PyAny>>,
        frame: Option<&Bound<'py, PyAny>>,
        orientation_error: &str,
        posture: Option<&Bound<'py, PyAny>>,
        posture_gain: Option<&Bound<'py, PyAny>>,
        projector: &str,
        mask: Option<&Bound<'py, PyAny>>,
        posture_damping: Option<&Bound<'py, PyAny>>,
        damping_max: Option<&Bound<'py, PyAny>>,
        damping_threshold: Option<&Bound<'py, PyAny>>,
        euler_tolerance: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let base =
            TaskArgs::new(reference, frame, orientation_error, mask, posture, posture_gain, posture_damping, projector)
                .with_damping(damping_max, damping_threshold, euler_tolerance)
                .motion_law(robot, kp, kd, OperationalSpace::new)?;
        Ok(PyClassInitializer::from(base).add_subclass(PyOperationalSpace))
    }
}

/// Second-order IK plus joint computed torque:
/// `qdd_d = J^# (xdd_d + Kd e_dot + Kp e - Jdot qd) + (I - J^# J) qdd_0`, `u = H qdd_d + h`.
///
/// `J^#` is the dynamically consistent inverse `Jbar` (`projector="dynamic"`) or the pseudo-inverse
/// (`"kinematic"`), damped near singularities, and `qdd_0 = posture_gain (q_0 - q) - posture_damping qd`
/// a posture *acceleration* (1/s^2, 1/s). Parameters: `robot`, `kp` (1/s^2), `kd` (1/s, default
/// `2 sqrt(kp)`). The tracking error follows `e'' + Kd e' + Kp e = 0`.
///
/// Shared keyword arguments (see `armkit.control.task`): `reference` (a pose `(4, 4)` `world_from_target`
/// or a Cartesian trajectory, required), `frame` (name or index, default the end effector),
/// `orientation_error` (`"quaternion"`, `"angle_axis"`, `"rotation_matrix"`, `"euler_rpy"`,
/// `"euler_zyz"`), `mask` (`None`, `"position"`, `"orientation"` or six booleans), `posture` `(nq,)`,
/// `posture_gain` (default 10), `posture_damping` (default `2 sqrt(posture_gain)`), `projector`
/// (`"dynamic"` or `"kinematic"`), `damping_max`, `damping_threshold` (0.01 both: the damping of `Lambda` near singularities),
/// `euler_tolerance` (0.02).
#[pyclass(extends = PyController, module = "armkit.control", name = "IKComputedTorque", subclass, frozen)]
pub struct PyIKComputedTorque;

#[pymethods]
impl PyIKComputedTorque {
    #[new]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (robot, kp, kd=None, reference=None, frame=None, orientation_error="quaternion",
                        posture=None, posture_gain=None, projector="dynamic", mask=None, posture_damping=None,
                        damping_max=None, damping_threshold=None, euler_tolerance=None))]
    fn new<'py>(
        robot: &Bound<'py, Robot>,
        kp: &Bound<'py, PyAny>,
        kd: Option<&Bound<'py, PyAny>>,
        reference: Option<&Bound<'py, PyAny>>,
        frame: Option<&Bound<'py, PyAny>>,
        orientation_error: &str,
        posture: Option<&Bound<'py, PyAny>>,
        posture_gain: Option<&Bound<'py, PyAny>>,
        projector: &str,
        mask: Option<&Bound<'py, PyAny>>,
        posture_damping: Option<&Bound<'py, PyAny>>,
        damping_max: Option<&Bound<'py, PyAny>>,
        damping_threshold: Option<&Bound<'py, PyAny>>,
        euler_tolerance: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let base =
            TaskArgs::new(reference, frame, orientation_error, mask, posture, posture_gain, posture_damping, projector)
                .with_damping(damping_max, damping_threshold, euler_tolerance)
                .motion_law(robot, kp, kd, IKComputedTorque::new)?;
        Ok(PyClassInitializer::from(base).add_subclass(PyIKComputedTorque))
    }
}

/// Explicit force control along one direction with an inner motion loop.
///
/// With `f` the measured force the tool applies along `direction` (world axes) and `e_f = force - f`:
/// `f_c = force + force_kp e_f + force_ki int e_f` ("if f < f_d, push more"; the integral is clamped to
/// `integral_limit` N, default `|force|`), applied through `J^T` against the velocity damping
/// `Lambda force_damping v` (1/s) along `direction`; the other directions and the orientation follow
/// `reference` with operational-space control (`kp` 1/s^2, default 400; `kd` default `2 sqrt(kp)`). At rest in
/// contact `f = force` for any environment stiffness. `decouple=True` adds
/// `- Lambda [I - S; I] Lambda^-1 ([S f_c; 0] + F_ext)` so that the force command and the contact do not
/// accelerate the tool along the motion directions. Needs a force/torque sensor. Parameters: `robot`,
/// `force` (N), `direction` (3,), `kp`, `kd`, `force_kp` (0), `force_ki` (20), `force_damping` (300),
/// `integral_limit`, `decouple`.
///
/// Shared keyword arguments (see `armkit.control.task`): `reference` (a pose `(4, 4)` `world_from_target`
/// or a Cartesian trajectory, required), `frame` (name or index, default the end effector),
/// `orientation_error` (`"quaternion"`, `"angle_axis"`, `"rotation_matrix"`, `"euler_rpy"`,
/// `"euler_zyz"`), `mask` (`None`, `"position"`, `"orientation"` or six booleans), `posture` `(nq,)`,
/// `posture_gain` (default 10), `posture_damping` (default `2 sqrt(posture_gain)`), `projector`
/// (`"dynamic"` or `"kinematic"`), `force_filter` (cut-off of a first-order
/// low-pass on the reading, Hz; 0 = none), `force_bias` (a known sensor offset `(6,)`, subtracted).
#[pyclass(extends = PyController, module = "armkit.control", name = "DirectForce", subclass, frozen)]
pub struct PyDirectForce;

#[pymethods]
impl PyDirectForce {
    #[new]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (robot, force, direction, reference=None, kp=None, kd=None, frame=None,
                        orientation_error="quaternion", force_kp=None, force_ki=None, force_damping=None,
                        integral_limit=None, force_filter=None, force_bias=None, posture=None, posture_gain=None,
                        projector="dynamic", mask=None, posture_damping=None, decouple=true))]
    fn new<'py>(
        robot: &Bound<'py, Robot>,
        force: &Bound<'py, PyAny>,
        direction: &Bound<'py, PyAny>,
        reference: Option<&Bound<'py, PyAny>>,
        kp: Option<&Bound<'py, PyAny>>,
        kd: Option<&Bound<'py, PyAny>>,
        frame: Option<&Bound<'py, PyAny>>,
        orientation_error: &str,
        force_kp: Option<&Bound<'py, PyAny>>,
        force_ki: Option<&Bound<'py, PyAny>>,
        force_damping: Option<&Bound<'py, PyAny>>,
        integral_limit: Option<&Bound<'py, PyAny>>,
        force_filter: Option<&Bound<'py, PyAny>>,
        force_bias: Option<&Bound<'py, PyAny>>,
        posture: Option<&Bound<'py, PyAny>>,
        posture_gain: Option<&Bound<'py, PyAny>>,
        projector: &str,
        mask: Option<&Bound<'py, PyAny>>,
        posture_damping: Option<&Bound<'py, PyAny>>,
        decouple: bool,
    ) -> PyResult<PyClassInitializer<Self>> {
        let args =
            TaskArgs::new(reference, frame, orientation_error, mask, posture, posture_gain, posture_damping, projector)
                .with_force(force_filter, force_bias);
        let cfg = args.config(&robot.borrow())?;
        let (kp_m, kd_m) = force_motion_gains(kp, kd, &cfg.mask)?;
        let (sel, f) = ForceMotion::direction(&vec3(direction, "direction")?, number(force, "force")?).py()?;
        let gains = force_gains(&f, force_kp, force_ki, force_damping, integral_limit)?;
        let mut law =
            ForceMotion::new("DirectForce", robot.borrow().model_arc(), cfg, kp_m, kd_m, sel, f, gains).py()?;
        law.decouple = decouple;
        let decouple_obj = pyo3::types::PyBool::new(robot.py(), decouple).to_owned().into_any();
        let extra = [
            ("force", Some(force)),
            ("direction", Some(direction)),
            ("kp", kp),
            ("kd", kd),
            ("force_kp", force_kp),
            ("force_ki", force_ki),
            ("force_damping", force_damping),
            ("integral_limit", integral_limit),
            ("decouple", Some(&decouple_obj)),
        ];
        let base = args.kwargs(robot.py(), &extra)?.build(robot, Law::Task(Box::new(law)))?;
        Ok(PyClassInitializer::from(base).add_subclass(PyDirectForce))
    }
}

/// Hybrid force/motion control with a selection matrix in a task frame.
///
/// `task_frame` (3x3 rotation `world_from_task`, default identity) and `force_axes` (3 booleans, default
/// `[False, False, True]`: force along the task frame's z, motion along its x and y) define
/// `S_f = R diag(force_axes) R^T`; `force` is a scalar (along the task z) or a 3-vector in task axes, the
/// force the tool applies. Force law as `DirectForce` along `S_f`, operational-space motion control of
/// `reference` along `I - S_f` and the orientation. Needs a force/torque sensor. Parameters: `robot`,
/// `force`, `reference`, `task_frame`, `force_axes`, `kp`, `kd`, `force_kp`, `force_ki`, `force_damping`,
/// `integral_limit`, `decouple` (as in `DirectForce`).
///
/// Shared keyword arguments (see `armkit.control.task`): `reference` (a pose `(4, 4)` `world_from_target`
/// or a Cartesian trajectory, required), `frame` (name or index, default the end effector),
/// `orientation_error` (`"quaternion"`, `"angle_axis"`, `"rotation_matrix"`, `"euler_rpy"`,
/// `"euler_zyz"`), `mask` (`None`, `"position"`, `"orientation"` or six booleans), `posture` `(nq,)`,
/// `posture_gain` (default 10), `posture_damping` (default `2 sqrt(posture_gain)`), `projector`
/// (`"dynamic"` or `"kinematic"`), `force_filter` (cut-off of a first-order
/// low-pass on the reading, Hz; 0 = none), `force_bias` (a known sensor offset `(6,)`, subtracted).
#[pyclass(extends = PyController, module = "armkit.control", name = "HybridForceMotion", subclass, frozen)]
pub struct PyHybridForceMotion;

#[pymethods]
impl PyHybridForceMotion {
    #[new]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (robot, force, reference=None, task_frame=None, force_axes=None, kp=None, kd=None,
                        frame=None, orientation_error="quaternion", force_kp=None, force_ki=None, force_damping=None,
                        integral_limit=None, force_filter=None, force_bias=None, posture=None, posture_gain=None,
                        projector="dynamic", mask=None, posture_damping=None, decouple=true))]
    fn new<'py>(
        robot: &Bound<'py, Robot>,
        force: &Bound<'py, PyAny>,
        reference: Option<&Bound<'py, PyAny>>,
        task_frame: Option<&Bound<'py, PyAny>>,
        force_axes: Option<&Bound<'py, PyAny>>,
        kp: Option<&Bound<'py, PyAny>>,
        kd: Option<&Bound<'py, PyAny>>,
        frame: Option<&Bound<'py, PyAny>>,
        orientation_error: &str,
        force_kp: Option<&Bound<'py, PyAny>>,
        force_ki: Option<&Bound<'py, PyAny>>,
        force_damping: Option<&Bound<'py, PyAny>>,
        integral_limit: Option<&Bound<'py, PyAny>>,
        force_filter: Option<&Bound<'py, PyAny>>,
        force_bias: Option<&Bound<'py, PyAny>>,
        posture: Option<&Bound<'py, PyAny>>,
        posture_gain: Option<&Bound<'py, PyAny>>,
        projector: &str,
        mask: Option<&Bound<'py, PyAny>>,
        posture_damping: Option<&Bound<'py, PyAny>>,
        decouple: bool,
    ) -> PyResult<PyClassInitializer<Self>> {
        let args =
            TaskArgs::new(reference, frame, orientation_error, mask, posture, posture_gain, posture_damping, projector)
                .with_force(force_filter, force_bias);
        let cfg = args.config(&robot.borrow())?;
        let (kp_m, kd_m) = force_motion_gains(kp, kd, &cfg.mask)?;
        let rot = match task_frame.filter(|t| !t.is_none()) {
            Some(t) => {
                let b = convert::batch(t, "task_frame", &[3, 3])?;
                let r = Mat3::from_row_slice(b.as_slice());
                if (r.transpose() * r - Mat3::identity()).abs().max() > 1e-6 || r.determinant() < 0.0 {
                    return Err(value_err("task_frame: not a rotation matrix"));
                }
                r
            }
            None => Mat3::identity(),
        };
        let axes: Vec<bool> = match force_axes.filter(|a| !a.is_none()) {
            // truthiness of each entry (0/1, bools, numpy bools; the same under the stable ABI)
            Some(a) => a
                .try_iter()
                .and_then(|it| it.map(|x| x.and_then(|x| x.is_truthy())).collect::<PyResult<Vec<bool>>>())
                .map_err(|_| value_err("force_axes: expected 3 booleans"))?,
            None => vec![false, false, true],
        };
        if axes.len() != 3 {
            return Err(shape_err(format!("force_axes: expected 3 entries, got {}", axes.len())));
        }
        let fv = if force.is_instance_of::<pyo3::types::PyString>() {
            return Err(pyo3::exceptions::PyTypeError::new_err("force: expected a number or 3 numbers"));
        } else if let Ok(x) = force.extract::<Real>() {
            Vec3::new(0.0, 0.0, x)
        } else {
            vec3(force, "force")?
        };
        let (sel, f) = ForceMotion::task_frame(&rot, [axes[0], axes[1], axes[2]], &fv);
        let gains = force_gains(&f, force_kp, force_ki, force_damping, integral_limit)?;
        let model = robot.borrow().model_arc();
        let mut law = ForceMotion::new("HybridForceMotion", model, cfg, kp_m, kd_m, sel, f, gains).py()?;
        law.decouple = decouple;
        let decouple_obj = pyo3::types::PyBool::new(robot.py(), decouple).to_owned().into_any();
        let extra = [
            ("force", Some(force)),
            ("task_frame", task_frame),
            ("force_axes", force_axes),
            ("kp", kp),
            ("kd", kd),
            ("force_kp", force_kp),
            ("force_ki", force_ki),
            ("force_damping", force_damping),
            ("integral_limit", integral_limit),
            ("decouple", Some(&decouple_obj)),
        ];
        let base = args.kwargs(robot.py(), &extra)?.build(robot, Law::Task(Box::new(law)))?;
        Ok(PyClassInitializer::from(base).add_subclass(PyHybridForceMotion))
    }
}

/// Cartesian impedance: the tool behaves as `M_d e'' + D e' + K e = -F_ext` around `reference`.
///
/// Parameters: `robot`, `stiffness` `K` (N/m, N m/rad), `damping` `D` (N s/m, N m s/rad), `inertia` `M_d`
/// (kg, kg m^2): scalars, 6-vectors or 6x6. With `inertia` the apparent inertia is shaped by force feedback
/// (needs the F/T sensor): `u = J^T [Lambda (a - Jdot qd) - F_ext] + h`, `a = xdd_d + M_d^-1 (K e + D e' +
/// F_ext)`; without (`inertia=None`, `M_d = Lambda(q)`, no sensor needed): `u = J^T [Lambda (xdd_d - Jdot
/// qd) + K e + D e'] + h`. At rest against a surface of stiffness `k_e` the force is
/// `predicted_contact_force`. Use `impedance_gains` for `D`.
///
/// Shared keyword arguments (see `armkit.control.task`): `reference` (a pose `(4, 4)` `world_from_target`
/// or a Cartesian trajectory, required), `frame` (name or index, default the end effector),
/// `orientation_error` (`"quaternion"`, `"angle_axis"`, `"rotation_matrix"`, `"euler_rpy"`,
/// `"euler_zyz"`), `mask` (`None`, `"position"`, `"orientation"` or six booleans), `posture` `(nq,)`,
/// `posture_gain` (default 10), `posture_damping` (default `2 sqrt(posture_gain)`), `projector`
/// (`"dynamic"` or `"kinematic"`), `force_filter` (cut-off of a first-order
/// low-pass on the reading, Hz; 0 = none), `force_bias` (a known sensor offset `(6,)`, subtracted).
#[pyclass(extends = PyController, module = "armkit.control", name = "Impedance", subclass, frozen)]
pub struct PyImpedance;

#[pymethods]
impl PyImpedance {
    #[new]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (robot, stiffness, damping, inertia=None, reference=None, frame=None,
                        orientation_error="quaternion", force_filter=None, force_bias=None, posture=None,
                        posture_gain=None, projector="dynamic", mask=None, posture_damping=None))]
    fn new<'py>(
        robot: &Bound<'py, Robot>,
        stiffness: &Bound<'py, PyAny>,
        damping: Option<&Bound<'py, PyAny>>,
        inertia: Option<&Bound<'py, PyAny>>,
        reference: Option<&Bound<'py, PyAny>>,
        frame: Option<&Bound<'py, PyAny>>,
        orientation_error: &str,
        force_filter: Option<&Bound<'py, PyAny>>,
        force_bias: Option<&Bound<'py, PyAny>>,
        posture: Option<&Bound<'py, PyAny>>,
        posture_gain: Option<&Bound<'py, PyAny>>,
        projector: &str,
        mask: Option<&Bound<'py, PyAny>>,
        posture_damping: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let args =
            TaskArgs::new(reference, frame, orientation_error, mask, posture, posture_gain, posture_damping, projector)
                .with_force(force_filter, force_bias);
        let cfg = args.config(&robot.borrow())?;
        let m = cfg.mask;
        let k = task_gain(stiffness, &m, "stiffness")?;
        let d = match damping.filter(|v| !v.is_none()) {
            Some(v) => task_gain(v, &m, "damping")?,
            None => return Err(value_err("missing parameter 'damping' (see armkit.control.impedance_gains)")),
        };
        let md = inertia.filter(|v| !v.is_none()).map(|v| task_gain(v, &m, "inertia")).transpose()?;
        let law = Impedance::new(robot.borrow().model_arc(), cfg, k, d, md).py()?;
        let extra = [("stiffness", Some(stiffness)), ("damping", damping), ("inertia", inertia)];
        let base = args.kwargs(robot.py(), &extra)?.build(robot, Law::Task(Box::new(law)))?;
        Ok(PyClassInitializer::from(base).add_subclass(PyImpedance))
    }
}

/// Admittance control for position-controlled robots: `M dx'' + D dx' + K dx = F_ext` drives the
/// reference `x_d (+) dx` of an inner Cartesian computed-torque loop.
///
/// The measured wrench drives the compliant offset (world axes, integrated between control instants), and
/// the inner loop (`kp`, default 400 1/s^2, `kd` default `2 sqrt(kp)`) tracks it; with `compensate=True`
/// (default) it cancels the measured wrench like an ideal position controller: at rest the tool is
/// displaced by `K^-1 F_ext`. Needs a force/torque sensor. Parameters: `robot`, `stiffness` `K`, `damping`
/// `D`, `inertia` `M` (scalars, 6-vectors or 6x6; `M` SPD), `kp`, `kd`, `compensate`.
///
/// Shared keyword arguments (see `armkit.control.task`): `reference` (a pose `(4, 4)` `world_from_target`
/// or a Cartesian trajectory, required), `frame` (name or index, default the end effector),
/// `orientation_error` (`"quaternion"`, `"angle_axis"`, `"rotation_matrix"`, `"euler_rpy"`,
/// `"euler_zyz"`), `mask` (`None`, `"position"`, `"orientation"` or six booleans), `posture` `(nq,)`,
/// `posture_gain` (default 10), `posture_damping` (default `2 sqrt(posture_gain)`), `projector`
/// (`"dynamic"` or `"kinematic"`), `force_filter` (cut-off of a first-order
/// low-pass on the reading, Hz; 0 = none), `force_bias` (a known sensor offset `(6,)`, subtracted).
#[pyclass(extends = PyController, module = "armkit.control", name = "Admittance", subclass, frozen)]
pub struct PyAdmittance;

#[pymethods]
impl PyAdmittance {
    #[new]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (robot, stiffness, damping, inertia, reference=None, kp=None, kd=None, frame=None,
                        orientation_error="quaternion", compensate=true, force_filter=None, force_bias=None,
                        posture=None, posture_gain=None, projector="dynamic", mask=None, posture_damping=None))]
    fn new<'py>(
        robot: &Bound<'py, Robot>,
        stiffness: &Bound<'py, PyAny>,
        damping: &Bound<'py, PyAny>,
        inertia: &Bound<'py, PyAny>,
        reference: Option<&Bound<'py, PyAny>>,
        kp: Option<&Bound<'py, PyAny>>,
        kd: Option<&Bound<'py, PyAny>>,
        frame: Option<&Bound<'py, PyAny>>,
        orientation_error: &str,
        compensate: bool,
        force_filter: Option<&Bound<'py, PyAny>>,
        force_bias: Option<&Bound<'py, PyAny>>,
        posture: Option<&Bound<'py, PyAny>>,
        posture_gain: Option<&Bound<'py, PyAny>>,
        projector: &str,
        mask: Option<&Bound<'py, PyAny>>,
        posture_damping: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let args =
            TaskArgs::new(reference, frame, orientation_error, mask, posture, posture_gain, posture_damping, projector)
                .with_force(force_filter, force_bias);
        let cfg = args.config(&robot.borrow())?;
        let m = cfg.mask;
        let k = task_gain(stiffness, &m, "stiffness")?;
        let d = task_gain(damping, &m, "damping")?;
        let mm = task_gain(inertia, &m, "inertia")?;
        let (kp_m, kd_m) = force_motion_gains(kp, kd, &m)?;
        let comp = compensate;
        let compensate_obj = pyo3::types::PyBool::new(robot.py(), compensate).to_owned().into_any();
        let law = Admittance::new(robot.borrow().model_arc(), cfg, k, d, mm, kp_m, kd_m, comp).py()?;
        let extra = [
            ("stiffness", Some(stiffness)),
            ("damping", Some(damping)),
            ("inertia", Some(inertia)),
            ("kp", kp),
            ("kd", kd),
            ("compensate", Some(&compensate_obj)),
        ];
        let base = args.kwargs(robot.py(), &extra)?.build(robot, Law::Task(Box::new(law)))?;
        Ok(PyClassInitializer::from(base).add_subclass(PyAdmittance))
    }
}

/// Registers the task-space and interaction classes on `armkit._core`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTaskSpacePD>()?;
    m.add_class::<PyOperationalSpace>()?;
    m.add_class::<PyIKComputedTorque>()?;
    m.add_class::<PyDirectForce>()?;
    m.add_class::<PyHybridForceMotion>()?;
    m.add_class::<PyImpedance>()?;
    m.add_class::<PyAdmittance>()?;
    Ok(())
}
