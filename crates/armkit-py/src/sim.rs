//! `armkit.Simulation`: the core simulator from Python (a built-in controller runs with the GIL released;
//! a Python callable is called back at each control instant), its environment and sensor classes, and
//! the `Log` of a run.
//!
//! The environment and sensor are described by the plain Python classes of `armkit.sim` (`Plane`,
//! `ContactPoint`, `ForceTorqueSensor`, `Pulse`, `WrenchFunction`), read here by attribute. A run returns
//! an `armkit.sim.Log` (a picklable object of numpy arrays) built from the dict of [`log_dict`].

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use numpy::{PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyString};
use rayon::prelude::*;

use armkit::control::Controller;
use armkit::math::{Real, Vec3, Vec6};
use armkit::sim::{
    run_batch, BatchFailure, BatchOptions, ContactPoint, Disturbance, ForceTorqueSensor, Integrator, JointEffects, Log,
    LogContent, Phase, Plane, Pulse, SimOptions, Simulation,
};

use crate::control::PyController;
use crate::convert;
use crate::errors::{catch_panic, shape_err, to_py, to_py_at, value_err, IntoPyResult};
use crate::lock::{Busy, BusyGuard, Holder};
use crate::robot::Robot;
use crate::sim_callback::{self, CallableController, CallableWrench, ErrorSlot};
use crate::threads;

/// A simulated robot: the true model, its joint effects, environment and sensor, stepped at a fixed `dt`
/// with a controller in the loop (`run`, `run_batch`, `step`); see also `armkit.sim`'s module docstring.
///
/// Parameters:
///     robot: the `armkit.Robot` simulated (the true model; its armature, damping and friction apply).
///     dt: the fixed time step (s, > 0; default 1 ms).
///     integrator: "semi_implicit_euler" (the default: order 1, symplectic, implicit in the viscous joint
///         damping as MuJoCo's Euler is, (H + A + dt D) qdd = tau - h - D qd, so stiff stock-URDF damping
///         is stable at any dt), "euler" (explicit, order 1, gains energy: for comparisons), "rk4" (order 4,
///         accurate smooth free motion; explicit in the damping, so the wrong choice for stiff damping,
///         dt D / H_kk above about 2.8: the run then stops with a SimulationError that says so), "rk45"
///         (Dormand-Prince 5(4), adaptive sub-steps to rtol/atol inside each dt: the accuracy reference).
///         Every other force (gravity, Coriolis, friction, limits, contacts) is explicit in all of them.
///     contacts: a list of `armkit.sim.Plane` (the environment; default none).
///     contact_frames: frames (names or indices) or `armkit.sim.ContactPoint`s that touch the planes
///         (default: the end effector).
///     contact_radius: the radius (m) of the spheres on frames given by name or index (default 0).
///     sensor: an `armkit.sim.ForceTorqueSensor` (default none).
///     disturbances: `armkit.sim.Pulse` / `armkit.sim.WrenchFunction` wrenches on frames (default none).
///     control_every: the control period in steps (>= 1; zero-order hold in between).
///     rtol: rk45's relative tolerance (default 1e-10).
///     atol: rk45's absolute tolerance (default 1e-12).
///     damping: viscous joint damping (N m s/rad): a number or (nq,); default the robot's.
///     friction: Coulomb joint friction (N m): a number or (nq,); default the robot's.
///     friction_velocity: the Coulomb law's regularisation, -F tanh(qd / friction_velocity) (rad/s).
///     limits: whether position limits act as one-sided spring-dampers H_kk (w^2 d - 2 zeta w qd).
///     saturate: whether the commanded torques are clipped at the effort limits.
///     limit_time_constant: 1 / w of the limit spring-damper (s).
///     limit_damping_ratio: zeta of the limit spring-damper.
///     max_velocity: a speed (rad/s or m/s) above which the state counts as diverged.
#[pyclass(module = "armkit", name = "Simulation")]
pub struct PySimulation {
    /// The simulation behind lock.rs' try-only lock (a run holds it with the GIL released).
    inner: Busy<Simulation>,
    robot: Py<Robot>,
    /// Where Python wrench functions leave their exceptions.
    wrench_errors: ErrorSlot,
    last_log: Mutex<Option<Py<PyAny>>>,
}

/// Reads attribute `name` of `obj` as `T` (an `ArmkitError` naming it when missing or of the wrong type).
fn attr<'py, T: FromPyObjectOwned<'py>>(obj: &Bound<'py, PyAny>, name: &str, what: &str) -> PyResult<T> {
    let v = obj.getattr(name).map_err(|_| value_err(format!("{what}: has no attribute '{name}'")))?;
    v.extract::<T>().map_err(|_| value_err(format!("{what}.{name}: wrong type")))
}

/// Reads a fixed-size vector (a ShapeError naming `what`).
fn fixed(obj: &Bound<'_, PyAny>, what: &str, n: usize) -> PyResult<Vec<Real>> {
    let b = convert::batch(obj, what, &[n])?;
    if b.batched {
        return Err(shape_err(format!("{what}: expected shape ({n},)")));
    }
    Ok(b.as_slice().to_vec())
}

fn vec3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec3> {
    Ok(Vec3::from_column_slice(&fixed(obj, what, 3)?))
}

fn vec6(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec6> {
    Ok(Vec6::from_column_slice(&fixed(obj, what, 6)?))
}

/// A frame argument: a name, an index, or `None` (the end effector).
fn frame_of(robot: &Robot, obj: &Bound<'_, PyAny>) -> PyResult<usize> {
    if obj.is_none() {
        robot.frame_arg(None)
    } else {
        robot.frame_arg(Some(obj))
    }
}

fn plane(obj: &Bound<'_, PyAny>) -> PyResult<Plane> {
    let p = Plane {
        point: vec3(&obj.getattr("point")?, "Plane.point")?,
        normal: vec3(&obj.getattr("normal")?, "Plane.normal")?,
        stiffness: attr(obj, "stiffness", "Plane")?,
        damping: attr(obj, "damping", "Plane")?,
        friction: attr(obj, "friction", "Plane")?,
        exponent: obj.getattr("exponent").ok().map(|v| v.extract()).transpose()?.unwrap_or(1.0),
    };
    p.validated().py()
}

fn contact_point(robot: &Robot, obj: &Bound<'_, PyAny>, radius: Real) -> PyResult<ContactPoint> {
    if obj.is_instance_of::<PyString>() || obj.extract::<i64>().is_ok() {
        return Ok(ContactPoint { frame: frame_of(robot, obj)?, offset: Vec3::zeros(), radius });
    }
    let frame = frame_of(robot, &obj.getattr("frame")?)?;
    let offset = vec3(&obj.getattr("offset")?, "ContactPoint.offset")?;
    let radius: Real = attr(obj, "radius", "ContactPoint")?;
    Ok(ContactPoint { frame, offset, radius })
}

fn sensor(robot: &Robot, obj: &Bound<'_, PyAny>) -> PyResult<ForceTorqueSensor> {
    let frame = frame_of(robot, &obj.getattr("frame")?)?;
    let bias = vec6(&obj.getattr("bias")?, "ForceTorqueSensor.bias")?;
    let noise = obj.getattr("noise_std")?;
    let noise = if let Ok(s) = noise.extract::<Real>() {
        Vec6::repeat(s)
    } else {
        vec6(&noise, "ForceTorqueSensor.noise_std")?
    };
    let cutoff: Option<Real> = attr(obj, "cutoff_hz", "ForceTorqueSensor")?;
    let seed: u64 = attr(obj, "seed", "ForceTorqueSensor")?;
    let s = ForceTorqueSensor::new(frame).with(bias, noise, cutoff.unwrap_or(0.0), seed).py()?;
    // the tool it carries: (mass, com (3,), inertia (3, 3) about the centre of mass), sensor axes
    match obj.getattr("load").ok().filter(|l| !l.is_none()) {
        None => Ok(s),
        Some(load) => {
            let (mass, com, inertia): (Real, Bound<'_, PyAny>, Bound<'_, PyAny>) = load
                .extract()
                .map_err(|_| value_err("ForceTorqueSensor.load: expected (mass, com (3,), inertia (3, 3))"))?;
            let com = vec3(&com, "ForceTorqueSensor.load com")?;
            let i = convert::batch(&inertia, "ForceTorqueSensor.load inertia", &[3, 3])?;
            if i.batched {
                return Err(shape_err("ForceTorqueSensor.load inertia: expected (3, 3)"));
            }
            s.with_load(mass, com, armkit::math::Mat3::from_row_slice(i.as_slice())).py()
        }
    }
}

fn disturbance(robot: &Robot, obj: &Bound<'_, PyAny>, slot: &ErrorSlot) -> PyResult<Disturbance> {
    let frame = frame_of(robot, &obj.getattr("frame")?)?;
    if let Ok(f) = obj.getattr("fn") {
        if !f.is_callable() {
            return Err(value_err("WrenchFunction.fn: not callable"));
        }
        return Ok(Disturbance { frame, profile: Box::new(CallableWrench::new(f.unbind(), slot.clone())) });
    }
    let wrench = vec6(&obj.getattr("wrench")?, "Pulse.wrench")?;
    let start: Real = attr(obj, "start", "Pulse")?;
    let end: Real = attr(obj, "end", "Pulse")?;
    if !(start.is_finite() && end.is_finite() && end >= start) {
        return Err(value_err(format!("Pulse: needs finite start <= end, got {start}, {end}")));
    }
    Ok(Disturbance { frame, profile: Box::new(Pulse { wrench, start, end }) })
}

/// An optional per-joint override (`None`: the model's value).
fn per_joint(obj: Option<&Bound<'_, PyAny>>, nq: usize, what: &str, default: &[Real]) -> PyResult<Vec<Real>> {
    match obj {
        None => Ok(default.to_vec()),
        Some(o) if o.is_none() => Ok(default.to_vec()),
        Some(o) => {
            if let Ok(s) = o.extract::<Real>() {
                return Ok(vec![s; nq]);
            }
            fixed(o, what, nq)
        }
    }
}

/// The controller argument of a run.
enum Ctrl<'py> {
    None,
    BuiltIn(Bound<'py, PyController>),
    Callable(CallableController),
}

fn controller_arg<'py>(obj: Option<&Bound<'py, PyAny>>, nq: usize) -> PyResult<Ctrl<'py>> {
    match obj {
        None => Ok(Ctrl::None),
        Some(o) if o.is_none() => Ok(Ctrl::None),
        Some(o) => {
            if let Ok(c) = o.cast::<PyController>() {
                return Ok(Ctrl::BuiltIn(c.clone()));
            }
            if o.is_callable() {
                return Ok(Ctrl::Callable(CallableController::new(o.clone().unbind(), nq)));
            }
            Err(value_err(format!(
                "controller must be an armkit.control.Controller or a callable tau = f(t, q, qd, sensors), not {}",
                o.get_type().name()?
            )))
        }
    }
}

/// A controller of a run, borrowed from Python for the run's length.
enum Owned<'py> {
    BuiltIn(PyRef<'py, PyController>),
    Callable(CallableController),
}

/// A controller of a run, locked for it.
enum Held<'a> {
    Guard(crate::lock::BusyGuard<'a, crate::control::Law>),
    Callable(&'a mut CallableController),
}

/// The `(duration, controller)` pairs of a run: `phases` (a sequence of pairs), or the one pair
/// `(duration, controller)` (an `ArmkitError` for both or neither).
fn phase_items<'py>(
    duration: Option<Real>,
    controller: Option<Bound<'py, PyAny>>,
    phases: Option<Bound<'py, PyAny>>,
) -> PyResult<Vec<(Real, Option<Bound<'py, PyAny>>)>> {
    match (phases.filter(|p| !p.is_none()), duration) {
        (None, Some(d)) => Ok(vec![(d, controller)]),
        (None, None) => Err(value_err("run: give a duration or phases=[(duration, controller), ...]")),
        (Some(_), Some(_)) => Err(value_err("run: give either a duration (and a controller) or phases, not both")),
        (Some(p), None) => {
            if controller.as_ref().is_some_and(|c| !c.is_none()) {
                return Err(value_err("run: with phases, each phase names its controller (controller= must be None)"));
            }
            let items: Vec<Bound<'py, PyAny>> = p
                .try_iter()
                .map_err(|_| value_err("phases: expected a list of (duration, controller) pairs"))?
                .collect::<PyResult<_>>()?;
            if items.is_empty() {
                return Err(value_err("phases: expected at least one (duration, controller) pair"));
            }
            items
                .iter()
                .enumerate()
                .map(|(i, it)| {
                    let bad = || value_err(format!("phases[{i}]: expected a (duration, controller) pair"));
                    let pair: Vec<Bound<'py, PyAny>> = it.extract().map_err(|_| bad())?;
                    if pair.len() != 2 {
                        return Err(bad());
                    }
                    let d: Real = pair[0]
                        .extract()
                        .map_err(|_| value_err(format!("phases[{i}]: the duration must be a number")))?;
                    Ok((d, Some(pair[1].clone())))
                })
                .collect()
        }
    }
}

/// A period in steps (`record_every`, `control_every`): an integer >= 1 (an `ArmkitError` otherwise).
fn count_arg(n: i64, what: &str) -> PyResult<usize> {
    usize::try_from(n)
        .ok()
        .filter(|&n| n >= 1)
        .ok_or_else(|| value_err(format!("invalid {what}: {n} is not an integer >= 1")))
}

/// Whether this is Python's main thread (the only one its signal handlers run in).
fn is_main_thread(py: Python<'_>) -> bool {
    let check = || -> PyResult<bool> {
        let threading = py.import("threading")?;
        let main = threading.call_method0("main_thread")?.getattr("ident")?;
        main.eq(threading.call_method0("get_ident")?)
    };
    check().unwrap_or(false)
}

/// Python's pending signals (Ctrl-C): stores the exception their handler raised in `slot` and returns
/// true (the run then stops), false when there is none.
fn poll_signals(slot: &Mutex<Option<PyErr>>) -> bool {
    Python::attach(|py| match py.check_signals() {
        Ok(()) => false,
        Err(e) => {
            *slot.lock().unwrap_or_else(|p| p.into_inner()) = Some(e);
            true
        }
    })
}

/// The `B` controllers of a batch (a list of `B`, or one cloned `B` times; `None` entries run without
/// controller) and the error slots of the Python callables among them (empty: the batch may run in
/// parallel).
#[allow(clippy::type_complexity)]
fn batch_controllers(
    controller: Option<Bound<'_, PyAny>>,
    b: usize,
    nq: usize,
) -> PyResult<(Vec<Option<Box<dyn Controller>>>, Vec<ErrorSlot>)> {
    let mut slots = Vec::new();
    let mut one = |it: &Bound<'_, PyAny>| -> PyResult<Option<Box<dyn Controller>>> {
        Ok(match controller_arg(Some(it), nq)? {
            Ctrl::None => None,
            Ctrl::BuiltIn(c) => Some(c.borrow().lock()?.box_clone()),
            Ctrl::Callable(c) => {
                slots.push(c.error.clone());
                Some(Box::new(c))
            }
        })
    };
    let ctrls = match controller.filter(|o| !o.is_none()) {
        None => (0..b).map(|_| None).collect(),
        Some(o) if o.cast::<PyController>().is_err() && !o.is_callable() => {
            let items: Vec<Bound<'_, PyAny>> = o
                .extract()
                .map_err(|_| value_err("controller: expected a Controller, a callable or a list of B of them"))?;
            if items.len() != b {
                return Err(shape_err(format!("controller: a list of {} controllers for {b} runs", items.len())));
            }
            items.iter().map(&mut one).collect::<PyResult<Vec<_>>>()?
        }
        Some(o) => {
            let first = one(&o)?;
            (0..b).map(|_| first.as_ref().map(|c| dyn_clone::clone_box(&**c))).collect()
        }
    };
    Ok((ctrls, slots))
}

/// `armkit.sim.Log` (cached).
fn log_class(py: Python<'_>) -> PyResult<&Bound<'_, PyAny>> {
    static C: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    Ok(C.get_or_try_init(py, || -> PyResult<Py<PyAny>> { Ok(py.import("armkit.sim")?.getattr("Log")?.unbind()) })?
        .bind(py))
}

/// The arrays of `logs` (all with `shape`'s row count and widths), stacked on a leading axis when
/// `batched` (an empty batch gives arrays of leading length 0). A large batch is copied into numpy in
/// parallel with the GIL released.
pub fn log_dict<'py>(py: Python<'py>, logs: &[Log], batched: bool, shape: &Log) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let n = shape.rows;
    let (nq, nref, nerr) = (shape.nq, shape.nref, shape.nerr);
    let b = logs.len();
    type Get = dyn Fn(&Log) -> &[Real] + Sync;
    let put = |name: &str, get: &Get, item: &[usize]| -> PyResult<()> {
        let per: usize = item.iter().product::<usize>() * n;
        let mut dims: Vec<usize> = if batched { vec![b] } else { vec![] };
        dims.push(n);
        dims.extend_from_slice(item);
        // one copy, straight into the numpy buffer
        let a = convert::output_uninit(py, None, &[per * b]);
        // SAFETY: a fresh array, every element written below before Python sees it.
        let out = unsafe { convert::output_slice(&a) };
        if per > 0 {
            let copy = |(o, l): (&mut [Real], &Log)| o.copy_from_slice(&get(l)[..per]);
            if per * b > PARALLEL_COPY {
                py.detach(|| threads::install(|| out.par_chunks_mut(per).zip(logs.par_iter()).for_each(copy)));
            } else {
                out.chunks_mut(per).zip(logs.iter()).for_each(copy);
            }
        }
        d.set_item(name, a.reshape(dims)?)?;
        Ok(())
    };
    put("t", &|l| &l.t, &[])?;
    // the phase of each row, int64
    let phase = numpy::PyArray1::from_iter(py, logs.iter().flat_map(|l| l.phase[..n].iter().map(|&p| p as i64)));
    let dims: Vec<usize> = if batched { vec![b, n] } else { vec![n] };
    d.set_item("phase", phase.reshape(dims)?)?;
    put("q", &|l| &l.q, &[nq])?;
    put("qd", &|l| &l.qd, &[nq])?;
    // a state-only log (record="state") has nothing else
    if shape.content == LogContent::Full {
        put("qdd", &|l| &l.qdd, &[nq])?;
        put("tau_cmd", &|l| &l.tau_cmd, &[nq])?;
        put("tau", &|l| &l.tau, &[nq])?;
        put("ee_pose", &|l| &l.ee_pose, &[4, 4])?;
        put("ee_twist", &|l| &l.ee_twist, &[6])?;
        put("contact_wrench", &|l| &l.contact_wrench, &[6])?;
        put("ft", &|l| &l.ft, &[6])?;
        put("energy", &|l| &l.energy, &[])?;
        put("reference", &|l| &l.reference, &[nref])?;
        put("error", &|l| &l.error, &[nerr])?;
    }
    let cnt = |get: &dyn Fn(&Log) -> &[u64]| -> PyResult<Bound<'py, PyAny>> {
        let a = numpy::PyArray1::from_iter(py, logs.iter().flat_map(|l| get(l).iter().map(|&x| x as i64)));
        let dims: Vec<usize> = if batched { vec![b, nq] } else { vec![nq] };
        Ok(a.reshape(dims)?.into_any())
    };
    d.set_item("saturation_count", cnt(&|l| &l.saturation_count)?)?;
    d.set_item("limit_count", cnt(&|l| &l.limit_count)?)?;
    d.set_item("velocity_count", cnt(&|l| &l.velocity_count)?)?;
    Ok(d)
}

/// Above this many values, a batch log is copied into numpy on the thread pool.
const PARALLEL_COPY: usize = 1 << 16;

fn make_log<'py>(py: Python<'py>, logs: &[Log], batched: bool, shape: &Log) -> PyResult<Bound<'py, PyAny>> {
    let d = log_dict(py, logs, batched, shape)?;
    log_class(py)?.call1((d,))
}

impl PySimulation {
    /// The simulation, or an `ArmkitError` when it is running: in another thread, or in this one (a call
    /// from inside its own callback).
    fn lock(&self) -> PyResult<BusyGuard<'_, Simulation>> {
        // never waits (lock.rs): a caller holding the GIL must not wait for a run that may need it
        self.inner.try_acquire(|_| {}).map_err(|holder| {
            value_err(match holder {
                Holder::ThisThread => "this Simulation is running in this thread: its own callback cannot call it",
                Holder::OtherThread => "this Simulation is running in another thread",
            })
        })
    }

    /// The `SimulationError` of `e` with the log `log` attached (`e.log`) and the Python exception of a
    /// callback as `__cause__`; also stored as `last_log`.
    fn fail(
        &self,
        py: Python<'_>,
        e: armkit::Error,
        log: Option<&Log>,
        cause: Option<PyErr>,
        item: Option<usize>,
    ) -> PyErr {
        let err = match item {
            Some(i) => to_py_at(e, i),
            None => to_py(e),
        };
        if let Some(log) = log {
            if let Ok(l) = make_log(py, std::slice::from_ref(log), false, log) {
                let _ = err.value(py).setattr("log", &l);
                *self.last_log.lock().unwrap_or_else(|p| p.into_inner()) = Some(l.unbind());
            }
        }
        // KeyboardInterrupt, SystemExit (not an Exception) propagate as themselves
        if let Some(c) = cause.as_ref().filter(|c| !c.is_instance_of::<pyo3::exceptions::PyException>(py)) {
            return c.clone_ref(py);
        }
        if let Some(c) = cause {
            err.set_cause(py, Some(c));
        }
        err
    }

    fn cause(&self, callback: Option<&ErrorSlot>) -> Option<PyErr> {
        callback.and_then(sim_callback::take).or_else(|| sim_callback::take(&self.wrench_errors))
    }

    /// Resets to `(q0, qd0)` when either is given (missing `q0`: the current `q`; missing `qd0`: zero).
    fn start_state(
        &self,
        sim: &mut Simulation,
        q0: Option<&Bound<'_, PyAny>>,
        qd0: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let q0 = q0.filter(|o| !o.is_none());
        let qd0 = qd0.filter(|o| !o.is_none());
        if q0.is_none() && qd0.is_none() {
            return Ok(());
        }
        let nq = sim.model().nq;
        let q = match q0 {
            Some(o) => fixed(o, "q0", nq)?,
            None => sim.q().to_vec(),
        };
        let qd = match qd0 {
            Some(o) => fixed(o, "qd0", nq)?,
            None => vec![0.0; nq],
        };
        sim.reset(Some(&q), Some(&qd)).py()
    }
}

#[pymethods]
impl PySimulation {
    #[new]
    #[pyo3(signature = (robot, dt=1e-3, integrator="semi_implicit_euler", contacts=None, contact_frames=None,
        contact_radius=0.0, sensor=None, disturbances=None, control_every=1, rtol=1e-10, atol=1e-12,
        damping=None, friction=None, friction_velocity=0.01, limits=true, saturate=true,
        limit_time_constant=0.02, limit_damping_ratio=1.0, max_velocity=1e4))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        robot: Py<Robot>,
        dt: Real,
        integrator: &str,
        contacts: Option<Vec<Bound<'_, PyAny>>>,
        contact_frames: Option<Vec<Bound<'_, PyAny>>>,
        contact_radius: Real,
        sensor: Option<Bound<'_, PyAny>>,
        disturbances: Option<Vec<Bound<'_, PyAny>>>,
        control_every: i64,
        rtol: Real,
        atol: Real,
        damping: Option<Bound<'_, PyAny>>,
        friction: Option<Bound<'_, PyAny>>,
        friction_velocity: Real,
        limits: bool,
        saturate: bool,
        limit_time_constant: Real,
        limit_damping_ratio: Real,
        max_velocity: Real,
    ) -> PyResult<Self> {
        catch_panic(|| {
            let r = robot.bind(py).borrow();
            let model = r.model_arc();
            let nq = model.nq;
            let mut sim = Simulation::new(model.clone());
            let integrator: Integrator = integrator.parse().py()?;
            let control_every = count_arg(control_every, "control_every")?;
            sim.set_options(SimOptions { dt, integrator, rtol, atol, control_every, max_velocity }).py()?;
            sim.set_effects(JointEffects {
                damping: per_joint(damping.as_ref(), nq, "damping", &model.damping)?,
                friction: per_joint(friction.as_ref(), nq, "friction", &model.friction)?,
                friction_velocity,
                limits,
                limit_time_constant,
                limit_damping_ratio,
                saturate,
            })
            .py()?;
            let planes = contacts.unwrap_or_default().iter().map(plane).collect::<PyResult<Vec<_>>>()?;
            let points = match contact_frames {
                Some(f) => f.iter().map(|o| contact_point(&r, o, contact_radius)).collect::<PyResult<Vec<_>>>()?,
                None => vec![ContactPoint { frame: model.end_effector, offset: Vec3::zeros(), radius: contact_radius }],
            };
            sim.set_environment(planes, points).py()?;
            if let Some(s) = sensor.filter(|s| !s.is_none()) {
                sim.set_sensor(Some(self::sensor(&r, &s)?)).py()?;
            }
            let slot: ErrorSlot = Arc::new(Mutex::new(None));
            for d in disturbances.unwrap_or_default() {
                sim.add_disturbance(disturbance(&r, &d, &slot)?).py()?;
            }
            drop(r);
            Ok(PySimulation { inner: Busy::new(sim), robot, wrench_errors: slot, last_log: Mutex::new(None) })
        })
    }

    /// The simulated robot.
    #[getter]
    fn robot(&self, py: Python<'_>) -> Py<Robot> {
        self.robot.clone_ref(py)
    }

    /// Number of coordinates.
    #[getter]
    fn nq(&self) -> PyResult<usize> {
        Ok(self.lock()?.model().nq)
    }

    /// The time step (s).
    #[getter]
    fn dt(&self) -> PyResult<Real> {
        Ok(self.lock()?.options().dt)
    }

    /// The integrator's name.
    #[getter]
    fn integrator(&self) -> PyResult<&'static str> {
        Ok(self.lock()?.options().integrator.name())
    }

    /// Time (s); settable.
    #[getter]
    fn get_t(&self) -> PyResult<Real> {
        Ok(self.lock()?.t())
    }
    #[setter]
    fn set_t(&self, t: Real) -> PyResult<()> {
        self.lock()?.set_t(t).py()
    }

    /// Joint positions `(nq,)`; settable.
    #[getter]
    fn get_q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        Ok(convert::vector_to_py(py, self.lock()?.q()))
    }
    #[setter]
    fn set_q(&self, q: &Bound<'_, PyAny>) -> PyResult<()> {
        let mut s = self.lock()?;
        let nq = s.model().nq;
        s.set_q(&fixed(q, "q", nq)?).py()
    }

    /// Joint velocities `(nq,)`; settable.
    #[getter]
    fn get_qd<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        Ok(convert::vector_to_py(py, self.lock()?.qd()))
    }
    #[setter]
    fn set_qd(&self, qd: &Bound<'_, PyAny>) -> PyResult<()> {
        let mut s = self.lock()?;
        let nq = s.model().nq;
        s.set_qd(&fixed(qd, "qd", nq)?).py()
    }

    /// The acceleration at the start of the last step `(nq,)`.
    #[getter]
    fn qdd<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        Ok(convert::vector_to_py(py, self.lock()?.qdd()))
    }

    /// The torques applied in the last step (after saturation) `(nq,)`.
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        Ok(convert::vector_to_py(py, self.lock()?.tau()))
    }

    /// The sensor reading of the last step `(6,)` (sensor frame), or `None` without sensor.
    #[getter]
    fn ft<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArrayDyn<f64>>>> {
        Ok(self.lock()?.sensors().ft.map(|r| convert::vector_to_py(py, r.wrench.as_slice())))
    }

    /// The environment's wrench on the robot in the last step `(6,)`, world axes, about the ee origin.
    #[getter]
    fn contact_wrench<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        Ok(convert::vector_to_py(py, self.lock()?.contact_wrench().as_slice()))
    }

    /// Steps since the last reset.
    #[getter]
    fn steps(&self) -> PyResult<u64> {
        Ok(self.lock()?.steps())
    }

    /// The log of the last run, also of one that failed (`None` before the first run).
    #[getter]
    fn last_log(&self, py: Python<'_>) -> Option<Py<PyAny>> {
        self.last_log.lock().unwrap_or_else(|p| p.into_inner()).as_ref().map(|l| l.clone_ref(py))
    }

    /// reset(q0=None, qd0=None): back to t = 0 at `q0` (default neutral) and `qd0` (default zero).
    #[pyo3(signature = (q0=None, qd0=None))]
    fn reset(&self, q0: Option<Bound<'_, PyAny>>, qd0: Option<Bound<'_, PyAny>>) -> PyResult<()> {
        catch_panic(|| {
            let mut s = self.lock()?;
            let nq = s.model().nq;
            let q = q0.filter(|o| !o.is_none()).map(|o| fixed(&o, "q0", nq)).transpose()?;
            let qd = qd0.filter(|o| !o.is_none()).map(|o| fixed(&o, "qd0", nq)).transpose()?;
            s.reset(q.as_deref(), qd.as_deref()).py()
        })
    }

    /// step(tau): one step of `dt` with the commanded torques `tau (nq,)` (saturated when enabled).
    fn step(&self, py: Python<'_>, tau: &Bound<'_, PyAny>) -> PyResult<()> {
        catch_panic(|| {
            let mut s = self.lock()?;
            let nq = s.model().nq;
            let b = convert::batch(tau, "tau", &[nq])?;
            if b.batched {
                return Err(shape_err(format!("tau: expected shape ({nq},)")));
            }
            match s.step(b.as_slice()) {
                Ok(()) => Ok(()),
                Err(e) => {
                    drop(s);
                    Err(self.fail(py, e, None, self.cause(None), None))
                }
            }
        })
    }

    /// run(duration=None, controller=None, q0=None, qd0=None, record_every=1, record="full", phases=None)
    /// -> armkit.sim.Log (`record="state"`: the log holds only `t`, `q`, `qd`, `phase` and the counts, what
    /// `mujoco.rollout` records; `phases=[(duration, controller), ...]` instead of `duration, controller`:
    /// the phases back to back, one clock, one log with `log.phase`)
    #[pyo3(signature = (duration=None, controller=None, q0=None, qd0=None, record_every=1, record="full",
        phases=None))]
    #[allow(clippy::too_many_arguments)]
    fn run<'py>(
        &self,
        py: Python<'py>,
        duration: Option<Real>,
        controller: Option<Bound<'py, PyAny>>,
        q0: Option<Bound<'py, PyAny>>,
        qd0: Option<Bound<'py, PyAny>>,
        record_every: i64,
        record: &str,
        phases: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        catch_panic(|| {
            let content: LogContent = record.parse().py()?;
            let record_every = count_arg(record_every, "record_every")?;
            let items = phase_items(duration, controller, phases)?;
            let mut guard = self.lock()?;
            let sim = &mut *guard;
            let nq = sim.model().nq;
            // the distinct controllers (by identity) and each phase's index into them
            let mut objects: Vec<Bound<'py, PyAny>> = Vec::new();
            let mut owned: Vec<Owned<'py>> = Vec::new();
            let mut plan: Vec<Phase> = Vec::with_capacity(items.len());
            for (d, c) in &items {
                let steps = sim.steps_for(*d).py()?;
                let index = match c.as_ref().filter(|o| !o.is_none()) {
                    None => None,
                    Some(o) => Some(match objects.iter().position(|x| x.is(o)) {
                        Some(i) => i,
                        None => {
                            owned.push(match controller_arg(Some(o), nq)? {
                                Ctrl::BuiltIn(b) => Owned::BuiltIn(b.borrow()),
                                Ctrl::Callable(f) => Owned::Callable(f),
                                Ctrl::None => unreachable!("None filtered above"),
                            });
                            objects.push(o.clone());
                            owned.len() - 1
                        }
                    }),
                };
                plan.push(Phase { steps, controller: index });
            }
            self.start_state(sim, q0.as_ref(), qd0.as_ref())?;
            let python = owned.iter().any(|o| matches!(o, Owned::Callable(_)));
            let slots: Vec<ErrorSlot> = owned
                .iter()
                .filter_map(|o| match o {
                    Owned::Callable(c) => Some(c.error.clone()),
                    Owned::BuiltIn(_) => None,
                })
                .collect();
            let mut held: Vec<Held<'_>> = Vec::with_capacity(owned.len());
            for o in owned.iter_mut() {
                held.push(match o {
                    Owned::BuiltIn(b) => Held::Guard(b.lock()?),
                    Owned::Callable(c) => Held::Callable(c),
                });
            }
            let mut ctrls: Vec<&mut dyn Controller> = held
                .iter_mut()
                .map(|h| -> &mut dyn Controller {
                    match h {
                        Held::Guard(g) => &mut ***g,
                        Held::Callable(c) => &mut **c,
                    }
                })
                .collect();
            let views: Vec<&dyn Controller> = ctrls.iter().map(|c| &**c as &dyn Controller).collect();
            let mut log = sim.new_phase_log(&plan, &views, record_every, content).py()?;
            drop(views);
            let interrupted: Mutex<Option<PyErr>> = Mutex::new(None);
            // signals reach Python's main thread only: other threads do not poll (nor take the GIL)
            let main = is_main_thread(py);
            let poll = || main && poll_signals(&interrupted);
            let result = if python {
                // a Python controller needs the GIL at every call
                sim.run_phases_into(&mut log, &plan, &mut ctrls, record_every, Some(&poll))
            } else {
                py.detach(|| sim.run_phases_into(&mut log, &plan, &mut ctrls, record_every, Some(&poll)))
            };
            drop(ctrls);
            drop(held);
            drop(guard);
            if let Some(e) = interrupted.lock().unwrap_or_else(|p| p.into_inner()).take() {
                return Err(e);
            }
            match result {
                Ok(()) => {
                    let l = make_log(py, std::slice::from_ref(&log), false, &log)?;
                    *self.last_log.lock().unwrap_or_else(|p| p.into_inner()) = Some(l.clone().unbind());
                    Ok(l)
                }
                Err(e) => {
                    let cause = slots.iter().find_map(sim_callback::take).or_else(|| self.cause(None));
                    Err(self.fail(py, e, Some(&log), cause, None))
                }
            }
        })
    }

    /// run_batch(duration, q0, qd0=None, controller=None, record_every=1, record="full") -> armkit.sim.Log
    /// with a leading axis B (`record` as in `run`; controllers of different widths: NaN-padded to the
    /// widest)
    #[pyo3(signature = (duration, q0, qd0=None, controller=None, record_every=1, record="full"))]
    #[allow(clippy::too_many_arguments)]
    fn run_batch<'py>(
        &self,
        py: Python<'py>,
        duration: Real,
        q0: Bound<'py, PyAny>,
        qd0: Option<Bound<'py, PyAny>>,
        controller: Option<Bound<'py, PyAny>>,
        record_every: i64,
        record: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        catch_panic(|| {
            let content: LogContent = record.parse().py()?;
            let record_every = count_arg(record_every, "record_every")?;
            let base = self.lock()?.clone();
            let nq = base.model().nq;
            let q0 = convert::batch(&q0, "q0", &[nq])?;
            if !q0.batched {
                return Err(shape_err(format!("q0: expected shape (B, {nq})")));
            }
            let b = q0.n;
            let qd0 = qd0.filter(|o| !o.is_none()).map(|o| convert::batch(&o, "qd0", &[nq])).transpose()?;
            if let Some(qd) = &qd0 {
                if !qd.batched || qd.n != b {
                    return Err(shape_err(format!("qd0: expected shape ({b}, {nq})")));
                }
            }
            let (mut ctrls, slots) = batch_controllers(controller, b, nq)?;
            let options = BatchOptions {
                steps: base.steps_for(duration).py()?,
                record_every,
                content,
                parallel: slots.is_empty(),
            };
            let (q0s, qd0s) = (q0.as_slice(), qd0.as_ref().map(|x| x.as_slice()));
            let interrupted: Mutex<Option<PyErr>> = Mutex::new(None);
            let main = is_main_thread(py);
            let result = if options.parallel {
                // the runs on the pool; this thread watches for Ctrl-C meanwhile
                let stop = AtomicBool::new(false);
                let poll = || stop.load(Ordering::Relaxed);
                // `done` is set before the unpark: `is_finished` turns true only once the worker thread has
                // exited, after its unpark, so waiting on it alone could miss the wake-up and sleep a whole
                // period; `is_finished` still ends the wait if the worker panicked before setting `done`
                let done = AtomicBool::new(false);
                py.detach(|| {
                    std::thread::scope(|scope| {
                        let me = std::thread::current();
                        let (base, ctrls, poll, done) = (&base, &mut ctrls, &poll, &done);
                        let worker = scope.spawn(move || {
                            let r = threads::install(|| run_batch(base, q0s, qd0s, ctrls, options, Some(poll)));
                            done.store(true, Ordering::Release);
                            me.unpark();
                            r
                        });
                        let running = || !done.load(Ordering::Acquire) && !worker.is_finished();
                        while running() {
                            std::thread::park_timeout(std::time::Duration::from_millis(50));
                            if running() && main && poll_signals(&interrupted) {
                                stop.store(true, Ordering::Relaxed);
                            }
                        }
                        worker.join().unwrap_or_else(|p| std::panic::resume_unwind(p))
                    })
                })
            } else {
                // Python controllers need the GIL at every call: one run after the other
                let poll = || main && poll_signals(&interrupted);
                run_batch(&base, q0s, qd0s, &mut ctrls, options, Some(&poll))
            };
            if let Some(e) = interrupted.lock().unwrap_or_else(|p| p.into_inner()).take() {
                return Err(e);
            }
            match result {
                Ok(logs) => {
                    let mut shape = match logs.first() {
                        Some(l) => l.empty_like(),
                        None => {
                            let views: Vec<&dyn Controller> = ctrls.iter().filter_map(|c| c.as_deref()).collect();
                            let one: Vec<Phase> =
                                (0..views.len()).map(|i| Phase { steps: 0, controller: Some(i) }).collect();
                            base.new_phase_log(&one, &views, record_every, content).py()?
                        }
                    };
                    shape.rows = options.steps.div_ceil(record_every.max(1));
                    make_log(py, &logs, true, &shape)
                }
                Err(failed) => {
                    let BatchFailure { index, error, log } = *failed;
                    let cause = slots.iter().find_map(sim_callback::take).or_else(|| self.cause(None));
                    Err(self.fail(py, error, Some(&log), cause, Some(index)))
                }
            }
        })
    }

    fn __repr__(&self) -> PyResult<String> {
        let s = self.lock()?;
        Ok(format!(
            "Simulation({} nq={}, dt={}, integrator='{}', t={})",
            s.model().name,
            s.model().nq,
            s.options().dt,
            s.options().integrator.name(),
            s.t()
        ))
    }
}

/// Registers the simulation classes on `armkit._core`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySimulation>()?;
    Ok(())
}
