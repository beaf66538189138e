//! Pickling and copying `armkit.Robot`: `pickle`, `copy.copy`, `copy.deepcopy`, and therefore
//! `multiprocessing` (spawn) and Ray.
//!
//! A pickle holds the robot's source (URDF text with `base`/`tip`, DH rows with the convention and name,
//! or an embedded model's name; see [`Source`] for why not a serialised model) and the mutations since:
//! the frames added by `add_frame` (name, parent and the 16 floats given), the end effector's name,
//! gravity, the per-joint armature, damping and friction (checked on the way in like their setters), and
//! every body's inertia (mass, `m c`, `I_o`: 13 numbers, so identified robots and robots carrying a
//! payload round-trip exactly). Unpickling rebuilds the model through the same code path (`from_urdf`, `from_dh`,
//! `load_model`) and replays the mutations, so every result is bit-identical. A robot without a known
//! source (made by Rust code through `Robot::new`) raises `TypeError` when pickled.
//!
//! `copy.copy` and `copy.deepcopy` share the immutable model (copy-on-write: a later mutation of either
//! robot builds its own model) and give each copy its own scratch `Data`.

use std::sync::Arc;

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use armkit::math::{Mat3, Real, Vec3};
use armkit::model::{DhConvention, DhRow, JointProperty};
use armkit::spatial::Inertia;

use crate::convert;
use crate::errors::{value_err, IntoPyResult};
use crate::robot::{Recipe, Robot, Source};

/// The version of the pickle format (bumped on an incompatible change; older versions stay readable).
const FORMAT: u32 = 1;

/// A DH row as a plain tuple: `(a, alpha, d, theta, prismatic, limits|None, velocity, effort,
/// (mass, com[3], inertia[9] row-major)|None, armature, damping, friction)` (the last three are absent
/// from format-1 pickles written before they existed, and default to 0).
fn dh_row_state<'py>(py: Python<'py>, r: &DhRow) -> PyResult<Bound<'py, PyTuple>> {
    let inertial = r.inertial.as_ref().map(|(m, c, i)| {
        let inertia: Vec<Real> = (0..9).map(|k| i[(k / 3, k % 3)]).collect();
        (*m, vec![c.x, c.y, c.z], inertia)
    });
    let head = (r.a, r.alpha, r.d, r.theta, r.prismatic, r.limits, r.velocity, r.effort, inertial);
    let t = head.into_pyobject(py)?;
    let tail = (r.armature, r.damping, r.friction).into_pyobject(py)?;
    PyTuple::new(py, t.iter().chain(tail.iter()).collect::<Vec<_>>())
}

type RowState = (Real, Real, Real, Real, bool, Option<(Real, Real)>, Real, Real, Option<(Real, Vec<Real>, Vec<Real>)>);

fn dh_row_from_state(t: &Bound<'_, PyAny>) -> PyResult<DhRow> {
    let t = t.cast::<PyTuple>()?;
    let (a, alpha, d, theta, prismatic, limits, velocity, effort, inertial): RowState = t.get_slice(0, 9).extract()?;
    let (armature, damping, friction): (Real, Real, Real) =
        if t.len() >= 12 { t.get_slice(9, 12).extract()? } else { (0.0, 0.0, 0.0) };
    let inertial = match inertial {
        None => None,
        Some((m, c, i)) if c.len() == 3 && i.len() == 9 => {
            Some((m, Vec3::new(c[0], c[1], c[2]), armkit::math::Mat3::from_row_slice(&i)))
        }
        Some(_) => return Err(value_err("pickled DH row: com needs 3 numbers and inertia 9")),
    };
    Ok(DhRow { a, alpha, d, theta, prismatic, limits, velocity, effort, inertial, armature, damping, friction })
}

/// Rebuilds the model of `source` exactly as the constructor that recorded it did.
fn build(source: &Source) -> PyResult<armkit::Model> {
    match source {
        Source::Urdf { xml, base, tip, .. } => {
            armkit::io::urdf::model_from_urdf(xml, base.as_deref(), tip.as_deref()).py()
        }
        Source::Dh { rows, convention, name } => {
            armkit::model::dh::builder_from_dh(name, rows, *convention).and_then(|b| b.build()).py()
        }
        Source::Embedded(name) => armkit::models::load(name).py(),
    }
}

/// `_robot_from_state(state) -> Robot`: the inverse of `Robot.__reduce__` (used by `pickle`).
#[pyfunction]
pub fn _robot_from_state(state: &Bound<'_, PyDict>) -> PyResult<Robot> {
    let get = |k: &str| -> PyResult<Bound<'_, PyAny>> {
        state.get_item(k)?.ok_or_else(|| value_err(format!("pickled Robot: missing '{k}'")))
    };
    let version: u32 = get("format")?.extract()?;
    if version > FORMAT {
        return Err(value_err(format!(
            "pickled Robot: format {version} is newer than this armkit's ({FORMAT}); upgrade armkit"
        )));
    }
    let src = get("source")?;
    let kind: String = src.get_item(0)?.extract()?;
    let source = match kind.as_str() {
        "urdf" => {
            let xml: String = src.get_item(1)?.extract()?;
            // (path and package folders: absent from pickles written before they were kept)
            let extra = |i: usize| src.get_item(i).ok().filter(|v| !v.is_none());
            Source::Urdf {
                xml: xml.into(),
                base: src.get_item(2)?.extract()?,
                tip: src.get_item(3)?.extract()?,
                path: extra(4).map(|v| v.extract()).transpose()?,
                packages: Arc::new(extra(5).map(|v| v.extract()).transpose()?.unwrap_or_default()),
            }
        }
        "dh" => {
            let rows: Vec<DhRow> =
                src.get_item(1)?.try_iter()?.map(|r| dh_row_from_state(&r?)).collect::<PyResult<_>>()?;
            let convention = match src.get_item(2)?.extract::<String>()?.as_str() {
                "standard" => DhConvention::Standard,
                "modified" => DhConvention::Modified,
                other => return Err(value_err(format!("pickled Robot: unknown DH convention '{other}'"))),
            };
            Source::Dh { rows: Arc::new(rows), convention, name: src.get_item(3)?.extract()? }
        }
        "embedded" => Source::Embedded(src.get_item(1)?.extract()?),
        other => return Err(value_err(format!("pickled Robot: unknown source kind '{other}'"))),
    };
    let mut model = build(&source)?;
    let frames: Vec<(String, String, Vec<f64>)> = get("frames")?.extract()?;
    let mut recipe = Recipe { source, frames: Vec::with_capacity(frames.len()) };
    for (name, parent, raw) in frames {
        if raw.len() != 16 {
            return Err(value_err("pickled Robot: a frame transform needs 16 numbers"));
        }
        model.add_frame(&name, &parent, convert::read_se3(&raw).py()?).py()?;
        let mut t = [0.0; 16];
        t.copy_from_slice(&raw);
        recipe.frames.push((name, parent, t));
    }
    let ee: String = get("end_effector")?.extract()?;
    model.set_end_effector(&ee).py()?;
    let g: [f64; 3] = get("gravity")?.extract()?;
    if !g.iter().all(|v| v.is_finite()) {
        return Err(crate::errors::non_finite_err(format!("pickled Robot: gravity {g:?} is not finite")));
    }
    model.gravity = Vec3::new(g[0], g[1], g[2]);
    for property in [JointProperty::Armature, JointProperty::Damping, JointProperty::Friction] {
        if let Some(v) = state.get_item(property.name())? {
            model.set_joint_property(property, &v.extract::<Vec<Real>>()?).py()?;
        }
    }
    // the bodies' inertias (identified, or carrying a payload; absent from pickles written before they
    // were kept)
    if let Some(v) = state.get_item("inertias")? {
        let rows: Vec<Vec<Real>> = v.extract()?;
        if rows.len() != model.njoints() || rows.iter().any(|r| r.len() != 13) {
            return Err(value_err(format!(
                "pickled Robot: inertias needs {} rows of 13 numbers (mass, m c, I_o row-major)",
                model.njoints()
            )));
        }
        if !rows.iter().flatten().all(|x| x.is_finite()) {
            return Err(crate::errors::non_finite_err("pickled Robot: an inertia is not finite"));
        }
        for (inertia, r) in model.inertias.iter_mut().zip(&rows) {
            *inertia = Inertia { mass: r[0], h: Vec3::new(r[1], r[2], r[3]), i_o: Mat3::from_row_slice(&r[4..]) };
        }
    }
    Ok(Robot::from_parts(Arc::new(model), Some(recipe)))
}

#[pymethods]
impl Robot {
    /// Pickle support: `(armkit._core._robot_from_state, (state,))` with the robot's source and its
    /// mutations (see the module docs). Raises TypeError for a robot without a known source.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyDict>,))> {
        let snap = self.snapshot();
        let Some(recipe) = &snap.recipe else {
            return Err(PyTypeError::new_err(format!(
                "cannot pickle Robot '{}': it was not built by from_urdf, from_dh or load_model, so armkit \
                 does not know how to re-create it",
                snap.model.name
            )));
        };
        let m = &snap.model;
        let state = PyDict::new(py);
        state.set_item("format", FORMAT)?;
        let source: Bound<'py, PyTuple> = match &recipe.source {
            Source::Urdf { xml, base, tip, path, packages } => {
                ("urdf", &**xml, base.as_deref(), tip.as_deref(), path.as_deref(), (**packages).clone())
                    .into_pyobject(py)?
            }
            Source::Dh { rows, convention, name } => {
                let rows: Vec<Bound<'py, PyTuple>> =
                    rows.iter().map(|r| dh_row_state(py, r)).collect::<PyResult<_>>()?;
                let c = match convention {
                    DhConvention::Standard => "standard",
                    DhConvention::Modified => "modified",
                };
                ("dh", rows, c, name.as_str()).into_pyobject(py)?
            }
            Source::Embedded(name) => ("embedded", name.as_str()).into_pyobject(py)?,
        };
        state.set_item("source", source)?;
        let frames: Vec<(&str, &str, Vec<f64>)> =
            recipe.frames.iter().map(|(n, p, t)| (n.as_str(), p.as_str(), t.to_vec())).collect();
        state.set_item("frames", frames)?;
        state.set_item("end_effector", m.frames[m.end_effector].name.as_str())?;
        state.set_item("gravity", [m.gravity.x, m.gravity.y, m.gravity.z])?;
        for property in [JointProperty::Armature, JointProperty::Damping, JointProperty::Friction] {
            state.set_item(property.name(), m.joint_property(property))?;
        }
        let inertias: Vec<Vec<Real>> = m
            .inertias
            .iter()
            .map(|i| [i.mass, i.h.x, i.h.y, i.h.z].into_iter().chain((0..9).map(|k| i.i_o[(k / 3, k % 3)])).collect())
            .collect();
        state.set_item("inertias", inertias)?;
        let restore = py.import("armkit._core")?.getattr("_robot_from_state")?;
        Ok((restore, (state,)))
    }

    /// `copy.copy(robot)`: a new robot on the same (immutable, copy-on-write) model, with its own scratch
    /// buffers; mutating one never affects the other.
    fn __copy__(&self) -> Robot {
        let snap = self.snapshot();
        Robot::from_parts(snap.model.clone(), snap.recipe.clone())
    }

    /// `copy.deepcopy(robot)`: the same as `copy.copy` (the model is immutable, so sharing it is a deep
    /// copy in every observable way).
    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Robot {
        self.__copy__()
    }
}
