//! Builders of the task-space and interaction controllers (`TaskSpacePD`, `OperationalSpace`,
//! `IKComputedTorque`, `DirectForce`, `HybridForceMotion`, `Impedance`, `Admittance`) from their Python
//! parameters, and the `Controller.task_diagnostics()` method that reads their last evaluation.

use numpy::PyArrayMethods;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use armkit::control::admittance::Admittance;
use armkit::control::force::ForceMotion;
use armkit::control::ik_computed_torque::IKComputedTorque;
use armkit::control::impedance::Impedance;
use armkit::control::task_common::{Damping, ForceFilter, Posture, TaskConfig, TaskCore};
use armkit::control::task_space::{OperationalSpace, TaskSpacePD};
use armkit::control::Controller;
use armkit::math::{DMat, DVec, Mat3, Mat6, Real, Vec3, Vec6};

use crate::control::{gain_matrix, param, pose_reference, required, PyController};
use crate::convert;
use crate::errors::{shape_err, value_err, IntoPyResult};
use crate::robot::Robot;

/// A float parameter (default when absent), finite.
fn float_or(params: &Bound<'_, PyDict>, key: &str, default: Real) -> PyResult<Real> {
    match param(params, key)? {
        Some(v) => {
            let x: Real = v.extract().map_err(|_| value_err(format!("{key}: expected a number")))?;
            if !x.is_finite() {
                return Err(value_err(format!("{key}: must be finite")));
            }
            Ok(x)
        }
        None => Ok(default),
    }
}

/// A vector parameter of length `n`.
fn vector(obj: &Bound<'_, PyAny>, n: usize, what: &str) -> PyResult<Vec<Real>> {
    let b = convert::batch(obj, what, &[n])?;
    if b.batched {
        return Err(shape_err(format!("{what}: expected shape ({n},)")));
    }
    Ok(b.as_slice().to_vec())
}

/// The axis mask: `None` (all six), `"position"`, `"orientation"`, or six booleans/0-1 values.
fn mask(params: &Bound<'_, PyDict>) -> PyResult<[bool; 6]> {
    let Some(v) = param(params, "mask")? else { return Ok([true; 6]) };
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

fn task_gain_or(params: &Bound<'_, PyDict>, key: &str, mask: &[bool; 6], default: Option<Mat6>) -> PyResult<Mat6> {
    match (param(params, key)?, default) {
        (Some(v), _) => task_gain(&v, mask, key),
        (None, Some(d)) => Ok(d),
        (None, None) => Err(value_err(format!("missing parameter '{key}'"))),
    }
}

/// `2 sqrt(K)` per diagonal entry (critical damping of a unit mass), the default damping.
fn critical(k: &Mat6) -> Mat6 {
    Mat6::from_diagonal(&Vec6::from_fn(|r, _| 2.0 * k[(r, r)].max(0.0).sqrt()))
}

/// The settings every task-space law shares.
fn config(robot: &Robot, params: &Bound<'_, PyDict>) -> PyResult<TaskConfig> {
    let model = robot.model();
    let nq = model.nq;
    let frame = robot.frame_arg(param(params, "frame")?.as_ref())?;
    let reference = pose_reference(&required(params, "reference")?, "reference")?;
    let mut cfg = TaskConfig::new(frame, reference);
    if let Some(o) = param(params, "orientation_error")? {
        let s: String = o.extract().map_err(|_| value_err("orientation_error: expected a string"))?;
        cfg.orientation = s.parse().py()?;
    }
    cfg.mask = mask(params)?;
    cfg.damping = Damping {
        max: float_or(params, "damping_max", Damping::default().max)?,
        threshold: float_or(params, "damping_threshold", Damping::default().threshold)?,
    };
    cfg.euler_tolerance = float_or(params, "euler_tolerance", cfg.euler_tolerance)?;
    if let Some(p) = param(params, "posture")? {
        let q0 = vector(&p, nq, "posture")?;
        let kp = match param(params, "posture_gain")? {
            Some(g) => gain_matrix(&g, nq, "posture_gain")?,
            None => DMat::from_diagonal_element(nq, nq, 10.0),
        };
        let kd = match param(params, "posture_damping")? {
            Some(g) => gain_matrix(&g, nq, "posture_damping")?,
            None => DMat::from_diagonal(&DVec::from_fn(nq, |k, _| 2.0 * kp[(k, k)].max(0.0).sqrt())),
        };
        let projector = match param(params, "projector")? {
            Some(s) => s.extract::<String>().map_err(|_| value_err("projector: expected a string"))?.parse().py()?,
            None => armkit::control::task_common::Projector::Dynamic,
        };
        cfg.posture = Some(Posture { q0: DVec::from_vec(q0), kp, kd, projector });
    } else if let Some(s) = param(params, "projector")? {
        let _: armkit::control::task_common::Projector =
            s.extract::<String>().map_err(|_| value_err("projector: expected a string"))?.parse().py()?;
    }
    let mut filter = ForceFilter { cutoff: float_or(params, "force_filter", 0.0)?, ..Default::default() };
    if let Some(b) = param(params, "force_bias")? {
        filter.bias = Vec6::from_column_slice(&vector(&b, 6, "force_bias")?);
    }
    cfg.filter = filter;
    Ok(cfg)
}

fn vec3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec3> {
    let v = vector(obj, 3, what)?;
    Ok(Vec3::new(v[0], v[1], v[2]))
}

/// The controller of task-space or interaction family `kind`, or `None` when `kind` is not one.
pub fn build(kind: &str, robot: &Robot, params: &Bound<'_, PyDict>) -> PyResult<Option<Box<dyn Controller>>> {
    const KINDS: [&str; 7] = [
        "task_space_pd",
        "operational_space",
        "ik_computed_torque",
        "direct_force",
        "hybrid_force_motion",
        "impedance",
        "admittance",
    ];
    if !KINDS.contains(&kind) {
        return Ok(None);
    }
    let model = robot.model_arc();
    let cfg = config(robot, params)?;
    let m = cfg.mask;
    let c: Box<dyn Controller> = match kind {
        "task_space_pd" | "operational_space" | "ik_computed_torque" => {
            let kp = task_gain_or(params, "kp", &m, None)?;
            let kd = task_gain_or(params, "kd", &m, Some(critical(&kp)))?;
            match kind {
                "task_space_pd" => Box::new(TaskSpacePD::new(model, cfg, kp, kd).py()?),
                "operational_space" => Box::new(OperationalSpace::new(model, cfg, kp, kd).py()?),
                _ => Box::new(IKComputedTorque::new(model, cfg, kp, kd).py()?),
            }
        }
        "direct_force" | "hybrid_force_motion" => {
            let kp = task_gain_or(params, "kp", &m, Some(Mat6::identity() * 400.0))?;
            let kd = task_gain_or(params, "kd", &m, Some(critical(&kp)))?;
            let force = required(params, "force")?;
            let (sel, f) = if kind == "direct_force" {
                let f: Real = force.extract().map_err(|_| value_err("force: expected a number (N)"))?;
                let d = vec3(&required(params, "direction")?, "direction")?;
                ForceMotion::direction(&d, f).py()?
            } else {
                let rot = match param(params, "task_frame")? {
                    Some(t) => {
                        let b = convert::batch(&t, "task_frame", &[3, 3])?;
                        let r = Mat3::from_row_slice(b.as_slice());
                        if (r.transpose() * r - Mat3::identity()).abs().max() > 1e-6 || r.determinant() < 0.0 {
                            return Err(value_err("task_frame: not a rotation matrix"));
                        }
                        r
                    }
                    None => Mat3::identity(),
                };
                let axes: Vec<bool> = match param(params, "force_axes")? {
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
                let fv =
                    if let Ok(x) = force.extract::<Real>() { Vec3::new(0.0, 0.0, x) } else { vec3(&force, "force")? };
                ForceMotion::task_frame(&rot, [axes[0], axes[1], axes[2]], &fv)
            };
            let gains = [
                float_or(params, "force_kp", 0.0)?,
                float_or(params, "force_ki", 20.0)?,
                float_or(params, "force_damping", 300.0)?,
                float_or(params, "integral_limit", f.norm().max(1.0))?,
            ];
            let name = if kind == "direct_force" { "DirectForce" } else { "HybridForceMotion" };
            let mut law = ForceMotion::new(name, model, cfg, kp, kd, sel, f, gains).py()?;
            if let Some(v) = param(params, "decouple")? {
                law.decouple = v.extract::<bool>().map_err(|_| value_err("decouple: expected a bool"))?;
            }
            Box::new(law)
        }
        "impedance" => {
            let k = task_gain_or(params, "stiffness", &m, None)?;
            let inertia = match param(params, "inertia")? {
                Some(v) => Some(task_gain(&v, &m, "inertia")?),
                None => None,
            };
            let d = match param(params, "damping")? {
                Some(v) => task_gain(&v, &m, "damping")?,
                None => return Err(value_err("missing parameter 'damping' (see armkit.control.impedance_gains)")),
            };
            Box::new(Impedance::new(model, cfg, k, d, inertia).py()?)
        }
        _ => {
            let k = task_gain_or(params, "stiffness", &m, None)?;
            let d = task_gain_or(params, "damping", &m, None)?;
            let inertia = task_gain_or(params, "inertia", &m, None)?;
            let kp = task_gain_or(params, "kp", &m, Some(Mat6::identity() * 400.0))?;
            let kd = task_gain_or(params, "kd", &m, Some(critical(&kp)))?;
            let compensate = match param(params, "compensate")? {
                Some(v) => v.extract::<bool>().map_err(|_| value_err("compensate: expected a bool"))?,
                None => true,
            };
            Box::new(Admittance::new(model, cfg, k, d, inertia, kp, kd, compensate).py()?)
        }
    };
    Ok(Some(c))
}

/// The shared core of a task-space controller, when `c` is one.
fn core_of(c: &dyn Controller) -> Option<&TaskCore> {
    let a = c.as_any();
    if let Some(x) = a.downcast_ref::<OperationalSpace>() {
        return Some(&x.core);
    }
    if let Some(x) = a.downcast_ref::<TaskSpacePD>() {
        return Some(&x.core);
    }
    if let Some(x) = a.downcast_ref::<IKComputedTorque>() {
        return Some(&x.core);
    }
    if let Some(x) = a.downcast_ref::<Impedance>() {
        return Some(&x.core);
    }
    if let Some(x) = a.downcast_ref::<Admittance>() {
        return Some(&x.core);
    }
    a.downcast_ref::<ForceMotion>().map(|x| &x.core)
}

#[pymethods]
impl PyController {
    /// One evaluation of a task-space or interaction controller from Python: `tau` `(nq,)` for time `t`
    /// (s), `q`, `qd` `(nq,)` and, optionally, a force/torque reading `wrench` `(6,)` `[f; n]` (the wrench
    /// the environment exerts on the tool, in the axes of `sensor_frame` (default: the controlled frame),
    /// moment about its origin). The same evaluation as `ctrl(t, q, qd, ft=wrench, ft_frame=sensor_frame)`
    /// except that the sensor frame defaults to the controlled frame (the simulator calls the controller
    /// without Python). `ShapeError` for wrong shapes, `ArmkitError` for a failing law (e.g. an Euler-angle
    /// representation singularity, or a force law without `wrench`).
    #[pyo3(signature = (t, q, qd, wrench=None, sensor_frame=None))]
    fn task_compute<'py>(
        &self,
        py: Python<'py>,
        t: Real,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        wrench: Option<&Bound<'py, PyAny>>,
        sensor_frame: Option<usize>,
    ) -> PyResult<Bound<'py, numpy::PyArray1<Real>>> {
        let nq = self.with(|c| c.nq());
        let q = vector(q, nq, "q")?;
        let qd = vector(qd, nq, "qd")?;
        let w = match wrench {
            Some(w) if !w.is_none() => Some(Vec6::from_column_slice(&vector(w, 6, "wrench")?)),
            _ => None,
        };
        let mut tau = vec![0.0; nq];
        crate::errors::catch_panic(|| {
            self.with(|c| {
                let frame = match (sensor_frame, core_of(c.as_ref())) {
                    (Some(f), _) => f,
                    (None, Some(core)) => core.cfg.frame,
                    (None, None) => 0,
                };
                let sensors = armkit::control::Sensors {
                    ft: w.map(|wrench| armkit::control::ForceTorqueReading { frame, wrench }),
                };
                let input = armkit::control::ControlInput { t, q: &q, qd: &qd, sensors: &sensors };
                c.compute(&input, &mut tau).py()
            })
        })?;
        Ok(numpy::PyArray1::from_vec(py, tau))
    }

    /// The last evaluation of a task-space or interaction controller, as a dict of numpy arrays and floats:
    /// `pose` (4x4 `world_from_frame`), `twist` (6, world axes), `error` and `error_rate` (6, the pose error
    /// `[p_d - p; e_O]` in the chosen representation), `task_inertia` (m x m `Lambda`, m = selected axes),
    /// `damping` (the damping applied to `Lambda` or the pseudo-inverse, 0 away from singularities),
    /// `sigma_min` (smallest eigenvalue of `J H^-1 J^T`, or its lower bound), `euler_det` (`|det T|` of the
    /// Euler-angle map, 1 otherwise), `wrench` (6, the filtered external wrench in world axes at the frame's
    /// origin), and for the force laws `force` (3, measured force the tool applies, world) and
    /// `force_error` (3); for `Admittance` `offset` (6, the compliant offset `dx`). `ArmkitError` for a
    /// controller that is not task-space.
    fn task_diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        self.with(|c| -> PyResult<()> {
            let core =
                core_of(c.as_ref()).ok_or_else(|| value_err(format!("{} is not a task-space controller", c.name())))?;
            let mut pose = [0.0; 16];
            convert::write_se3(&core.pose, &mut pose);
            d.set_item("pose", numpy::PyArray1::from_slice(py, &pose).reshape([4, 4])?)?;
            d.set_item("twist", numpy::PyArray1::from_slice(py, core.twist.as_slice()))?;
            d.set_item("error", numpy::PyArray1::from_slice(py, core.e.as_slice()))?;
            d.set_item("error_rate", numpy::PyArray1::from_slice(py, core.edot.as_slice()))?;
            let m = core.m;
            let lam: Vec<Real> = (0..m * m).map(|k| core.lambda[(k / m, k % m)]).collect();
            d.set_item("task_inertia", numpy::PyArray1::from_vec(py, lam).reshape([m, m])?)?;
            d.set_item("damping", core.damping_applied)?;
            d.set_item("sigma_min", core.sigma_min)?;
            d.set_item("euler_det", core.maps.det)?;
            d.set_item("wrench", numpy::PyArray1::from_slice(py, core.wrench_ext.as_slice()))?;
            if let Some(f) = c.as_any().downcast_ref::<ForceMotion>() {
                d.set_item("force", numpy::PyArray1::from_slice(py, f.measured.as_slice()))?;
                d.set_item("force_error", numpy::PyArray1::from_slice(py, f.force_error.as_slice()))?;
            }
            if let Some(a) = c.as_any().downcast_ref::<Admittance>() {
                d.set_item("offset", numpy::PyArray1::from_slice(py, a.dx.as_slice()))?;
            }
            Ok(())
        })?;
        Ok(d)
    }
}
