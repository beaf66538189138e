//! The immutable robot [`Model`]: a flat, parents-first tree of moving joints, the frames attached to
//! them, the coordinate map (including mimic joints), limits and inertias.
//!
//! A model is built from a [`ModelBuilder`] (links and joints as in a URDF), which merges every fixed
//! joint into its moving parent (fixed links become frames, their inertias are added to the parent body).

pub mod builder;
pub mod dh;
pub mod joint;
pub mod sampling;

pub use builder::{InertialSpec, JointSpec, JointType, LinkSpec, ModelBuilder};
pub use dh::{DhConvention, DhRow};
pub use joint::JointKind;

use std::collections::HashMap;

use crate::math::{Real, Vec3};
use crate::spatial::{Inertia, Se3};
use crate::{Error, Result};

/// A named frame rigidly attached to a joint's body.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// The frame's name (a URDF link name, or a user's name).
    pub name: String,
    /// The moving joint whose body carries the frame (0 = the fixed base).
    pub joint: usize,
    /// The frame's placement in the joint frame: `joint_from_frame`.
    pub joint_from_frame: Se3,
    /// Mesh file names of the link's visual elements (kept for viewers; never loaded by armkit).
    pub meshes: Vec<String>,
}

/// A robot model. Build it once (URDF, DH table, embedded model), share it (it is `Send + Sync`), and
/// evaluate algorithms on it with a per-thread [`crate::Data`].
///
/// Joint arrays have `njoints()` entries; entry 0 is the fixed base (the "universe") and is unused
/// except as a parent. Coordinate arrays (`lower`, `upper`, ...) have `nq` entries in the order of `q`.
/// A joint's position is `q_joint[i] = coord_mult[i] * q[coord[i]] + coord_offset[i]`; for an independent
/// joint `(mult, offset) = (1, 0)`, for a mimic joint they are its URDF `<mimic>` multiplier and offset.
#[derive(Clone, Debug)]
pub struct Model {
    /// The robot's name.
    pub name: String,
    /// Joint names, `njoints()` entries (entry 0 is `"universe"`).
    pub joint_names: Vec<String>,
    /// `parents[i] < i` for `i >= 1`; `parents[0] = 0`.
    pub parents: Vec<usize>,
    /// The kind and axis of each joint (entry 0 unused).
    pub kinds: Vec<JointKind>,
    /// Placement of joint `i`'s frame in its parent joint's frame at `q_joint[i] = 0`: `parent_from_joint`.
    pub parent_from_joint: Vec<Se3>,
    /// The inertia of the body moved by joint `i`, in joint `i`'s frame (fixed children merged in).
    pub inertias: Vec<Inertia>,
    /// The coordinate index that drives joint `i`.
    pub coord: Vec<usize>,
    /// The multiplier from the coordinate to joint `i` (1 unless mimic).
    pub coord_mult: Vec<Real>,
    /// The offset from the coordinate to joint `i` (0 unless mimic).
    pub coord_offset: Vec<Real>,
    /// Number of independent coordinates (`q`, `qd`, `tau` lengths).
    pub nq: usize,
    /// The joint that owns each coordinate (its master joint), `nq` entries.
    pub coord_joint: Vec<usize>,
    /// Name of each coordinate (its joint's name), `nq` entries.
    pub coord_names: Vec<String>,
    /// Lower position limits (rad or m), `-inf` where unbounded.
    pub lower: Vec<Real>,
    /// Upper position limits (rad or m), `+inf` where unbounded.
    pub upper: Vec<Real>,
    /// Velocity limits (rad/s or m/s), `+inf` where not given.
    pub velocity_limits: Vec<Real>,
    /// Effort limits (N m or N), `+inf` where not given.
    pub effort_limits: Vec<Real>,
    /// Rotor inertia added to the mass matrix diagonal, per coordinate (kg m^2).
    pub armature: Vec<Real>,
    /// Viscous friction coefficient per coordinate (N m s / rad), from URDF `<dynamics damping>`.
    pub damping: Vec<Real>,
    /// Coulomb friction per coordinate (N m), from URDF `<dynamics friction>`.
    pub friction: Vec<Real>,
    /// Every frame: one per kept URDF link (in the tree's order), then user frames.
    pub frames: Vec<Frame>,
    /// Gravity acceleration in the world (base) frame, default `[0, 0, -9.81]` m/s^2.
    pub gravity: Vec3,
    /// The default frame for end-effector queries.
    pub end_effector: usize,
    /// Frame name -> index, kept by the builder and [`Model::add_frame`] (a lookup is O(1); an entry that
    /// disagrees with `frames`, after a direct edit of that public field, falls back to a scan).
    pub(crate) frame_lookup: HashMap<String, usize>,
}

/// A per-coordinate joint property settable after construction (see [`Model::set_joint_property`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointProperty {
    /// Reflected rotor inertia `G^2 J_m` added to the diagonal of `H` (kg m^2, or kg for a prismatic joint).
    Armature,
    /// Viscous friction coefficient `D` in `tau_f = -D qd` (N m s/rad).
    Damping,
    /// Coulomb friction level `F_c` in `tau_f = -F_c sign(qd)` (N m).
    Friction,
}

impl JointProperty {
    /// The property's name as the Python API spells it (`"armature"`, `"damping"`, `"friction"`).
    pub fn name(self) -> &'static str {
        match self {
            JointProperty::Armature => "armature",
            JointProperty::Damping => "damping",
            JointProperty::Friction => "friction",
        }
    }
}

impl Model {
    /// Number of joint entries, the fixed base included (moving joints are `1..njoints()`).
    #[inline]
    pub fn njoints(&self) -> usize {
        self.parents.len()
    }

    /// True when some joint is a mimic joint (its coordinate map is not the identity).
    pub fn has_mimic(&self) -> bool {
        self.njoints() - 1 != self.nq
    }

    /// The index of the frame called `name` (O(1) through the name index).
    pub fn frame_index(&self, name: &str) -> Result<usize> {
        self.find_frame(name).ok_or_else(|| Error::UnknownName {
            kind: "frame",
            name: name.into(),
            hint: suggest(name, self.frames.iter().map(|f| f.name.as_str())),
        })
    }

    /// The frame called `name`, if any: the name index, checked against `frames` (a scan when they disagree).
    fn find_frame(&self, name: &str) -> Option<usize> {
        match self.frame_lookup.get(name) {
            Some(&i) if self.frames.get(i).is_some_and(|f| f.name == name) => Some(i),
            None if self.frame_lookup.len() == self.frames.len() => None,
            _ => self.frames.iter().position(|f| f.name == name),
        }
    }

    /// Rebuilds the frame name index from `frames` (the builder calls it once).
    pub(crate) fn index_frames(&mut self) {
        self.frame_lookup = self.frames.iter().enumerate().map(|(i, f)| (f.name.clone(), i)).collect();
    }

    /// Sets a per-coordinate joint property (`values` has `nq` entries, each finite and `>= 0`).
    ///
    /// The armature enters every algorithm that uses `H` (CRBA, ABA, the task-space inertia, the
    /// controllers' models); damping and friction are the simulator's joint effects.
    pub fn set_joint_property(&mut self, property: JointProperty, values: &[Real]) -> Result<()> {
        if values.len() != self.nq {
            return Err(Error::length(property.name(), self.nq, values.len()));
        }
        if let Some(k) = values.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
            return Err(Error::invalid(
                property.name(),
                format!("joint '{}': {} must be finite and >= 0", self.coord_names[k], values[k]),
            ));
        }
        let target = match property {
            JointProperty::Armature => &mut self.armature,
            JointProperty::Damping => &mut self.damping,
            JointProperty::Friction => &mut self.friction,
        };
        target.copy_from_slice(values);
        Ok(())
    }

    /// The values of a per-coordinate joint property, `nq` entries.
    pub fn joint_property(&self, property: JointProperty) -> &[Real] {
        match property {
            JointProperty::Armature => &self.armature,
            JointProperty::Damping => &self.damping,
            JointProperty::Friction => &self.friction,
        }
    }

    /// The index of the coordinate driven by the joint called `name`.
    pub fn coord_index(&self, name: &str) -> Result<usize> {
        self.coord_names.iter().position(|n| n == name).ok_or_else(|| Error::UnknownName {
            kind: "joint",
            name: name.into(),
            hint: suggest(name, self.coord_names.iter().map(|s| s.as_str())),
        })
    }

    /// Frame names, in frame order.
    pub fn frame_names(&self) -> Vec<String> {
        self.frames.iter().map(|f| f.name.clone()).collect()
    }

    /// True when coordinate `k` is bounded on both sides (a continuous joint is not).
    #[inline]
    pub fn is_bounded(&self, k: usize) -> bool {
        self.lower[k].is_finite() && self.upper[k].is_finite()
    }

    /// The neutral configuration: 0 for each coordinate whose limits contain 0, else the mid-limit.
    pub fn neutral(&self) -> Vec<Real> {
        (0..self.nq).map(|k| neutral_value(self.lower[k], self.upper[k])).collect()
    }

    /// Adds a frame called `name` rigidly attached to the existing frame `parent` at `parent_from_frame`.
    /// Returns the new frame's index. Fails when the name is taken or the parent is unknown.
    pub fn add_frame(&mut self, name: &str, parent: &str, parent_from_frame: Se3) -> Result<usize> {
        if self.find_frame(name).is_some() {
            return Err(Error::Model {
                element: format!("frame '{name}'"),
                message: "a frame of that name exists".into(),
            });
        }
        let p = &self.frames[self.frame_index(parent)?];
        let element = || format!("frame '{name}'");
        if !parent_from_frame.rot.iter().chain(parent_from_frame.trans.iter()).all(|v| v.is_finite()) {
            return Err(Error::Model { element: element(), message: "placement has a non-finite value".into() });
        }
        crate::model::builder::check_magnitude(element(), "placement", parent_from_frame.trans.as_slice())?;
        let frame = Frame {
            name: name.into(),
            joint: p.joint,
            joint_from_frame: p.joint_from_frame * parent_from_frame,
            meshes: Vec::new(),
        };
        self.frames.push(frame);
        self.frame_lookup.insert(name.into(), self.frames.len() - 1);
        Ok(self.frames.len() - 1)
    }

    /// Chooses the default end-effector frame by name.
    pub fn set_end_effector(&mut self, name: &str) -> Result<()> {
        self.end_effector = self.frame_index(name)?;
        Ok(())
    }

    /// The joints from the base to joint `j` (excluded 0), in root-to-tip order, written into `out`
    /// (cleared first). Allocation-free once `out` has capacity `njoints()`.
    pub fn support(&self, mut j: usize, out: &mut Vec<usize>) {
        out.clear();
        while j > 0 {
            out.push(j);
            j = self.parents[j];
        }
        out.reverse();
    }

    /// Total mass of the moving bodies (the fixed base excluded), kg.
    pub fn total_mass(&self) -> Real {
        self.inertias.iter().skip(1).map(|i| i.mass).sum()
    }
}

/// The neutral position within `[lo, hi]`: 0 when the limits contain it, else the mid-limit (or the
/// finite bound of a half-bounded range).
pub fn neutral_value(lo: Real, hi: Real) -> Real {
    if lo <= 0.0 && 0.0 <= hi {
        0.0
    } else if lo.is_finite() && hi.is_finite() {
        0.5 * (lo + hi)
    } else if lo.is_finite() {
        lo
    } else {
        hi
    }
}

/// A " (known: ...)" hint listing a few of the names, closest first.
pub(crate) fn suggest<'a>(name: &str, names: impl Iterator<Item = &'a str>) -> String {
    let mut all: Vec<&str> = names.collect();
    if all.is_empty() {
        return String::new();
    }
    let lname = name.to_lowercase();
    all.sort_by_key(|n| {
        let ln = n.to_lowercase();
        let common = ln.chars().zip(lname.chars()).take_while(|(a, b)| a == b).count();
        (!(ln.contains(&lname) || lname.contains(&ln)), usize::MAX - common)
    });
    let shown: Vec<&str> = all.iter().take(8).copied().collect();
    let more = if all.len() > 8 { format!(", ... {} in all", all.len()) } else { String::new() };
    format!(" (known: {}{})", shown.join(", "), more)
}
