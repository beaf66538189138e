//! Builders of the joint-space controllers (`PD`, `PDGravity`, `PID`, `Decentralized`, `ComputedTorque`,
//! `InverseDynamicsFeedForward`) from their Python parameters, and `armkit.control.pd_equilibrium`.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use armkit::control::{
    self, AntiWindup, ComputedTorque, Controller, Decentralized, InverseDynamicsFeedForward, JointGains,
    JointReference, Pd, PdGravity, Pid, PidOptions,
};
use armkit::math::Real;

use crate::control::{gain_matrix, gain_or, joint_reference, param, required};
use crate::convert;
use crate::errors::{shape_err, value_err, IntoPyResult};
use crate::robot::Robot;

/// The parameters each joint-space kind accepts (any other key is rejected, to catch typos).
const PD_KEYS: &[&str] = &["kp", "kd", "reference"];
const PID_KEYS: &[&str] =
    &["kp", "ki", "kd", "reference", "anti_windup", "tau_max", "integral_limit", "derivative_filter", "tracking_time"];
const DEC_KEYS: &[&str] = &[
    "kp",
    "ki",
    "kd",
    "reference",
    "omega_n",
    "zeta",
    "q_nominal",
    "feedforward",
    "anti_windup",
    "tau_max",
    "integral_limit",
    "derivative_filter",
    "tracking_time",
];

/// Rejects keys of `params` outside `allowed` (an `ArmkitError` naming the key and the law).
fn check_keys(params: &Bound<'_, PyDict>, allowed: &[&str], law: &str) -> PyResult<()> {
    for key in params.keys() {
        let key: String = key.extract()?;
        if !allowed.contains(&key.as_str()) {
            return Err(value_err(format!("{law}: unknown parameter '{key}' (known: {})", allowed.join(", "))));
        }
    }
    Ok(())
}

/// A per-joint vector from a scalar (broadcast) or an `(nq,)` array, finite.
fn joint_vector(obj: &Bound<'_, PyAny>, nq: usize, what: &str) -> PyResult<Vec<Real>> {
    let a = convert::f64_array(obj, what)?;
    let v: Vec<Real> = numpy::PyArrayMethods::to_vec(&a).map_err(|_| shape_err(format!("{what}: not contiguous")))?;
    let shape = numpy::PyUntypedArrayMethods::shape(&a).to_vec();
    let out = match shape.as_slice() {
        [] => vec![v[0]; nq],
        [k] if *k == nq => v,
        _ => return Err(shape_err(format!("{what}: expected a scalar or shape ({nq},), got {shape:?}"))),
    };
    armkit::error::check_finite(what, &out).py()?;
    Ok(out)
}

/// An optional per-joint vector.
fn joint_vector_opt(params: &Bound<'_, PyDict>, key: &str, nq: usize) -> PyResult<Option<Vec<Real>>> {
    param(params, key)?.map(|v| joint_vector(&v, nq, key)).transpose()
}

/// The `reference` parameter (`None`: the neutral configuration).
fn reference_of(params: &Bound<'_, PyDict>, nq: usize) -> PyResult<Option<JointReference>> {
    param(params, "reference")?.map(|r| joint_reference(&r, nq, "reference")).transpose()
}

/// The PID options from `anti_windup`, `tau_max`, `integral_limit`, `derivative_filter`, `tracking_time`.
fn pid_options(params: &Bound<'_, PyDict>, nq: usize) -> PyResult<PidOptions> {
    let tracking_time = joint_vector_opt(params, "tracking_time", nq)?;
    let anti_windup = match param(params, "anti_windup")? {
        None => AntiWindup::None,
        Some(v) => {
            let s: String = v.extract().map_err(|_| value_err("anti_windup must be a string"))?;
            match s.as_str() {
                "none" => AntiWindup::None,
                "clamping" => AntiWindup::Clamping,
                "back_calculation" => AntiWindup::BackCalculation { tracking_time: tracking_time.clone() },
                other => {
                    return Err(value_err(format!(
                        "anti_windup: unknown scheme '{other}' (known: none, clamping, back_calculation)"
                    )))
                }
            }
        }
    };
    if tracking_time.is_some() && !matches!(anti_windup, AntiWindup::BackCalculation { .. }) {
        return Err(value_err("tracking_time is only used with anti_windup='back_calculation'"));
    }
    let derivative_filter = match param(params, "derivative_filter")? {
        Some(v) => v.extract::<Real>().map_err(|_| value_err("derivative_filter must be a number (s)"))?,
        None => 0.0,
    };
    Ok(PidOptions {
        anti_windup,
        tau_max: joint_vector_opt(params, "tau_max", nq)?,
        integral_limit: joint_vector_opt(params, "integral_limit", nq)?,
        derivative_filter,
    })
}

/// The `Decentralized` controller: gains `kp`/`kd` (per joint) or designed from `omega_n`, `zeta` and
/// the reflected inertias at `q_nominal`; `ki` per joint; `feedforward` in none/velocity/acceleration/both.
fn decentralized(robot: &Robot, params: &Bound<'_, PyDict>) -> PyResult<Box<dyn Controller>> {
    let model = robot.model_arc();
    let nq = model.nq;
    let reference = reference_of(params, nq)?;
    let q_nominal = joint_vector_opt(params, "q_nominal", nq)?;
    let (kp, kd) = (joint_vector_opt(params, "kp", nq)?, joint_vector_opt(params, "kd", nq)?);
    let omega_n = joint_vector_opt(params, "omega_n", nq)?;
    let mut gains = match (kp, kd, omega_n) {
        (Some(kp), Some(kd), None) => JointGains { kp, kd, ki: vec![0.0; nq] },
        (None, None, Some(w)) => {
            let zeta = joint_vector_opt(params, "zeta", nq)?.unwrap_or_else(|| vec![1.0; nq]);
            // J_k = H_kk(q_nominal), q_nominal defaulting to the reference at t = 0
            let q_nom = match &q_nominal {
                Some(q) => q.clone(),
                None => {
                    let r = reference.clone().unwrap_or_else(|| JointReference::Constant(model.neutral()));
                    let (mut q, mut v, mut a) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
                    r.eval(0.0, &mut q, &mut v, &mut a);
                    q
                }
            };
            let inertia = control::gains::reflected_inertia(&model, &q_nom).py()?;
            JointGains::design(&inertia, &w, &zeta).py()?
        }
        _ => return Err(value_err("Decentralized: give either kp and kd, or omega_n (and zeta), not both")),
    };
    if let Some(ki) = joint_vector_opt(params, "ki", nq)? {
        gains.ki = ki;
    }
    let (velocity_ff, acceleration_ff) = match param(params, "feedforward")? {
        None => (false, false),
        Some(v) => match v.extract::<String>().map_err(|_| value_err("feedforward must be a string"))?.as_str() {
            "none" => (false, false),
            "velocity" => (true, false),
            "acceleration" => (false, true),
            "both" => (true, true),
            other => {
                return Err(value_err(format!(
                    "feedforward: unknown value '{other}' (known: none, velocity, acceleration, both)"
                )))
            }
        },
    };
    let options = pid_options(params, nq)?;
    let c = Decentralized::new(model, gains, reference, q_nominal.as_deref(), velocity_ff, acceleration_ff, options)
        .py()?;
    Ok(Box::new(c))
}

/// The controller of joint-space family `kind`, or `None` when `kind` is not a joint-space family.
///
/// Kinds: `pd`, `pd_gravity`, `computed_torque`, `inverse_dynamics_feed_forward` (`kp`, `kd`,
/// `reference`), `pid` (`kp`, `ki`, `kd`, `reference`, `anti_windup`, `tau_max`, `integral_limit`,
/// `derivative_filter`, `tracking_time`), `decentralized` (see [`decentralized`]). Gains are scalars,
/// `(nq,)` vectors or `(nq, nq)` matrices (`Decentralized`: scalars or vectors).
pub fn build(kind: &str, robot: &Robot, params: &Bound<'_, PyDict>) -> PyResult<Option<Box<dyn Controller>>> {
    let model = robot.model_arc();
    let nq = model.nq;
    let pd_gains = |law: &str| -> PyResult<_> {
        check_keys(params, PD_KEYS, law)?;
        let kp = gain_matrix(&required(params, "kp")?, nq, "kp")?;
        let kd = gain_matrix(&required(params, "kd")?, nq, "kd")?;
        Ok((kp, kd, reference_of(params, nq)?))
    };
    let c: Box<dyn Controller> = match kind {
        "pd" => {
            let (kp, kd, r) = pd_gains("PD")?;
            Box::new(Pd::new(model, kp, kd, r).py()?)
        }
        "pd_gravity" => {
            let (kp, kd, r) = pd_gains("PDGravity")?;
            Box::new(PdGravity::new(model, kp, kd, r).py()?)
        }
        "computed_torque" => {
            let (kp, kd, r) = pd_gains("ComputedTorque")?;
            Box::new(ComputedTorque::new(model, kp, kd, r).py()?)
        }
        "inverse_dynamics_feed_forward" => {
            let (kp, kd, r) = pd_gains("InverseDynamicsFeedForward")?;
            Box::new(InverseDynamicsFeedForward::new(model, kp, kd, r).py()?)
        }
        "pid" => {
            check_keys(params, PID_KEYS, "PID")?;
            let kp = gain_matrix(&required(params, "kp")?, nq, "kp")?;
            let ki = gain_or(params, "ki", nq, 0.0)?;
            let kd = gain_or(params, "kd", nq, 0.0)?;
            let options = pid_options(params, nq)?;
            Box::new(Pid::new(model, kp, ki, kd, reference_of(params, nq)?, options).py()?)
        }
        "decentralized" => {
            check_keys(params, DEC_KEYS, "Decentralized")?;
            decentralized(robot, params)?
        }
        _ => return Ok(None),
    };
    Ok(Some(c))
}

/// `pd_equilibrium(robot, kp, q_ref, q0=None, tol=1e-10, max_iter=100) -> q (nq,)`: the configuration
/// where PD control `u = Kp (q_ref - q) - Kd qd` holds `robot` still, the solution of
/// `g(q) = Kp (q_ref - q)` by Newton's method (gravity Jacobian by central differences) from `q0`
/// (`None`: `q_ref`), to `max |residual| <= tol` (N m). The steady-state error is `q_ref - q`.
/// `kp`: scalar, `(nq,)` or `(nq, nq)`. Raises `ShapeError` for bad shapes and `ArmkitError` when
/// Newton does not converge (the message gives the residual; try a larger `Kp` or another `q0`).
#[pyfunction]
#[pyo3(signature = (robot, kp, q_ref, q0=None, tol=1e-10, max_iter=100))]
pub fn pd_equilibrium<'py>(
    py: Python<'py>,
    robot: &Robot,
    kp: &Bound<'py, PyAny>,
    q_ref: &Bound<'py, PyAny>,
    q0: Option<&Bound<'py, PyAny>>,
    tol: Real,
    max_iter: usize,
) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
    let model = robot.model_arc();
    let nq = model.nq;
    let kp = gain_matrix(kp, nq, "kp")?;
    let q_ref = convert::batch(q_ref, "q_ref", &[nq])?;
    if q_ref.batched {
        return Err(shape_err(format!("q_ref: expected shape ({nq},)")));
    }
    let q0 = q0.filter(|v| !v.is_none()).map(|v| convert::batch(v, "q0", &[nq])).transpose()?;
    if q0.as_ref().is_some_and(|b| b.batched) {
        return Err(shape_err(format!("q0: expected shape ({nq},)")));
    }
    let (qr, q0s) = (q_ref.as_slice().to_vec(), q0.as_ref().map(|b| b.as_slice().to_vec()));
    let eq = py.detach(|| {
        crate::errors::catch_panic(|| control::pd_equilibrium(&model, &kp, &qr, q0s.as_deref(), tol, max_iter).py())
    })?;
    if !eq.converged {
        return Err(value_err(format!(
            "pd_equilibrium did not converge: residual {:.3e} N m after {} Newton iterations (tol {tol:.1e}); \
             try a larger kp or another q0",
            eq.residual, eq.iterations
        )));
    }
    Ok(convert::vector_to_py(py, &eq.q))
}
