//! Model identification: `robot.regressor`, `robot.inertial_parameters`, `robot.with_inertial_parameters`,
//! `robot.with_payload`, and the module functions behind `armkit.identification` (base parameters,
//! excitation trajectories, estimation, payloads, predictions). Every computation is the core's
//! (`armkit::identification`, `armkit::algo::regressor`); this file reads arguments and writes arrays.

use std::cell::RefCell;
use std::sync::Arc;

use numpy::PyArrayDyn;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use armkit::algo::regressor::{self, RegressorWorkspace};
use armkit::identification::{self as ident, Columns, ExcitationOptions, IdentifyOptions};
use armkit::math::{DMat, Mat3, Real, Vec3};
use armkit::Model;

use crate::batch;
use crate::convert;
use crate::errors::{catch_panic, shape_err, IntoPyResult};
use crate::robot::Robot;
use crate::trajectory::PyJointTrajectory;

thread_local! {
    /// One regressor workspace and row block per thread (refitted when the model's sizes change), so a
    /// batched call allocates nothing per item.
    static SCRATCH: RefCell<Option<(RegressorWorkspace, DMat)>> = const { RefCell::new(None) };
}

/// The regressor columns of the keyword arguments.
fn columns(friction: bool, armature: bool, friction_velocity: Real) -> PyResult<Columns> {
    let c = Columns { friction, armature, friction_velocity };
    c.validate().py()?;
    Ok(c)
}

/// A whole `(n, k)` array (or `(n,)` when `k == 1`) as a flat row-major vector, checked finite.
fn table(obj: &Bound<'_, PyAny>, what: &str, k: usize) -> PyResult<(Vec<Real>, usize)> {
    let b = convert::batch(obj, what, if k == 1 { &[] } else { std::slice::from_ref(&k) })?;
    if !b.batched {
        return Err(shape_err(format!("{what}: expected one row per sample, shape (n, {k}), got a single item")));
    }
    Ok((b.as_slice().to_vec(), b.n))
}

/// [`table`] with exactly `n` rows (one per time).
fn table_rows(obj: &Bound<'_, PyAny>, what: &str, k: usize, n: usize) -> PyResult<Vec<Real>> {
    let (v, rows) = table(obj, what, k)?;
    if rows != n {
        return Err(shape_err(format!("{what}: {rows} rows for {n} times (one row per time)")));
    }
    Ok(v)
}

/// A length-3 vector or a 3x3 matrix argument.
fn fixed<const N: usize>(obj: &Bound<'_, PyAny>, what: &str, shape: &[usize]) -> PyResult<[Real; N]> {
    let b = convert::batch(obj, what, shape)?;
    if b.batched {
        return Err(shape_err(format!("{what}: expected shape {shape:?}, got a batch")));
    }
    let mut out = [0.0; N];
    out.copy_from_slice(b.as_slice());
    Ok(out)
}

#[pymethods]
impl Robot {
    /// regressor(q, qd, qdd, friction=False, armature=False, friction_velocity=0.01) -> (nq, p) or (n, nq, p)
    ///
    /// The joint-torque regressor `Y(q, qd, qdd)`: `Y @ robot.inertial_parameters()` equals
    /// `robot.inverse_dynamics(q, qd, qdd)` (plus `armature * qdd` when the model has armature). One block of
    /// 10 columns per moving joint's body in the model's joint order (`robot.joint_names` when there is no
    /// mimic joint), each in Pinocchio's convention `m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz,
    /// I_zz` (inertia about the joint frame's origin, in its axes), `p = 10 nb`. With `friction=True` `2 nq`
    /// more columns, viscous `qd_k` then Coulomb `tanh(qd_k / friction_velocity)` (the simulator's law;
    /// `friction_velocity=0` gives `sign(qd_k)`); with `armature=True` `nq` columns `qdd_k`.
    #[pyo3(signature = (q, qd, qdd, friction=false, armature=false, friction_velocity=0.01))]
    fn regressor<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        friction: bool,
        armature: bool,
        friction_velocity: Real,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let cols = columns(friction, armature, friction_velocity)?;
        let (q, qd, qdd) = (self.joint_input(q, "q")?, self.joint_input(qd, "qd")?, self.joint_input(qdd, "qdd")?);
        let model = self.model();
        let (nq, np) = (model.nq, cols.count(model));
        self.map(py, [(&q, "q"), (&qd, "qd"), (&qdd, "qdd")], &[nq, np], batch::MODERATE, |m, d, [q, qd, qdd], o| {
            SCRATCH.with(|s| {
                let mut s = s.borrow_mut();
                let fits = matches!(s.as_ref(), Some((ws, w))
                    if w.shape() == (nq, np) && ws.fits(m));
                if !fits {
                    *s = Some((RegressorWorkspace::new(m), DMat::zeros(nq, np)));
                }
                let Some((ws, w)) = s.as_mut() else { return };
                ident::extended_regressor(m, d, ws, &cols, (q, qd, qdd), w, 0);
                for r in 0..nq {
                    for c in 0..np {
                        o[r * np + c] = w[(r, c)];
                    }
                }
            });
            Ok(())
        })
    }

    /// inertial_parameters() -> (10 nb,)
    ///
    /// The inertial parameters of every moving body, blocks of 10 in the order of `regressor`'s columns:
    /// `m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz` (kg, kg m, kg m^2; centre of mass `c`
    /// and inertia about the joint frame's origin, in the joint frame's axes).
    fn inertial_parameters<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        convert::vector_to_py(py, &regressor::inertial_parameters(self.model()))
    }

    /// with_inertial_parameters(pi) -> Robot
    ///
    /// A copy of the robot whose bodies have the inertial parameters `pi` (`(10 nb,)`, as
    /// `inertial_parameters()`). Each body is checked: mass > 0 and pseudo-inertia positive semidefinite,
    /// else `ModelError` naming the body. The copy pickles (its source robot's recipe plus the inertias).
    fn with_inertial_parameters(&self, pi: &Bound<'_, PyAny>) -> PyResult<Robot> {
        let snap = self.snapshot();
        let model = &*snap.model;
        let np = Columns::inertial(model);
        let pi = convert::batch(pi, "pi", &[np])?;
        if pi.batched {
            return Err(shape_err(format!("pi: expected shape ({np},), got a batch")));
        }
        let model = regressor::with_inertial_parameters(model, pi.as_slice()).py()?;
        Ok(Robot::from_parts(Arc::new(model), snap.recipe.clone()))
    }

    /// with_payload(mass, com, inertia=None, frame=None) -> Robot
    ///
    /// A copy of the robot carrying a rigid payload on `frame` (a name or index; default the end
    /// effector): `mass` (kg, > 0), centre of mass `com` (`(3,)`, m, in the frame's axes) and rotational
    /// inertia `inertia` about the centre of mass (`(3, 3)`, kg m^2, frame axes; default zero, a point
    /// mass). Its inertia is added to the body that carries the frame.
    #[pyo3(signature = (mass, com, inertia=None, frame=None))]
    fn with_payload(
        &self,
        mass: Real,
        com: &Bound<'_, PyAny>,
        inertia: Option<&Bound<'_, PyAny>>,
        frame: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Robot> {
        let f = self.frame_arg(frame)?;
        let c = fixed::<3>(com, "com", &[3])?;
        let i = match inertia.filter(|i| !i.is_none()) {
            Some(i) => fixed::<9>(i, "inertia", &[3, 3])?,
            None => [0.0; 9],
        };
        let inertia = Mat3::from_row_slice(&i);
        let snap = self.snapshot();
        let model = ident::with_payload(&snap.model, f, mass, Vec3::from_row_slice(&c), inertia).py()?;
        Ok(Robot::from_parts(Arc::new(model), snap.recipe.clone()))
    }
}

/// _base_parameters(robot, friction, armature, friction_velocity, samples, seed) -> dict
///
/// The base parameters (see `armkit.identification.base_parameters`): `names`, `independent` (column
/// indices), `map` (`(nbase, p)`), `columns` (the names of all `p` columns), `nominal` (`B p0`).
#[pyfunction]
#[pyo3(signature = (robot, friction=true, armature=false, friction_velocity=0.01, samples=200, seed=0))]
pub fn _base_parameters<'py>(
    py: Python<'py>,
    robot: &Robot,
    friction: bool,
    armature: bool,
    friction_velocity: Real,
    samples: usize,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let cols = columns(friction, armature, friction_velocity)?;
    let model = robot.model_arc();
    let base = py.detach(|| catch_panic(|| ident::base_parameters(&model, &cols, samples, seed).py()))?;
    let out = PyDict::new(py);
    out.set_item("names", base.names.clone())?;
    out.set_item("independent", base.independent.clone())?;
    out.set_item("map", matrix(py, &base.map))?;
    out.set_item("columns", cols.names(&model))?;
    out.set_item("nominal", convert::vector_to_py(py, &base.of(&cols.nominal(&model))))?;
    Ok(out)
}

/// A matrix as a new `(r, c)` array.
fn matrix<'py>(py: Python<'py>, m: &DMat) -> Bound<'py, PyArrayDyn<f64>> {
    let (r, c) = m.shape();
    let out = convert::output(py, Some(r), &[c]);
    // SAFETY: fresh array, not yet visible to Python.
    let buf = unsafe { convert::output_slice(&out) };
    for i in 0..r {
        for j in 0..c {
            buf[i * c + j] = m[(i, j)];
        }
    }
    out
}

/// _excitation(robot, duration, harmonics, base_frequency, seed, velocity_limits, acceleration_limits,
/// margin, iterations, friction) -> (JointTrajectory, dict)
///
/// The optimised Fourier excitation (see `armkit.identification.excitation`).
#[pyfunction]
#[pyo3(signature = (robot, duration, harmonics=5, base_frequency=None, seed=0, velocity_limits=None,
    acceleration_limits=None, margin=0.05, iterations=120, friction=true))]
pub fn _excitation<'py>(
    py: Python<'py>,
    robot: &Robot,
    duration: Real,
    harmonics: usize,
    base_frequency: Option<Real>,
    seed: u64,
    velocity_limits: Option<&Bound<'py, PyAny>>,
    acceleration_limits: Option<&Bound<'py, PyAny>>,
    margin: Real,
    iterations: usize,
    friction: bool,
) -> PyResult<(Py<PyJointTrajectory>, Bound<'py, PyDict>)> {
    let model = robot.model_arc();
    let nq = model.nq;
    let limits = |x: Option<&Bound<'py, PyAny>>, what: &str| -> PyResult<Option<Vec<Real>>> {
        let Some(x) = x.filter(|x| !x.is_none()) else { return Ok(None) };
        if let Ok(v) = x.extract::<Real>() {
            return Ok(Some(vec![v; nq]));
        }
        Ok(Some(fixed_vec(x, what, nq)?))
    };
    let mut opts = ExcitationOptions::new(duration);
    opts.harmonics = harmonics;
    opts.base_frequency = base_frequency;
    opts.seed = seed;
    opts.velocity_limits = limits(velocity_limits, "velocity_limits")?;
    opts.acceleration_limits = limits(acceleration_limits, "acceleration_limits")?;
    opts.margin = margin;
    opts.iterations = iterations;
    opts.columns = Columns { friction, ..Columns::default() };
    let ex = py.detach(|| {
        catch_panic(|| {
            let base = ident::base_parameters(&model, &opts.columns, 200, 0).py()?;
            ident::excitation::excitation_trajectory(&model, &base, &opts).py()
        })
    })?;
    let info = PyDict::new(py);
    let tr = &ex.trajectory;
    info.set_item("condition_number", ex.condition_number)?;
    info.set_item("base_frequency", tr.base_frequency)?;
    info.set_item("harmonics", tr.harmonics)?;
    info.set_item("q0", convert::vector_to_py(py, &tr.q0))?;
    info.set_item("a", matrix(py, &DMat::from_row_slice(nq, tr.harmonics, &tr.a)))?;
    info.set_item("b", matrix(py, &DMat::from_row_slice(nq, tr.harmonics, &tr.b)))?;
    let traj = Py::new(py, PyJointTrajectory::new(Arc::new(ex.trajectory)))?;
    Ok((traj, info))
}

/// A `(k,)` vector argument.
fn fixed_vec(obj: &Bound<'_, PyAny>, what: &str, k: usize) -> PyResult<Vec<Real>> {
    let b = convert::batch(obj, what, &[k])?;
    if b.batched {
        return Err(shape_err(format!("{what}: expected shape ({k},), got a batch")));
    }
    Ok(b.as_slice().to_vec())
}

/// _identify(robot, t, q, tau, qd, friction, armature, consistent, weights, cutoff, decimate,
/// friction_velocity, regularization) -> dict
///
/// The estimation (see `armkit.identification.identify`); the dict holds the identified `robot` and
/// every array of the result.
#[pyfunction]
#[pyo3(signature = (robot, t, q, tau, qd=None, friction=true, armature=false, consistent=true, weights=None,
    cutoff=None, decimate=None, friction_velocity=0.01, regularization=1e-6))]
pub fn _identify<'py>(
    py: Python<'py>,
    robot: &Robot,
    t: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
    tau: &Bound<'py, PyAny>,
    qd: Option<&Bound<'py, PyAny>>,
    friction: bool,
    armature: bool,
    consistent: bool,
    weights: Option<&Bound<'py, PyAny>>,
    cutoff: Option<Real>,
    decimate: Option<usize>,
    friction_velocity: Real,
    regularization: Real,
) -> PyResult<Bound<'py, PyDict>> {
    let snap = robot.snapshot();
    let model = snap.model.clone();
    let nq = model.nq;
    let (t, n) = table(t, "t", 1)?;
    let q = table_rows(q, "q", nq, n)?;
    let tau = table_rows(tau, "tau", nq, n)?;
    let qd = qd.filter(|x| !x.is_none()).map(|x| table_rows(x, "qd", nq, n)).transpose()?;
    let opts = IdentifyOptions {
        columns: columns(friction, armature, friction_velocity)?,
        consistent,
        weights: weights.filter(|w| !w.is_none()).map(|w| fixed_vec(w, "weights", nq)).transpose()?,
        cutoff,
        decimate,
        regularization,
    };
    let res = py.detach(|| catch_panic(|| ident::identify(&model, &t, &q, &tau, qd.as_deref(), &opts).py()))?;
    let out = PyDict::new(py);
    let v = |x: &[Real]| convert::vector_to_py(py, x);
    out.set_item("base_parameters", v(&res.base_parameters))?;
    out.set_item("std", v(&res.std))?;
    out.set_item("names", res.base.names.clone())?;
    out.set_item("map", matrix(py, &res.base.map))?;
    out.set_item("columns", opts.columns.names(&model))?;
    out.set_item("parameters", v(&res.parameters))?;
    out.set_item("friction", v(&res.friction))?;
    out.set_item("residual_rms", v(&res.residual_rms))?;
    out.set_item("weights", v(&res.weights))?;
    out.set_item("condition_number", res.condition_number)?;
    out.set_item("cutoff", res.cutoff)?;
    out.set_item("samples", res.samples)?;
    out.set_item("physical", res.physical)?;
    out.set_item("robot", Py::new(py, Robot::from_parts(Arc::new(res.model), snap.recipe.clone()))?)?;
    Ok(out)
}

/// _identify_payload(robot, t, q, wrench, frame=None, cutoff=10.0) -> dict
///
/// The payload estimate (see `armkit.identification.identify_payload`).
#[pyfunction]
#[pyo3(signature = (robot, t, q, wrench, frame=None, cutoff=10.0))]
pub fn _identify_payload<'py>(
    py: Python<'py>,
    robot: &Robot,
    t: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
    wrench: &Bound<'py, PyAny>,
    frame: Option<&Bound<'py, PyAny>>,
    cutoff: Real,
) -> PyResult<Bound<'py, PyDict>> {
    let f = robot.frame_arg(frame)?;
    let model: Arc<Model> = robot.model_arc();
    let (t, n) = table(t, "t", 1)?;
    let q = table_rows(q, "q", model.nq, n)?;
    let w = table_rows(wrench, "wrench", 6, n)?;
    let est = py.detach(|| catch_panic(|| ident::identify_payload(&model, f, &t, &q, &w, cutoff).py()))?;
    let out = PyDict::new(py);
    out.set_item("mass", est.mass)?;
    out.set_item("com", convert::vector_to_py(py, est.com.as_slice()))?;
    let i = est.inertia;
    out.set_item("inertia", matrix(py, &DMat::from_fn(3, 3, |r, c| i[(r, c)])))?;
    out.set_item("parameters", convert::vector_to_py(py, &est.parameters))?;
    out.set_item("std", convert::vector_to_py(py, &est.std))?;
    out.set_item("residual_rms", convert::vector_to_py(py, &est.residual_rms))?;
    out.set_item("frame", model.frames[f].name.clone())?;
    Ok(out)
}

/// _predict(robot, q, qd, qdd, friction_velocity=0.01) -> (nq,) or (n, nq)
///
/// The torques the robot's model predicts with its joint effects: `inverse_dynamics(q, qd, qdd) + D qd +
/// F tanh(qd / friction_velocity)` with the model's `damping` `D` and Coulomb `friction` `F`.
#[pyfunction]
#[pyo3(signature = (robot, q, qd, qdd, friction_velocity=0.01))]
pub fn _predict<'py>(
    py: Python<'py>,
    robot: &Robot,
    q: &Bound<'py, PyAny>,
    qd: &Bound<'py, PyAny>,
    qdd: &Bound<'py, PyAny>,
    friction_velocity: Real,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let cols = columns(true, false, friction_velocity)?;
    let (q, qd, qdd) = (robot.joint_input(q, "q")?, robot.joint_input(qd, "qd")?, robot.joint_input(qdd, "qdd")?);
    let nq = robot.model().nq;
    robot.map(py, [(&q, "q"), (&qd, "qd"), (&qdd, "qdd")], &[nq], batch::MODERATE, |m, d, [q, qd, qdd], o| {
        o.copy_from_slice(ident::predict(m, d, &cols, (q, qd, qdd)));
        Ok(())
    })
}

/// Registers the module functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_base_parameters, m)?)?;
    m.add_function(wrap_pyfunction!(_excitation, m)?)?;
    m.add_function(wrap_pyfunction!(_identify, m)?)?;
    m.add_function(wrap_pyfunction!(_identify_payload, m)?)?;
    m.add_function(wrap_pyfunction!(_predict, m)?)?;
    Ok(())
}
