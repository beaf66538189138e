//! The `armkit.Robot` class: a shared immutable model plus a scratch `Data` for single calls, and its
//! kinematics methods. Dynamics and inverse kinematics add their methods in their own `#[pymethods]`
//! blocks (`dynamics.rs`, `ik.rs`) with the helpers of the `impl Robot` block below.

use std::sync::{Arc, Mutex, RwLock, TryLockError};

use numpy::PyArrayDyn;
use pyo3::exceptions::{PyFileNotFoundError, PyIndexError, PyTypeError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyFloat, PyInt, PyString};

use armkit::algo::{self, Euler, Reference};
use armkit::math::{Mat3, Real, Vec3};
use armkit::model::{DhConvention, DhRow, JointProperty};
use armkit::{Data, Model};

use crate::batch::{self, In, Out};
use crate::convert::{self, Batch};
use crate::errors::{to_py, value_err, IntoPyResult, ModelError};

/// A robot: an immutable kinematic/dynamic model (shared, `Arc`) and a scratch `Data` for single calls.
///
/// Every method accepts a configuration `q` of shape `(nq,)` or a batch `(n, nq)` and returns results
/// with the same leading axis. Frames are named by string (see `frame_names`), by index, or `None` for
/// the end effector.
///
/// Threads share a robot safely: every method takes `&self`. The model is copy-on-write: a mutation
/// (`add_frame`, `end_effector = ...`, `gravity = ...`) builds a new model and swaps it in; a call that is
/// already running (a batch with the GIL released) finishes on the model it started with, later calls
/// see the new one. Mutations only ever append frames, so frame indices stay valid across swaps.
#[pyclass(module = "armkit", name = "Robot")]
pub struct Robot {
    /// The current model and its frame lookup (swapped whole by a mutation).
    current: RwLock<Arc<Snapshot>>,
    /// Snapshots replaced while other calls were running: kept alive until no `&self` borrow can remain
    /// (see [`Robot::model`]), i.e. until the next mutation that finds the robot otherwise unborrowed.
    retired: Mutex<Vec<Arc<Snapshot>>>,
    /// Serialises mutations (two concurrent `add_frame` calls must not lose one another's frame).
    writer: Mutex<()>,
    data: Mutex<Data>,
}

/// One version of a robot's model with the recipe that re-creates it (for pickling).
pub(crate) struct Snapshot {
    pub(crate) model: Arc<Model>,
    pub(crate) recipe: Option<Recipe>,
}

impl Snapshot {
    fn new(model: Arc<Model>, recipe: Option<Recipe>) -> Arc<Self> {
        Arc::new(Snapshot { model, recipe })
    }
}

/// Where a robot's model came from.
///
/// Pickling re-creates a robot from its source plus the mutations applied since, rather than from a
/// serialised `Model`: the builder is deterministic, so the rebuilt model is bit-identical; the pickle
/// does not depend on `Model`'s private layout (which grows with the core, and a hand-written serialiser
/// would silently drop any field it forgot); and the source is what a user can read and trust (a URDF,
/// a DH table, an embedded name). The cost is a re-parse on unpickling (a 20,000-link URDF: about 0.3 s).
#[derive(Clone)]
pub enum Source {
    /// `Robot.from_urdf(xml, base, tip)` (the XML text, shared between versions), with the file it was
    /// read from (`None` for XML text) and the ROS package folders its meshes name (`(name, folder)`).
    Urdf {
        xml: Arc<str>,
        base: Option<String>,
        tip: Option<String>,
        path: Option<String>,
        packages: Arc<Vec<(String, String)>>,
    },
    /// `Robot.from_dh(rows, convention, name)` (the parsed rows).
    Dh { rows: Arc<Vec<DhRow>>, convention: DhConvention, name: String },
    /// `load_model(name)`.
    Embedded(String),
}

/// A robot's source and the recorded mutations that are not visible in the model's own fields
/// (`add_frame` calls, in order). The end effector, gravity, armature, damping and friction are read
/// from the model when pickling.
#[derive(Clone)]
pub(crate) struct Recipe {
    pub(crate) source: Source,
    /// `(name, parent, parent_from_frame as 16 row-major floats)` of every `add_frame`.
    pub(crate) frames: Vec<(String, String, [f64; 16])>,
}

/// Helpers for the `#[pymethods]` blocks of every binding file.
impl Robot {
    /// Sets a per-joint property from a Python argument (see [`Robot::joint_values`]), copy-on-write.
    fn set_property(&self, property: JointProperty, x: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = self.joint_values(x, property.name(), self.model().joint_property(property))?;
        self.update_model_shared(|m| m.set_joint_property(property, &v))
    }

    /// A robot owning `model`, without a known source (such a robot cannot be pickled; see
    /// [`Robot::with_source`]).
    pub fn new(model: Model) -> Self {
        Robot::from_parts(Arc::new(model), None)
    }

    /// A robot owning `model`, built from `source` (re-created from it when unpickled).
    pub fn with_source(model: Model, source: Source) -> Self {
        Robot::from_parts(Arc::new(model), Some(Recipe { source, frames: Vec::new() }))
    }

    pub(crate) fn from_parts(model: Arc<Model>, recipe: Option<Recipe>) -> Self {
        let data = Mutex::new(Data::new(&model));
        Robot {
            current: RwLock::new(Snapshot::new(model, recipe)),
            retired: Mutex::new(Vec::new()),
            writer: Mutex::new(()),
            data,
        }
    }

    pub(crate) fn snapshot(&self) -> Arc<Snapshot> {
        self.current.read().unwrap_or_else(|e| e.into_inner()).clone()
    }

    /// The model (the current version; a concurrent mutation swaps in a new one for later calls, and the
    /// one returned here stays valid for as long as `self` is borrowed).
    #[inline]
    pub fn model(&self) -> &Model {
        let guard = self.current.read().unwrap_or_else(|e| e.into_inner());
        let ptr: *const Model = Arc::as_ptr(&guard.model);
        // SAFETY: the `Arc<Snapshot>` that owns this model is either current or, once replaced, moved
        // into `self.retired`; `retired` is only emptied through `&mut Robot` (no `&self` borrow, hence
        // no reference returned here, can be alive then: the borrow checker in Rust, pyo3's borrow flag
        // across Python threads) or by dropping the robot. So the model outlives the `&self` borrow.
        unsafe { &*ptr }
    }

    /// A shared handle on the model (for work that outlives the call, e.g. a simulator). Later
    /// mutations of the robot do not affect it.
    pub fn model_arc(&self) -> Arc<Model> {
        self.snapshot().model.clone()
    }

    /// Runs `f` on the robot's scratch `Data` (refitted to the current model if a mutation changed its
    /// sizes); when another thread holds it, on a fresh one.
    pub fn with_data<R>(&self, f: impl FnOnce(&mut Data) -> R) -> R {
        let model = self.model();
        match self.data.try_lock() {
            Ok(mut guard) => {
                if !guard.fits(model) {
                    *guard = Data::new(model);
                }
                f(&mut guard)
            }
            Err(TryLockError::WouldBlock) => f(&mut Data::new(model)),
            Err(TryLockError::Poisoned(p)) => {
                // a panic left the Data half-written: start from a clean one
                let mut guard = p.into_inner();
                *guard = Data::new(model);
                self.data.clear_poison();
                f(&mut guard)
            }
        }
    }

    /// Applies `change` to a copy of the model and makes the copy current (copy-on-write). Calls running
    /// meanwhile keep the model they started with. `change` must only append frames (indices stay valid).
    pub fn update_model<R>(slf: &Bound<'_, Self>, change: impl FnOnce(&mut Model) -> armkit::Result<R>) -> PyResult<R> {
        // no other borrow of the robot (no call running in any thread): free the retired versions
        let me = Robot::collect(slf)?;
        me.update_model_shared(change)
    }

    /// Frees the retired model versions when no call holds the robot (no borrow in any thread), then
    /// borrows it.
    fn collect<'py>(slf: &Bound<'py, Self>) -> PyResult<PyRef<'py, Self>> {
        if let Ok(mut me) = slf.try_borrow_mut() {
            me.retired.get_mut().unwrap_or_else(|e| e.into_inner()).clear();
        }
        slf.try_borrow().map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
    }

    /// [`Robot::update_model`] through a shared reference (retired versions are kept until a later
    /// exclusive access).
    ///
    /// Pickling keeps the end effector, gravity and `add_frame` calls; a binding that adds another kind of
    /// mutation must record it in the robot's recipe (`robot.rs`) or it is lost in a pickle round trip.
    pub fn update_model_shared<R>(&self, change: impl FnOnce(&mut Model) -> armkit::Result<R>) -> PyResult<R> {
        self.update(|m, _| change(m))
    }

    pub(crate) fn update<R>(
        &self,
        change: impl FnOnce(&mut Model, &mut Option<Recipe>) -> armkit::Result<R>,
    ) -> PyResult<R> {
        let _writer = self.writer.lock().unwrap_or_else(|e| e.into_inner());
        let old = self.snapshot();
        let mut model: Model = (*old.model).clone();
        let mut recipe = old.recipe.clone();
        let r = change(&mut model, &mut recipe).py()?;
        let new = Snapshot::new(Arc::new(model), recipe);
        let replaced = std::mem::replace(&mut *self.current.write().unwrap_or_else(|e| e.into_inner()), new);
        self.retired.lock().unwrap_or_else(|e| e.into_inner()).push(replaced);
        Ok(r)
    }

    /// The frame index named by a Python `frame` argument: `None` (the end effector), a name, or an
    /// index (negative counts from the end). The one frame reader: an unknown name is an
    /// `armkit.UnknownNameError`, an index out of range an `IndexError`, another type a `TypeError`.
    pub fn frame_arg(&self, frame: Option<&Bound<'_, PyAny>>) -> PyResult<usize> {
        frame_index_in(self.model(), frame)
    }

    /// Reads a joint-space input (`q`, `qd`, `qdd`, `tau`): shape `(nq,)` or `(n, nq)`, finite.
    pub fn joint_input<'py>(&self, x: &Bound<'py, PyAny>, what: &str) -> PyResult<Batch<'py>> {
        convert::batch(x, what, &[self.model().nq])
    }

    /// Reads one joint-space vector `(nq,)` (a batch is refused) into a `Vec`.
    pub fn joint_vector(&self, x: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<Real>> {
        convert::single_vec(x, what, &[self.model().nq])
    }

    /// Reads a per-joint property argument: a number (every joint), an `(nq,)` array, or a dict
    /// `{joint name: value}` (the joints not named keep `current`). Range checks are the core's.
    fn joint_values(&self, x: &Bound<'_, PyAny>, what: &str, current: &[Real]) -> PyResult<Vec<Real>> {
        let m = self.model();
        if let Ok(d) = x.cast::<PyDict>() {
            let mut v = current.to_vec();
            for (k, val) in d.iter() {
                let name: String =
                    k.extract().map_err(|_| PyTypeError::new_err(format!("{what}: dict keys must be joint names")))?;
                v[m.coord_index(&name).py()?] = convert::single(&val, what, &[])?.as_slice()[0];
            }
            return Ok(v);
        }
        if x.is_instance_of::<PyFloat>() || x.is_instance_of::<PyInt>() {
            return Ok(vec![convert::single(x, what, &[])?.as_slice()[0]; m.nq]);
        }
        self.joint_vector(x, what)
    }

    /// Evaluates `f` over the items of joint-space inputs `xs` (see [`batch::run`]) into one new output
    /// array of item shape `item_shape`, batched when any input is. The output is not initialised: `f`
    /// writes every scalar of its item (the per-call path saves the zeroing).
    pub fn map<'py, const K: usize, F>(
        &self,
        py: Python<'py>,
        xs: [(&Batch<'py>, &str); K],
        item_shape: &[usize],
        min_parallel: usize,
        f: F,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>>
    where
        F: Fn(&Model, &mut Data, [&[f64]; K], &mut [f64]) -> armkit::Result<()> + Sync,
    {
        self.map_impl(py, xs, item_shape, min_parallel, false, f)
    }

    /// [`Robot::map`] for a quantity whose infinity is a right answer (a condition number at a
    /// singularity): only NaN outputs are refused.
    pub fn map_allowing_infinity<'py, const K: usize, F>(
        &self,
        py: Python<'py>,
        xs: [(&Batch<'py>, &str); K],
        item_shape: &[usize],
        min_parallel: usize,
        f: F,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>>
    where
        F: Fn(&Model, &mut Data, [&[f64]; K], &mut [f64]) -> armkit::Result<()> + Sync,
    {
        self.map_impl(py, xs, item_shape, min_parallel, true, f)
    }

    fn map_impl<'py, const K: usize, F>(
        &self,
        py: Python<'py>,
        xs: [(&Batch<'py>, &str); K],
        item_shape: &[usize],
        min_parallel: usize,
        allow_infinity: bool,
        f: F,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>>
    where
        F: Fn(&Model, &mut Data, [&[f64]; K], &mut [f64]) -> armkit::Result<()> + Sync,
    {
        let (n, batched) = convert::common_batch(&xs)?;
        let out = convert::array(py, batched.then_some(n), item_shape, false)?;
        let stride: usize = item_shape.iter().product();
        // SAFETY: `out` is fresh and not yet visible to Python.
        let buf = unsafe { convert::output_slice(&out) };
        let ins: [In<'_>; K] = std::array::from_fn(|k| In::of(xs[k].0));
        batch::run(py, self, n, ins, [Out::of(buf, stride)], min_parallel, |m, d, x, [o]| f(m, d, x, o))?;
        // the one place results are written: finite inputs must give finite outputs
        if allow_infinity {
            if let Some(i) = buf.iter().position(|v| v.is_nan()) {
                let at = if batched { format!(" at batch item {}", i / stride.max(1)) } else { String::new() };
                return Err(crate::errors::non_finite_err(format!(
                    "the result is NaN{at} although every input is finite"
                )));
            }
        } else {
            convert::check_finite_output("the result", buf, stride, batched)?;
        }
        Ok(out)
    }
}

impl batch::Evaluator for Robot {
    fn model(&self) -> &Model {
        Robot::model(self)
    }

    fn with_data<R>(&self, f: impl FnOnce(&mut Data) -> R) -> R {
        Robot::with_data(self, f)
    }
}

/// The frame named by `frame` in `model` (see [`Robot::frame_arg`]).
pub fn frame_index_in(model: &Model, frame: Option<&Bound<'_, PyAny>>) -> PyResult<usize> {
    let Some(frame) = frame.filter(|f| !f.is_none()) else { return Ok(model.end_effector) };
    if let Ok(s) = frame.cast::<PyString>() {
        // (`to_cow`: `to_str` is not in the stable ABI before Python 3.10)
        return model.frame_index(&s.to_cow()?).py();
    }
    if let Ok(i) = frame.extract::<i64>() {
        let n = model.frames.len() as i64;
        let k = if i < 0 { i + n } else { i };
        if (0..n).contains(&k) {
            return Ok(k as usize);
        }
        return Err(PyIndexError::new_err(format!("frame index {i} out of range for {n} frames")));
    }
    Err(PyTypeError::new_err(format!(
        "frame must be a frame name (str), an index (int) or None, not {}",
        frame.get_type().name()?
    )))
}

/// A `reference=` argument: `"world"` (default), `"local"` or `"spatial"`, as a typed argument.
///
/// Extraction compares the string object with the interned `"world"`, `"local"`, `"spatial"` first (a
/// literal in Python code is that same object), so the common case reads no text.
pub struct RefArg(pub Reference);

impl<'py> FromPyObject<'_, 'py> for RefArg {
    type Error = PyErr;

    fn extract(obj: Borrowed<'_, 'py, PyAny>) -> PyResult<Self> {
        static NAMES: PyOnceLock<[Py<PyString>; 3]> = PyOnceLock::new();
        let py = obj.py();
        let names = NAMES.get_or_init(py, || ["world", "local", "spatial"].map(|n| PyString::intern(py, n).unbind()));
        const KINDS: [Reference; 3] = [Reference::World, Reference::Local, Reference::Spatial];
        if let Some(k) = names.iter().position(|n| n.as_ptr() == obj.as_ptr()) {
            return Ok(RefArg(KINDS[k]));
        }
        let s = obj.cast::<PyString>().map_err(|_| PyTypeError::new_err("reference must be a str"))?;
        Ok(RefArg(s.to_cow()?.parse::<Reference>().py()?))
    }
}

/// A `reference=` argument given as text (for the methods that take a `&str`).
pub fn reference_arg(s: &str) -> PyResult<Reference> {
    s.parse::<Reference>().py()
}

/// An `euler=` argument: `"rpy"` (default) or `"zyz"`.
pub fn euler_arg(s: &str) -> PyResult<Euler> {
    match s {
        "rpy" => Ok(Euler::Rpy),
        "zyz" => Ok(Euler::Zyz),
        _ => Err(value_err(format!("euler: '{s}': expected 'rpy' or 'zyz'"))),
    }
}

/// Reads a URDF argument: XML text (starts with `<` after whitespace) or a path (str or os.PathLike),
/// returning the text and the file's absolute path (None for XML text). The read is bounded
/// (`armkit::io::files::read_urdf_file`).
fn urdf_text(arg: &Bound<'_, PyAny>) -> PyResult<(String, Option<std::path::PathBuf>)> {
    if let Ok(s) = arg.cast::<PyString>() {
        let s = s.to_cow()?;
        if s.trim_start().starts_with('<') {
            return Ok((s.into_owned(), None));
        }
    }
    let path: std::path::PathBuf = arg.extract().map_err(|_| {
        PyTypeError::new_err("from_urdf expects the URDF XML text or a path to a .urdf file (str or os.PathLike)")
    })?;
    match armkit::io::files::read_urdf_file(&path) {
        Ok(text) => Ok((text.py()?, Some(std::path::absolute(&path).unwrap_or(path)))),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Err(PyFileNotFoundError::new_err(format!(
            "URDF file not found: '{}' (from_urdf takes a path or the XML text itself)",
            path.display()
        ))),
        Err(e) => Err(pyo3::exceptions::PyOSError::new_err(format!("cannot read URDF file '{}': {e}", path.display()))),
    }
}

/// One DH row from a Python sequence `(a, alpha, d, theta)` or a dict.
pub(crate) fn dh_row(row: &Bound<'_, PyAny>, index: usize) -> PyResult<DhRow> {
    let el = format!("DH row {}", index + 1);
    let bad = |msg: String| ModelError::new_err(format!("model error at {el}: {msg}"));
    let Ok(dict) = row.cast::<PyDict>() else {
        let v: Vec<Real> =
            row.extract().map_err(|_| bad("expected a sequence (a, alpha, d, theta) or a dict".into()))?;
        if v.len() != 4 {
            return Err(bad(format!("expected 4 numbers (a, alpha, d, theta), got {}", v.len())));
        }
        return Ok(DhRow::revolute(v[0], v[1], v[2], v[3]));
    };
    const KEYS: [&str; 15] = [
        "a", "alpha", "d", "theta", "type", "lower", "upper", "velocity", "effort", "mass", "com", "inertia",
        "armature", "damping", "friction",
    ];
    for k in dict.keys() {
        let k: String = k.extract().map_err(|_| bad("keys must be strings".into()))?;
        if !KEYS.contains(&k.as_str()) {
            return Err(bad(format!("unknown key '{k}' (known: {})", KEYS.join(", "))));
        }
    }
    let num = |key: &str, default: Real| -> PyResult<Real> {
        match dict.get_item(key)? {
            None => Ok(default),
            Some(v) if v.is_none() => Ok(default),
            Some(v) => v.extract::<Real>().map_err(|_| bad(format!("'{key}' must be a number"))),
        }
    };
    let mut r = DhRow::revolute(num("a", 0.0)?, num("alpha", 0.0)?, num("d", 0.0)?, num("theta", 0.0)?);
    r.prismatic = match dict.get_item("type")? {
        None => false,
        Some(t) => match t.extract::<String>().map_err(|_| bad("'type' must be a string".into()))?.as_str() {
            "revolute" => false,
            "prismatic" => true,
            other => return Err(bad(format!("type '{other}': expected 'revolute' or 'prismatic'"))),
        },
    };
    let (lo, hi) = (num("lower", Real::NEG_INFINITY)?, num("upper", Real::INFINITY)?);
    if lo.is_finite() || hi.is_finite() {
        r.limits = Some((lo, hi));
    }
    r.velocity = num("velocity", Real::INFINITY)?;
    r.effort = num("effort", Real::INFINITY)?;
    (r.armature, r.damping, r.friction) = (num("armature", 0.0)?, num("damping", 0.0)?, num("friction", 0.0)?);
    if let Some(m) = dict.get_item("mass")? {
        let mass: Real = m.extract().map_err(|_| bad("'mass' must be a number".into()))?;
        let com: Vec3 = match dict.get_item("com")? {
            None => Vec3::zeros(),
            Some(c) => {
                let c: Vec<Real> = c.extract().map_err(|_| bad("'com' must be 3 numbers".into()))?;
                if c.len() != 3 {
                    return Err(bad(format!("'com' must be 3 numbers, got {}", c.len())));
                }
                Vec3::new(c[0], c[1], c[2])
            }
        };
        let inertia = match dict.get_item("inertia")? {
            None => Mat3::zeros(),
            Some(i) => inertia_arg(&i).map_err(&bad)?,
        };
        r.inertial = Some((mass, com, inertia));
    } else if dict.contains("com")? || dict.contains("inertia")? {
        return Err(bad("'com' and 'inertia' need a 'mass'".into()));
    }
    Ok(r)
}

/// A rotational inertia: a 3x3 matrix, or 6 numbers `(ixx, ixy, ixz, iyy, iyz, izz)` (URDF's order).
fn inertia_arg(i: &Bound<'_, PyAny>) -> Result<Mat3, String> {
    if let Ok(m) = i.extract::<Vec<Vec<Real>>>() {
        if m.len() == 3 && m.iter().all(|r| r.len() == 3) {
            return Ok(Mat3::from_fn(|r, c| m[r][c]));
        }
        return Err("'inertia' must be a 3x3 matrix or 6 numbers (ixx, ixy, ixz, iyy, iyz, izz)".into());
    }
    let v: Vec<Real> = i
        .extract()
        .map_err(|_| "'inertia' must be a 3x3 matrix or 6 numbers (ixx, ixy, ixz, iyy, iyz, izz)".to_string())?;
    if v.len() != 6 {
        return Err(format!(
            "'inertia' as a flat list needs 6 numbers (ixx, ixy, ixz, iyy, iyz, izz), got {}",
            v.len()
        ));
    }
    Ok(Mat3::new(v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5]))
}

#[pymethods]
impl Robot {
    /// Robot.from_urdf(path_or_xml, base=None, tip=None, *, armature=None, damping=None, friction=None)
    ///
    /// Builds a robot from a URDF: `path_or_xml` is the XML text (a string starting with `<` after
    /// whitespace) or a path (str or os.PathLike; at most 16 MiB are read).
    /// `base`/`tip` (link names) extract the chain between them; every joint off that chain is locked at
    /// its neutral position. `armature` (kg m^2, reflected `G^2 J_m`), `damping` (viscous, N m s/rad,
    /// replaces `<dynamics damping>`) and `friction` (Coulomb, N m, replaces `<dynamics friction>`) are
    /// each a number (every joint), an `(nq,)` array, or a dict `{joint name: value}`. Raises
    /// UrdfError/ModelError (ValueError) on a bad document, FileNotFoundError for a missing file.
    #[staticmethod]
    #[pyo3(signature = (path_or_xml, base=None, tip=None, *, armature=None, damping=None, friction=None))]
    fn from_urdf(
        path_or_xml: &Bound<'_, PyAny>,
        base: Option<&str>,
        tip: Option<&str>,
        armature: Option<&Bound<'_, PyAny>>,
        damping: Option<&Bound<'_, PyAny>>,
        friction: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (xml, path) = urdf_text(path_or_xml)?;
        let model = armkit::io::urdf::model_from_urdf(&xml, base, tip).py()?;
        let packages = match &path {
            None => Vec::new(),
            Some(p) => {
                let search: Vec<std::path::PathBuf> = std::env::var_os("ROS_PACKAGE_PATH")
                    .map(|v| std::env::split_paths(&v).collect())
                    .unwrap_or_default();
                let meshes = model.frames.iter().flat_map(|f| f.meshes.iter().map(String::as_str));
                let dir = p.parent().unwrap_or(std::path::Path::new("."));
                armkit::io::files::package_roots(dir, meshes, &search)
                    .into_iter()
                    .map(|(k, d)| (k, d.to_string_lossy().into_owned()))
                    .collect()
            }
        };
        let path = path.map(|p| p.to_string_lossy().into_owned());
        let (base, tip) = (base.map(str::to_string), tip.map(str::to_string));
        let robot =
            Robot::with_source(model, Source::Urdf { xml: xml.into(), base, tip, path, packages: Arc::new(packages) });
        for (property, arg) in [
            (JointProperty::Armature, armature),
            (JointProperty::Damping, damping),
            (JointProperty::Friction, friction),
        ] {
            if let Some(x) = arg.filter(|x| !x.is_none()) {
                robot.set_property(property, x)?;
            }
        }
        Ok(robot)
    }

    /// The absolute path of the URDF file the robot was read from (None for XML text, DH tables and
    /// embedded robots): viewers load its meshes relative to it.
    #[getter]
    fn urdf_path(&self) -> Option<String> {
        match &self.snapshot().recipe.as_ref()?.source {
            Source::Urdf { path, .. } => path.clone(),
            _ => None,
        }
    }

    /// `{package: folder}` for every ROS package a `package://` mesh of the URDF names that was found
    /// (beside the URDF file's folders or on `ROS_PACKAGE_PATH`, when the robot was loaded).
    #[getter]
    fn package_roots<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        if let Some(Recipe { source: Source::Urdf { packages, .. }, .. }) = &self.snapshot().recipe {
            for (k, v) in packages.iter() {
                d.set_item(k, v)?;
            }
        }
        Ok(d)
    }

    /// Reflected rotor inertia per joint `(nq,)` (kg m^2: `G^2 J_m` for gear ratio G and motor inertia
    /// J_m), added to the diagonal of the mass matrix in every algorithm that uses it. Settable: a number,
    /// an `(nq,)` array, or a dict `{joint name: value}` (copy-on-write, kept by pickling).
    #[getter]
    fn get_armature<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        convert::vector_to_py(py, self.model().joint_property(JointProperty::Armature))
    }

    #[setter]
    fn set_armature(&self, x: &Bound<'_, PyAny>) -> PyResult<()> {
        self.set_property(JointProperty::Armature, x)
    }

    /// Viscous joint friction `(nq,)` (N m s/rad, `tau_f = -D qd`), used by the simulator. Settable like
    /// `armature`.
    #[getter]
    fn get_damping<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        convert::vector_to_py(py, self.model().joint_property(JointProperty::Damping))
    }

    #[setter]
    fn set_damping(&self, x: &Bound<'_, PyAny>) -> PyResult<()> {
        self.set_property(JointProperty::Damping, x)
    }

    /// Coulomb joint friction `(nq,)` (N m, `tau_f = -F_c sign(qd)`), used by the simulator. Settable
    /// like `armature`.
    #[getter]
    fn get_friction<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        convert::vector_to_py(py, self.model().joint_property(JointProperty::Friction))
    }

    #[setter]
    fn set_friction(&self, x: &Bound<'_, PyAny>) -> PyResult<()> {
        self.set_property(JointProperty::Friction, x)
    }

    /// Robot.from_dh(rows, convention="standard", name="dh_robot")
    ///
    /// Builds a serial robot from a Denavit-Hartenberg table. Each row is `(a, alpha, d, theta)` (a
    /// revolute joint without limits) or a dict with keys `a, alpha, d, theta` (m, rad; default 0),
    /// `type` ('revolute' or 'prismatic'), `lower, upper, velocity, effort`, and `mass` (kg), `com` (3, m, in
    /// the DH frame F_i), `inertia` (3x3 about the com, or 6 numbers ixx, ixy, ixz, iyy, iyz, izz).
    /// `convention`: 'standard' (Rz(theta) Tz(d) Tx(a) Rx(alpha)) or 'modified' (Craig's
    /// Rx(alpha) Tx(a) Rz(theta) Tz(d)). Frames are `base, link1 .. linkN`; the end effector is `linkN`.
    #[staticmethod]
    #[pyo3(signature = (rows, convention="standard", name="dh_robot"))]
    fn from_dh(rows: &Bound<'_, PyAny>, convention: &str, name: &str) -> PyResult<Self> {
        let convention = match convention {
            "standard" => DhConvention::Standard,
            "modified" => DhConvention::Modified,
            other => return Err(value_err(format!("convention '{other}': expected 'standard' or 'modified'"))),
        };
        let mut parsed = Vec::new();
        for (i, row) in rows.try_iter()?.enumerate() {
            parsed.push(dh_row(&row?, i)?);
        }
        let model = armkit::model::dh::builder_from_dh(name, &parsed, convention).and_then(|b| b.build()).py()?;
        Ok(Robot::with_source(model, Source::Dh { rows: Arc::new(parsed), convention, name: name.to_string() }))
    }

    /// Number of independent joint coordinates (the length of `q`).
    #[getter]
    fn nq(&self) -> usize {
        self.model().nq
    }

    /// The robot's name.
    #[getter]
    fn name(&self) -> String {
        self.model().name.clone()
    }

    /// Names of the coordinates, in the order of `q` (a mimic joint has no coordinate of its own).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model().coord_names.clone()
    }

    /// Names of every frame (one per kept link, then added frames), in frame-index order.
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.model().frame_names()
    }

    /// Lower position limits `(nq,)` (rad or m), `-inf` where unbounded.
    #[getter]
    fn lower<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        convert::vector_to_py(py, &self.model().lower)
    }

    /// Upper position limits `(nq,)` (rad or m), `+inf` where unbounded.
    #[getter]
    fn upper<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        convert::vector_to_py(py, &self.model().upper)
    }

    /// Velocity limits `(nq,)` (rad/s or m/s), `+inf` where not given.
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        convert::vector_to_py(py, &self.model().velocity_limits)
    }

    /// Effort limits `(nq,)` (N m or N), `+inf` where not given.
    #[getter]
    fn effort_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        convert::vector_to_py(py, &self.model().effort_limits)
    }

    /// The name of the default frame of `fk`/`jacobian` (settable by frame name).
    #[getter]
    fn get_end_effector(&self) -> String {
        let m = self.model();
        m.frames[m.end_effector].name.clone()
    }

    #[setter]
    fn set_end_effector(slf: &Bound<'_, Self>, name: &str) -> PyResult<()> {
        Robot::update_model(slf, |m| m.set_end_effector(name))
    }

    /// The index of the frame called `name` (raises UnknownNameError).
    fn frame_index(&self, name: &str) -> PyResult<usize> {
        self.model().frame_index(name).py()
    }

    /// The neutral configuration `(nq,)`: 0 where the limits allow it, else the mid-limit.
    fn neutral<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        convert::vector_to_py(py, &self.model().neutral())
    }

    /// random_configurations(n, seed=0) -> (n, nq)
    ///
    /// Uniform samples within the joint limits (an unbounded joint in [-pi, pi]; a joint bounded on one
    /// side only in a 2 pi window from its bound). Deterministic for a given seed.
    #[pyo3(signature = (n, seed=0))]
    fn random_configurations<'py>(
        &self,
        py: Python<'py>,
        n: usize,
        seed: u64,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let m = self.model();
        let out = convert::array(py, Some(n), &[m.nq], false)?;
        // SAFETY: fresh array.
        armkit::model::sampling::random_configurations(m, seed, unsafe { convert::output_slice(&out) });
        Ok(out)
    }

    /// add_frame(name, parent, transform) -> int
    ///
    /// Attaches a new frame `name` rigidly to the existing frame `parent`; `transform` (4x4 homogeneous) is
    /// `parent_from_frame`. Returns the new frame's index.
    ///
    /// O(1): when no call is using the robot and no simulator or controller shares its model, the frame
    /// is appended in place; otherwise the model is copied (copy-on-write).
    fn add_frame(slf: &Bound<'_, Self>, name: &str, parent: &str, transform: &Bound<'_, PyAny>) -> PyResult<usize> {
        let t = convert::single(transform, "transform", &[4, 4])?;
        let x = convert::read_se3(t.as_slice()).py()?;
        let mut raw = [0.0; 16];
        raw.copy_from_slice(&t.as_slice()[..16]);
        let add = |m: &mut Model, recipe: &mut Option<Recipe>| {
            let index = m.add_frame(name, parent, x)?;
            if let Some(r) = recipe {
                r.frames.push((name.to_string(), parent.to_string(), raw));
            }
            Ok(index)
        };
        // in place when nothing else can see the model: no borrow of the robot, no other handle
        if let Ok(mut me) = slf.try_borrow_mut() {
            me.retired.get_mut().unwrap_or_else(|e| e.into_inner()).clear();
            let current = me.current.get_mut().unwrap_or_else(|e| e.into_inner());
            if let Some(snap) = Arc::get_mut(current) {
                if let Some(model) = Arc::get_mut(&mut snap.model) {
                    return add(model, &mut snap.recipe).py();
                }
            }
        }
        Robot::collect(slf)?.update(add)
    }

    fn __repr__(&self) -> String {
        let m = self.model();
        format!(
            "Robot('{}', nq={}, joints=[{}], frames={}, end_effector='{}')",
            m.name,
            m.nq,
            m.coord_names.join(", "),
            m.frames.len(),
            m.frames[m.end_effector].name
        )
    }

    /// fk(q, frame=None) -> (4, 4) or (n, 4, 4)
    ///
    /// The pose `world_from_frame` of one frame (default: the end effector) as a homogeneous matrix.
    #[pyo3(signature = (q, frame=None))]
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let f = self.frame_arg(frame)?;
        let q = self.joint_input(q, "q")?;
        self.map(py, [(&q, "q")], &[4, 4], batch::CHEAP, |m, d, [q], o| {
            algo::forward_kinematics(m, d, q);
            convert::write_se3(&algo::frame_placement(m, d, f), o);
            Ok(())
        })
    }

    /// fk_all(q) -> (nframes, 4, 4) or (n, nframes, 4, 4)
    ///
    /// The pose `world_from_frame` of every frame, in `frame_names` order.
    fn fk_all<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let q = self.joint_input(q, "q")?;
        let nf = self.model().frames.len();
        self.map(py, [(&q, "q")], &[nf, 4, 4], batch::CHEAP, |m, d, [q], o| {
            algo::forward_kinematics_frames(m, d, q);
            for (x, out) in d.world_from_frame.iter().zip(o.chunks_exact_mut(16)) {
                convert::write_se3(x, out);
            }
            Ok(())
        })
    }

    /// jacobian(q, frame=None, reference="world") -> (6, nq) or (n, 6, nq)
    ///
    /// The frame Jacobian, rows `[linear; angular]`. reference: 'world' (origin velocity and angular
    /// velocity in world axes, Pinocchio's LOCAL_WORLD_ALIGNED), 'local' (the body twist in the frame's
    /// axes, LOCAL) or 'spatial' (the Plücker twist in world axes, WORLD).
    #[pyo3(signature = (q, frame=None, reference=RefArg(Reference::World)),
        text_signature = "(self, /, q, frame=None, reference='world')")]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        reference: RefArg,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let f = self.frame_arg(frame)?;
        let r = reference.0;
        let q = self.joint_input(q, "q")?;
        self.map(py, [(&q, "q")], &[6, self.model().nq], batch::CHEAP, |m, d, [q], o| {
            algo::frame_jacobian(m, d, q, f, r);
            convert::write_matrix(&d.jacobian, o);
            Ok(())
        })
    }

    /// jacobian_dot(q, qd, frame=None, reference="world") -> (6, nq) or (n, 6, nq)
    ///
    /// The time derivative of `jacobian(q, frame, reference)` along the joint velocity `qd`.
    #[pyo3(signature = (q, qd, frame=None, reference="world"))]
    fn jacobian_dot<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        reference: &str,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let f = self.frame_arg(frame)?;
        let r = reference_arg(reference)?;
        let q = self.joint_input(q, "q")?;
        let qd = self.joint_input(qd, "qd")?;
        self.map(py, [(&q, "q"), (&qd, "qd")], &[6, self.model().nq], batch::CHEAP, |m, d, [q, qd], o| {
            algo::frame_jacobian_dot(m, d, q, qd, f, r);
            convert::write_matrix(&d.jacobian_dot, o);
            Ok(())
        })
    }

    /// frame_velocity(q, qd, frame=None, reference="world") -> (6,) or (n, 6)
    ///
    /// The frame's twist `[v; w] = J(q) qd` in `reference`.
    #[pyo3(signature = (q, qd, frame=None, reference="world"))]
    fn frame_velocity<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        reference: &str,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let f = self.frame_arg(frame)?;
        let r = reference_arg(reference)?;
        let q = self.joint_input(q, "q")?;
        let qd = self.joint_input(qd, "qd")?;
        self.map(py, [(&q, "q"), (&qd, "qd")], &[6], batch::CHEAP, |m, d, [q, qd], o| {
            convert::write_motion(&algo::frame_velocity(m, d, q, qd, f, r), o);
            Ok(())
        })
    }

    /// frame_acceleration(q, qd, qdd, frame=None, reference="world") -> (6,) or (n, 6)
    ///
    /// `J qdd + Jdot qd` in `reference`: for 'world' the classical acceleration of the frame's origin and
    /// the angular acceleration in world axes; for 'local'/'spatial' the spatial acceleration.
    #[pyo3(signature = (q, qd, qdd, frame=None, reference="world"))]
    fn frame_acceleration<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        reference: &str,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let f = self.frame_arg(frame)?;
        let r = reference_arg(reference)?;
        let q = self.joint_input(q, "q")?;
        let qd = self.joint_input(qd, "qd")?;
        let qdd = self.joint_input(qdd, "qdd")?;
        self.map(py, [(&q, "q"), (&qd, "qd"), (&qdd, "qdd")], &[6], batch::CHEAP, |m, d, [q, qd, qdd], o| {
            convert::write_motion(&algo::frame_acceleration(m, d, q, qd, qdd, f, r), o);
            Ok(())
        })
    }

    /// analytic_jacobian(q, frame=None, euler="rpy") -> (6, nq) or (n, 6, nq)
    ///
    /// `J_A = [I 0; 0 T(phi)^-1] J_world`: rows are the origin's velocity (world axes) and the rates of
    /// the Euler angles `phi` of the frame's orientation ('rpy': R = Rz(y) Ry(p) Rx(r), rates of (r, p, y);
    /// 'zyz': R = Rz(a) Ry(b) Rz(c)). Raises ArmkitError at a representation singularity.
    #[pyo3(signature = (q, frame=None, euler="rpy"))]
    fn analytic_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        euler: &str,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let f = self.frame_arg(frame)?;
        let e = euler_arg(euler)?;
        let q = self.joint_input(q, "q")?;
        self.map(py, [(&q, "q")], &[6, self.model().nq], batch::CHEAP, |m, d, [q], o| {
            algo::analytic_jacobian(m, d, q, f, e)?;
            convert::write_matrix(&d.jacobian, o);
            Ok(())
        })
    }
}

/// load_model(name) -> Robot: an embedded robot (see `model_names()`).
#[pyfunction]
pub fn load_model(name: &str) -> PyResult<Robot> {
    let model = armkit::models::load(name).map_err(to_py)?;
    Ok(Robot::with_source(model, Source::Embedded(name.to_string())))
}

/// model_names() -> list[str]: the names of the embedded robots.
#[pyfunction]
pub fn model_names() -> Vec<&'static str> {
    armkit::models::names().to_vec()
}
