//! The joint-space controller classes of `armkit.control` (`PD`, `PDGravity`, `PID`, `Decentralized`,
//! `ComputedTorque`, `InverseDynamicsFeedForward`), one typed subclass of [`PyController`] per law with its
//! signature in `#[pyo3(signature = ...)]`; `armkit.control.pd_equilibrium`; and the gain design of the
//! core's `control::gains` (`_design_gains`, `_reflected_inertia`, behind `armkit.control.gains`).

use std::sync::Arc;

use pyo3::prelude::*;

use armkit::control::{
    self, AntiWindup, ComputedTorque, Controller, Decentralized, InverseDynamicsFeedForward, JointGains,
    JointReference, Pd, PdGravity, Pid, PidOptions,
};
use armkit::math::{DMat, DVec, Real};
use armkit::Model;

use crate::control::{gain_matrix, joint_reference, number, numeric_array, Law, PyController};
use crate::convert;
use crate::errors::{shape_err, value_err, IntoPyResult};
use crate::robot::Robot;

/// A per-joint vector from a scalar (broadcast) or an `(nq,)` array, finite (`TypeError` for text).
fn joint_vector(obj: &Bound<'_, PyAny>, nq: usize, what: &str) -> PyResult<Vec<Real>> {
    let a = numeric_array(obj, what)?;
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

/// An optional per-joint vector (`None` stays `None`).
fn joint_vector_opt(obj: Option<&Bound<'_, PyAny>>, nq: usize, what: &str) -> PyResult<Option<Vec<Real>>> {
    obj.filter(|v| !v.is_none()).map(|v| joint_vector(v, nq, what)).transpose()
}

/// An optional gain (`None`: `default` times the identity).
fn gain_or(obj: Option<&Bound<'_, PyAny>>, nq: usize, what: &str, default: Real) -> PyResult<DMat> {
    match obj.filter(|v| !v.is_none()) {
        Some(v) => gain_matrix(v, nq, what),
        None => Ok(DMat::from_diagonal_element(nq, nq, default)),
    }
}

/// The `reference` argument (`None`: the neutral configuration).
fn reference_of(obj: Option<&Bound<'_, PyAny>>, nq: usize) -> PyResult<Option<JointReference>> {
    obj.filter(|v| !v.is_none()).map(|r| joint_reference(r, nq, "reference")).transpose()
}

/// The PID options from `anti_windup`, `tau_max`, `integral_limit`, `derivative_filter`, `tracking_time`.
fn pid_options(
    nq: usize,
    anti_windup: &str,
    tau_max: Option<&Bound<'_, PyAny>>,
    integral_limit: Option<&Bound<'_, PyAny>>,
    derivative_filter: &Bound<'_, PyAny>,
    tracking_time: Option<&Bound<'_, PyAny>>,
) -> PyResult<PidOptions> {
    let tracking_time = joint_vector_opt(tracking_time, nq, "tracking_time")?;
    let anti_windup = match anti_windup {
        "none" => AntiWindup::None,
        "clamping" => AntiWindup::Clamping,
        "back_calculation" => AntiWindup::BackCalculation { tracking_time: tracking_time.clone() },
        other => {
            return Err(value_err(format!(
                "anti_windup: unknown scheme '{other}' (known: none, clamping, back_calculation)"
            )))
        }
    };
    if tracking_time.is_some() && !matches!(anti_windup, AntiWindup::BackCalculation { .. }) {
        return Err(value_err("tracking_time is only used with anti_windup='back_calculation'"));
    }
    Ok(PidOptions {
        anti_windup,
        tau_max: joint_vector_opt(tau_max, nq, "tau_max")?,
        integral_limit: joint_vector_opt(integral_limit, nq, "integral_limit")?,
        derivative_filter: number(derivative_filter, "derivative_filter")?,
    })
}

/// The body of the PD-shaped laws' constructors (`PD`, `PDGravity`, `ComputedTorque`,
/// `InverseDynamicsFeedForward`): `kp`, `kd` and `reference` read for `robot`, the core law from `make`,
/// and the pickling recipe.
fn pd_shaped<L: Controller + 'static>(
    robot: &Bound<'_, Robot>,
    kp: &Bound<'_, PyAny>,
    kd: &Bound<'_, PyAny>,
    reference: Option<&Bound<'_, PyAny>>,
    make: fn(Arc<Model>, DMat, DMat, Option<JointReference>) -> armkit::Result<L>,
) -> PyResult<PyController> {
    let model = robot.borrow().model_arc();
    let nq = model.nq;
    let (kp_m, kd_m) = (gain_matrix(kp, nq, "kp")?, gain_matrix(kd, nq, "kd")?);
    let law = make(model, kp_m, kd_m, reference_of(reference, nq)?).py()?;
    PyController::build(
        robot,
        Law::Joint(Box::new(law)),
        &[("kp", Some(kp)), ("kd", Some(kd)), ("reference", reference)],
    )
}

/// PD control `u = Kp (q_d - q) + Kd (qd_d - qd)` (N m).
///
/// Parameters: `robot` (the model it believes), `kp` (N m/rad) and `kd` (N m s/rad): scalar, `(nq,)` or
/// `(nq, nq)`; `reference`: a configuration `(nq,)` or a `JointTrajectory` (default: `robot.neutral()`).
/// With a constant reference the robot settles at `pd_equilibrium(robot, kp, q_d)`, where
/// `g(q) = Kp (q_d - q)`: a steady-state error largest at the joints that carry most weight.
#[pyclass(extends = PyController, module = "armkit.control", name = "PD", subclass, frozen)]
pub struct PyPd;

#[pymethods]
impl PyPd {
    #[new]
    #[pyo3(signature = (robot, kp, kd, reference=None))]
    fn new(
        robot: &Bound<'_, Robot>,
        kp: &Bound<'_, PyAny>,
        kd: &Bound<'_, PyAny>,
        reference: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyClassInitializer<Self>> {
        Ok(PyClassInitializer::from(pd_shaped(robot, kp, kd, reference, Pd::new)?).add_subclass(PyPd))
    }
}

/// PD control with gravity compensation `u = Kp e + Kd e_dot + g_hat(q)` (N m).
///
/// Parameters: `robot` (the believed model: its gravity `g_hat`), `kp`, `kd`, `reference` as in `PD`. With
/// `g_hat = g` the robot settles at a constant reference with no steady-state error.
#[pyclass(extends = PyController, module = "armkit.control", name = "PDGravity", subclass, frozen)]
pub struct PyPdGravity;

#[pymethods]
impl PyPdGravity {
    #[new]
    #[pyo3(signature = (robot, kp, kd, reference=None))]
    fn new(
        robot: &Bound<'_, Robot>,
        kp: &Bound<'_, PyAny>,
        kd: &Bound<'_, PyAny>,
        reference: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyClassInitializer<Self>> {
        Ok(PyClassInitializer::from(pd_shaped(robot, kp, kd, reference, PdGravity::new)?).add_subclass(PyPdGravity))
    }
}

/// Computed torque (feedback linearisation) `u = H_hat(q) (qdd_d + Kd e_dot + Kp e) + h_hat(q, qd)`,
/// computed as one RNEA at `(q, qd, nu)`.
///
/// Parameters: `robot` (the believed model), `kp` (1/s^2) and `kd` (1/s): acceleration-level gains
/// (`gains(omega_n, zeta)`), scalar, `(nq,)` or `(nq, nq)`; `reference` as in `PD`. With the exact model the
/// error obeys `e_ddot + Kd e_dot + Kp e = 0`: the poles are the roots of `s^2 + Kd s + Kp` at every `q`.
#[pyclass(extends = PyController, module = "armkit.control", name = "ComputedTorque", subclass, frozen)]
pub struct PyComputedTorque;

#[pymethods]
impl PyComputedTorque {
    #[new]
    #[pyo3(signature = (robot, kp, kd, reference=None))]
    fn new(
        robot: &Bound<'_, Robot>,
        kp: &Bound<'_, PyAny>,
        kd: &Bound<'_, PyAny>,
        reference: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyClassInitializer<Self>> {
        Ok(PyClassInitializer::from(pd_shaped(robot, kp, kd, reference, ComputedTorque::new)?)
            .add_subclass(PyComputedTorque))
    }
}

/// Inverse-dynamics feed-forward plus PD `u = RNEA_hat(q_d, qd_d, qdd_d) + Kp e + Kd e_dot`.
///
/// Parameters: `robot` (the believed model), `kp`, `kd` torque-level gains as in `PD`
/// (`gains(omega_n, zeta, robot=robot)` scales them by the inertia), `reference` as in `PD`. The
/// feed-forward is computed open loop from the reference.
#[pyclass(extends = PyController, module = "armkit.control", name = "InverseDynamicsFeedForward", subclass, frozen)]
pub struct PyInverseDynamicsFeedForward;

#[pymethods]
impl PyInverseDynamicsFeedForward {
    #[new]
    #[pyo3(signature = (robot, kp, kd, reference=None))]
    fn new(
        robot: &Bound<'_, Robot>,
        kp: &Bound<'_, PyAny>,
        kd: &Bound<'_, PyAny>,
        reference: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyClassInitializer<Self>> {
        Ok(PyClassInitializer::from(pd_shaped(robot, kp, kd, reference, InverseDynamicsFeedForward::new)?)
            .add_subclass(PyInverseDynamicsFeedForward))
    }
}

/// PID control `u = Kp e + Ki z + Kd d` (N m), `z = int e dt`, `d` the (filtered) `e_dot`.
///
/// Parameters: `robot`; `kp`, `ki` (default 0), `kd` (default 0): scalar, `(nq,)` or `(nq, nq)`;
/// `reference` as in `PD`; `anti_windup`: `"none"`, `"clamping"` (joint k stops integrating while
/// `|u_k| > tau_max_k` and `e_k` pushes further out) or `"back_calculation"` (`z_dot = e + Kb (sat(u) - u)`,
/// `Kb = 1 / (tracking_time Ki)`, default `tracking_time = sqrt(Kd / Ki)` per joint); `tau_max` `(nq,)` or
/// scalar (N m): the output is saturated to it (default for the anti-windup schemes: the effort limits);
/// `integral_limit` `(nq,)` or scalar (rad s): `|z_k| <= limit_k`; `derivative_filter` (s): time constant
/// `T_f` of `T_f d_dot + d = e_dot`, 0 = no filter; `tracking_time` (s, per joint). The integral removes
/// PD's steady-state error (at equilibrium `Ki z = g(q_d)`); it integrates over the time difference
/// between successive calls (the first call integrates nothing; `reset()` restarts).
#[pyclass(extends = PyController, module = "armkit.control", name = "PID", subclass, frozen)]
pub struct PyPid;

#[pymethods]
impl PyPid {
    #[new]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (robot, kp, ki=None, kd=None, reference=None, anti_windup="none", tau_max=None,
                        integral_limit=None, derivative_filter=None, tracking_time=None))]
    fn new(
        robot: &Bound<'_, Robot>,
        kp: &Bound<'_, PyAny>,
        ki: Option<&Bound<'_, PyAny>>,
        kd: Option<&Bound<'_, PyAny>>,
        reference: Option<&Bound<'_, PyAny>>,
        anti_windup: &str,
        tau_max: Option<&Bound<'_, PyAny>>,
        integral_limit: Option<&Bound<'_, PyAny>>,
        derivative_filter: Option<&Bound<'_, PyAny>>,
        tracking_time: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let py = robot.py();
        let model = robot.borrow().model_arc();
        let nq = model.nq;
        let kp_m = gain_matrix(kp, nq, "kp")?;
        let ki_m = gain_or(ki, nq, "ki", 0.0)?;
        let kd_m = gain_or(kd, nq, "kd", 0.0)?;
        let zero = 0.0f64.into_pyobject(py)?.into_any();
        let df = derivative_filter.filter(|v| !v.is_none()).unwrap_or(&zero);
        let options = pid_options(nq, anti_windup, tau_max, integral_limit, df, tracking_time)?;
        let law = Pid::new(model, kp_m, ki_m.clone(), kd_m, reference_of(reference, nq)?, options).py()?;
        let aw = anti_windup.into_pyobject(py)?.into_any();
        let kwargs = [
            ("kp", Some(kp)),
            ("ki", ki),
            ("kd", kd),
            ("reference", reference),
            ("anti_windup", Some(&aw)),
            ("tau_max", tau_max),
            ("integral_limit", integral_limit),
            ("derivative_filter", derivative_filter),
            ("tracking_time", tracking_time),
        ];
        let base = PyController::build(robot, Law::Joint(Box::new(law)), &kwargs)?.with_integral_gain(ki_m);
        Ok(PyClassInitializer::from(base).add_subclass(PyPid))
    }
}

/// Independent joint control: per-joint PD/PID, the coupling torques acting as disturbances,
/// `u_k = [J_k qdd_d,k] + [F_k qd_d,k] + Kp_k e_k + Ki_k int e_k dt + Kd_k e_dot_k`.
///
/// `J_k = H_kk(q_nominal)` is the reflected inertia (armature included; `q_nominal` defaults to the
/// reference at t = 0) and `F_k` the joint's viscous damping. Parameters: `robot`; either `kp` and `kd`
/// (scalars or `(nq,)`, N m/rad, N m s/rad) or `omega_n` (rad/s) and `zeta` (default 1), which design
/// `Kp_k = J_k omega_n^2`, `Kd_k = 2 J_k zeta omega_n`; `ki` per joint (default 0); `reference` as in `PD`;
/// `q_nominal` `(nq,)`; `feedforward`: `"none"`, `"velocity"` (`F_k qd_d,k`), `"acceleration"`
/// (`J_k qdd_d,k`) or `"both"`; `anti_windup`, `tau_max`, `integral_limit`, `derivative_filter`,
/// `tracking_time` as in `PID`.
#[pyclass(extends = PyController, module = "armkit.control", name = "Decentralized", subclass, frozen)]
pub struct PyDecentralized;

#[pymethods]
impl PyDecentralized {
    #[new]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (robot, kp=None, kd=None, ki=None, reference=None, omega_n=None, zeta=None,
                        q_nominal=None, feedforward="none", anti_windup="none", tau_max=None,
                        integral_limit=None, derivative_filter=None, tracking_time=None))]
    fn new(
        robot: &Bound<'_, Robot>,
        kp: Option<&Bound<'_, PyAny>>,
        kd: Option<&Bound<'_, PyAny>>,
        ki: Option<&Bound<'_, PyAny>>,
        reference: Option<&Bound<'_, PyAny>>,
        omega_n: Option<&Bound<'_, PyAny>>,
        zeta: Option<&Bound<'_, PyAny>>,
        q_nominal: Option<&Bound<'_, PyAny>>,
        feedforward: &str,
        anti_windup: &str,
        tau_max: Option<&Bound<'_, PyAny>>,
        integral_limit: Option<&Bound<'_, PyAny>>,
        derivative_filter: Option<&Bound<'_, PyAny>>,
        tracking_time: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let py = robot.py();
        let model = robot.borrow().model_arc();
        let nq = model.nq;
        let reference_v = reference_of(reference, nq)?;
        let q_nom = joint_vector_opt(q_nominal, nq, "q_nominal")?;
        let (kp_v, kd_v) = (joint_vector_opt(kp, nq, "kp")?, joint_vector_opt(kd, nq, "kd")?);
        let omega = joint_vector_opt(omega_n, nq, "omega_n")?;
        let mut gains = match (kp_v, kd_v, omega) {
            (Some(kp), Some(kd), None) => JointGains { kp, kd, ki: vec![0.0; nq] },
            (None, None, Some(w)) => {
                let zeta = joint_vector_opt(zeta, nq, "zeta")?.unwrap_or_else(|| vec![1.0; nq]);
                // J_k = H_kk(q_nominal), q_nominal defaulting to the reference at t = 0
                let q = match &q_nom {
                    Some(q) => q.clone(),
                    None => {
                        let r = reference_v.clone().unwrap_or_else(|| JointReference::Constant(model.neutral()));
                        let (mut q, mut v, mut a) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
                        r.eval(0.0, &mut q, &mut v, &mut a);
                        q
                    }
                };
                let inertia = control::gains::reflected_inertia(&model, &q).py()?;
                JointGains::design(&inertia, &w, &zeta).py()?
            }
            _ => return Err(value_err("Decentralized: give either kp and kd, or omega_n (and zeta), not both")),
        };
        if let Some(ki) = joint_vector_opt(ki, nq, "ki")? {
            gains.ki = ki;
        }
        let (velocity_ff, acceleration_ff) = match feedforward {
            "none" => (false, false),
            "velocity" => (true, false),
            "acceleration" => (false, true),
            "both" => (true, true),
            other => {
                return Err(value_err(format!(
                    "feedforward: unknown value '{other}' (known: none, velocity, acceleration, both)"
                )))
            }
        };
        let zero = 0.0f64.into_pyobject(py)?.into_any();
        let df = derivative_filter.filter(|v| !v.is_none()).unwrap_or(&zero);
        let options = pid_options(nq, anti_windup, tau_max, integral_limit, df, tracking_time)?;
        let ki_m = DMat::from_diagonal(&DVec::from_column_slice(&gains.ki));
        let law =
            Decentralized::new(model, gains, reference_v, q_nom.as_deref(), velocity_ff, acceleration_ff, options)
                .py()?;
        let aw = anti_windup.into_pyobject(py)?.into_any();
        let ff = feedforward.into_pyobject(py)?.into_any();
        let kwargs = [
            ("kp", kp),
            ("kd", kd),
            ("ki", ki),
            ("reference", reference),
            ("omega_n", omega_n),
            ("zeta", zeta),
            ("q_nominal", q_nominal),
            ("feedforward", Some(&ff)),
            ("anti_windup", Some(&aw)),
            ("tau_max", tau_max),
            ("integral_limit", integral_limit),
            ("derivative_filter", derivative_filter),
            ("tracking_time", tracking_time),
        ];
        let base = PyController::build(robot, Law::Joint(Box::new(law)), &kwargs)?.with_integral_gain(ki_m);
        Ok(PyClassInitializer::from(base).add_subclass(PyDecentralized))
    }
}

/// `_design_gains(omega_n, zeta, inertia) -> (kp, kd)`: the core's per-joint second-order design
/// (`control::gains`, `Kp = J omega_n^2`, `Kd = 2 J zeta omega_n`) for equal-length float lists
/// `omega_n` (rad/s, > 0), `zeta` (>= 0) and `inertia` (`J`, > 0; 1 for acceleration-level gains).
/// Raises `ArmkitError` for values out of range. Used by `armkit.control.gains`.
#[pyfunction]
pub fn _design_gains(omega_n: Vec<Real>, zeta: Vec<Real>, inertia: Vec<Real>) -> PyResult<(Vec<Real>, Vec<Real>)> {
    if omega_n.len() != inertia.len() || zeta.len() != inertia.len() {
        return Err(shape_err("omega_n, zeta and inertia must have the same length"));
    }
    armkit::error::check_finite("omega_n", &omega_n).py()?;
    armkit::error::check_finite("zeta", &zeta).py()?;
    control::joint::check_positive("inertia", &inertia, inertia.len(), false).py()?;
    let g = JointGains::design(&inertia, &omega_n, &zeta).py()?;
    Ok((g.kp, g.kd))
}

/// `_reflected_inertia(robot, q=None) -> (nq,)`: the inertia each joint's motor sees at `q` (default
/// `robot.neutral()`), the diagonal `H_kk(q)` of the mass matrix with the armature (core
/// `control::gains::reflected_inertia`). Raises `ShapeError` for a bad `q`, `ArmkitError` for a joint
/// without inertia.
#[pyfunction]
#[pyo3(signature = (robot, q=None))]
pub fn _reflected_inertia<'py>(
    py: Python<'py>,
    robot: &Robot,
    q: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
    let model = robot.model_arc();
    let q = match q.filter(|v| !v.is_none()) {
        Some(v) => convert::single_vec(v, "q", &[model.nq])?,
        None => model.neutral(),
    };
    let j = control::gains::reflected_inertia(&model, &q).py()?;
    Ok(convert::vector_to_py(py, &j))
}

/// Registers the joint-space classes and functions on `armkit._core`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPd>()?;
    m.add_class::<PyPdGravity>()?;
    m.add_class::<PyPid>()?;
    m.add_class::<PyDecentralized>()?;
    m.add_class::<PyComputedTorque>()?;
    m.add_class::<PyInverseDynamicsFeedForward>()?;
    m.add_function(wrap_pyfunction!(pd_equilibrium, m)?)?;
    m.add_function(wrap_pyfunction!(_design_gains, m)?)?;
    m.add_function(wrap_pyfunction!(_reflected_inertia, m)?)?;
    Ok(())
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
    let qr = convert::single_vec(q_ref, "q_ref", &[nq])?;
    let q0s = q0.filter(|v| !v.is_none()).map(|v| convert::single_vec(v, "q0", &[nq])).transpose()?;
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
