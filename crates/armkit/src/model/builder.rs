//! [`ModelBuilder`]: links and joints as a URDF describes them, turned into a [`Model`].
//!
//! `build` checks the tree (one root, no cycle, known links, one parent per link), optionally extracts
//! the chain between two links (locking every other joint at its neutral value), orders the moving joints
//! parents-first, merges fixed joints into their moving parent, and resolves mimic joints.

use std::collections::HashMap;

use crate::math::{Mat3, Real, Vec3};
use crate::model::{Frame, JointKind, Model};
use crate::spatial::{Inertia, Se3};
use crate::{Error, Result};

/// A link's `<inertial>`: mass, the centre-of-mass frame and the inertia about it in that frame's axes.
#[derive(Clone, Debug, PartialEq)]
pub struct InertialSpec {
    /// Mass (kg), `>= 0`.
    pub mass: Real,
    /// The inertial frame in the link frame: `link_from_inertial` (its origin is the centre of mass).
    pub origin: Se3,
    /// The rotational inertia about the centre of mass, in the inertial frame's axes, symmetric PSD.
    pub inertia: Mat3,
}

/// A link: a name, an optional inertial and the mesh files of its visuals.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct LinkSpec {
    /// Unique link name.
    pub name: String,
    /// The link's inertial; `None` is a massless link.
    pub inertial: Option<InertialSpec>,
    /// Mesh file names of its visual elements.
    pub meshes: Vec<String>,
}

/// The joint types of URDF.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointType {
    /// Bounded rotation.
    Revolute,
    /// Unbounded rotation (one coordinate, no limits).
    Continuous,
    /// Translation.
    Prismatic,
    /// No motion: the child becomes a frame of the parent's body.
    Fixed,
    /// Six degrees of freedom (not supported yet).
    Floating,
    /// Planar motion (not supported yet).
    Planar,
}

/// A joint between two links.
#[derive(Clone, Debug, PartialEq)]
pub struct JointSpec {
    /// Unique joint name.
    pub name: String,
    /// Its type.
    pub kind: JointType,
    /// Parent link name.
    pub parent: String,
    /// Child link name.
    pub child: String,
    /// The joint frame in the parent link frame at zero position: `parent_from_joint`.
    pub origin: Se3,
    /// The child link's frame in the moved joint frame: `joint_from_child` (identity in URDF; DH tables
    /// use it for the constant part of a row that comes after the joint's motion).
    pub joint_from_child: Se3,
    /// The axis in the joint frame (normalised by `build`; must not be zero for moving joints).
    pub axis: Vec3,
    /// Lower position limit (`-inf` for none).
    pub lower: Real,
    /// Upper position limit (`+inf` for none).
    pub upper: Real,
    /// Velocity limit (`+inf` for none).
    pub velocity: Real,
    /// Effort limit (`+inf` for none).
    pub effort: Real,
    /// `(master joint, multiplier, offset)`: this joint's position is `multiplier * q_master + offset`.
    pub mimic: Option<(String, Real, Real)>,
    /// Viscous damping coefficient.
    pub damping: Real,
    /// Coulomb friction.
    pub friction: Real,
    /// Rotor inertia reflected to the joint.
    pub armature: Real,
}

impl JointSpec {
    /// A joint with default properties: unit z axis, no limits, no mimic, no friction.
    pub fn new(name: &str, kind: JointType, parent: &str, child: &str, origin: Se3) -> Self {
        JointSpec {
            name: name.into(),
            kind,
            parent: parent.into(),
            child: child.into(),
            origin,
            joint_from_child: Se3::identity(),
            axis: Vec3::z(),
            lower: Real::NEG_INFINITY,
            upper: Real::INFINITY,
            velocity: Real::INFINITY,
            effort: Real::INFINITY,
            mimic: None,
            damping: 0.0,
            friction: 0.0,
            armature: 0.0,
        }
    }

    fn is_moving(&self) -> bool {
        matches!(self.kind, JointType::Revolute | JointType::Continuous | JointType::Prismatic)
    }
}

/// Collects links and joints, then builds a [`Model`].
#[derive(Clone, Debug, Default)]
pub struct ModelBuilder {
    /// The robot's name.
    pub name: String,
    /// Links, in declaration order.
    pub links: Vec<LinkSpec>,
    /// Joints, in declaration order.
    pub joints: Vec<JointSpec>,
    /// The default end-effector link, if the description names one.
    pub end_effector: Option<String>,
}

/// The most links (and the most joints) a model may have: 100,000. Memory is linear in the model size
/// (about 3 KB per link for the model, a `Data` and the URDF document), so this bounds what a hostile
/// description can take to a few hundred MB; larger descriptions are refused with [`Error::Model`].
pub const MAX_LINKS: usize = 100_000;

fn model_err(element: String, message: impl Into<String>) -> Error {
    Error::Model { element, message: message.into() }
}

/// What happens to one joint in the built model.
#[derive(Clone, Copy, PartialEq)]
enum Role {
    /// Rigid: the origin times the joint's motion at a locked position.
    Rigid(Real),
    Moving,
}

impl ModelBuilder {
    /// An empty builder for a robot called `name`.
    pub fn new(name: &str) -> Self {
        ModelBuilder { name: name.into(), ..Default::default() }
    }

    /// Adds a link.
    pub fn add_link(&mut self, link: LinkSpec) -> &mut Self {
        self.links.push(link);
        self
    }

    /// Adds a joint.
    pub fn add_joint(&mut self, joint: JointSpec) -> &mut Self {
        self.joints.push(joint);
        self
    }

    /// Builds the whole tree.
    pub fn build(&self) -> Result<Model> {
        self.build_chain(None, None)
    }

    /// Builds the model rooted at link `base` (default: the tree's root), keeping only the joints on the
    /// path from `base` to link `tip` movable (default: all joints). Every other joint is locked at its
    /// neutral position (0, or the mid-limit when 0 is outside the limits). Links outside `base`'s
    /// subtree are dropped. `base` must be an ancestor of `tip`.
    pub fn build_chain(&self, base: Option<&str>, tip: Option<&str>) -> Result<Model> {
        self.validate()?;
        let link_index: HashMap<&str, usize> =
            self.links.iter().enumerate().map(|(i, l)| (l.name.as_str(), i)).collect();
        // parent joint of each link, children joints of each link
        let mut parent_joint: Vec<Option<usize>> = vec![None; self.links.len()];
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); self.links.len()];
        for (j, joint) in self.joints.iter().enumerate() {
            let c = link_index[joint.child.as_str()];
            let p = link_index[joint.parent.as_str()];
            if let Some(other) = parent_joint[c] {
                return Err(model_err(
                    format!("link '{}'", joint.child),
                    format!("is the child of two joints ('{}' and '{}')", self.joints[other].name, joint.name),
                ));
            }
            parent_joint[c] = Some(j);
            children[p].push(j);
        }
        let roots: Vec<usize> = (0..self.links.len()).filter(|&l| parent_joint[l].is_none()).collect();
        if roots.is_empty() {
            return Err(model_err("the kinematic tree".into(), "has no root link: the joints form a cycle"));
        }
        if roots.len() > 1 {
            let names: Vec<&str> = roots.iter().map(|&l| self.links[l].name.as_str()).collect();
            return Err(model_err(
                "the kinematic tree".into(),
                format!("has {} root links ({}); a robot has exactly one", roots.len(), names.join(", ")),
            ));
        }
        // every link must be reachable from the root (otherwise it sits on a cycle)
        let mut reached = vec![false; self.links.len()];
        let mut stack = vec![roots[0]];
        while let Some(l) = stack.pop() {
            reached[l] = true;
            for &j in &children[l] {
                stack.push(link_index[self.joints[j].child.as_str()]);
            }
        }
        if let Some(l) = reached.iter().position(|r| !r) {
            return Err(model_err(format!("link '{}'", self.links[l].name), "lies on a cycle of joints"));
        }

        let find_link = |name: &str| {
            link_index.get(name).copied().ok_or_else(|| Error::UnknownName {
                kind: "link",
                name: name.into(),
                hint: crate::model::suggest(name, self.links.iter().map(|l| l.name.as_str())),
            })
        };
        let root = match base {
            Some(b) => find_link(b)?,
            None => roots[0],
        };
        // The joints below the chosen base (the others are dropped with their links).
        let mut in_subtree = vec![false; self.joints.len()];
        let mut stack = vec![root];
        while let Some(l) = stack.pop() {
            for &j in &children[l] {
                in_subtree[j] = true;
                stack.push(link_index[self.joints[j].child.as_str()]);
            }
        }
        // The role of every joint: moving, or rigid at a locked position.
        let mut role: Vec<Role> =
            self.joints.iter().map(|j| if j.is_moving() { Role::Moving } else { Role::Rigid(0.0) }).collect();
        // Joints outside the subtree of `root` are dropped: lock them, so that a mimic of one is locked too.
        if base.is_some() {
            let mut in_subtree = vec![false; self.joints.len()];
            let mut stack = vec![root];
            while let Some(l) = stack.pop() {
                for &j in &children[l] {
                    in_subtree[j] = true;
                    stack.push(link_index[self.joints[j].child.as_str()]);
                }
            }
            for (j, r) in role.iter_mut().enumerate() {
                if *r == Role::Moving && !in_subtree[j] {
                    *r = Role::Rigid(neutral_of(&self.joints[j]));
                }
            }
        }
        let mut tip_link = None;
        if let Some(t) = tip {
            let tl = find_link(t)?;
            tip_link = Some(tl);
            let mut on_path = vec![false; self.joints.len()];
            let mut l = tl;
            while l != root {
                match parent_joint[l] {
                    Some(j) => {
                        on_path[j] = true;
                        l = link_index[self.joints[j].parent.as_str()];
                    }
                    None => {
                        return Err(model_err(
                            format!("link '{t}'"),
                            format!("is not below the base link '{}'", self.links[root].name),
                        ))
                    }
                }
            }
            for (j, r) in role.iter_mut().enumerate() {
                if *r == Role::Moving && !on_path[j] {
                    *r = Role::Rigid(neutral_of(&self.joints[j]));
                }
            }
        }
        let joint_index: HashMap<&str, usize> =
            self.joints.iter().enumerate().map(|(i, j)| (j.name.as_str(), i)).collect();
        // Mimic joints follow their master; a mimic of a rigid master is rigid at the mimicked value.
        let mut mimic_of: Vec<Option<(usize, Real, Real)>> = vec![None; self.joints.len()];
        for (j, joint) in self.joints.iter().enumerate() {
            if let (Some((m, mult, off)), true) = (&joint.mimic, joint.is_moving()) {
                let mj = *joint_index.get(m.as_str()).ok_or_else(|| {
                    model_err(format!("joint '{}'", joint.name), format!("mimics unknown joint '{m}'"))
                })?;
                mimic_of[j] = Some((mj, *mult, *off));
            }
        }
        // Resolve mimic chains to their ultimate master, each joint once (linear in the number of joints),
        // detecting mimic cycles. state: 0 = not seen, 1 = on the current walk, 2 = resolved.
        let mut ultimate: Vec<Option<(usize, Real, Real)>> = vec![None; self.joints.len()];
        let mut state = vec![0u8; self.joints.len()];
        let mut walk: Vec<usize> = Vec::new();
        for j in 0..self.joints.len() {
            if mimic_of[j].is_none() || state[j] == 2 {
                continue;
            }
            let name_j = || format!("joint '{}'", self.joints[j].name);
            walk.clear();
            let mut m = j;
            while let Some((next, _, _)) = mimic_of[m] {
                if state[m] == 2 {
                    break;
                }
                if state[m] == 1 {
                    return Err(model_err(name_j(), "mimic joints form a cycle"));
                }
                state[m] = 1;
                walk.push(m);
                m = next;
            }
            // q_m = mult * q_master + off
            let (master, mut mult, mut off) = match ultimate[m] {
                Some(u) => u,
                None => (m, 1.0, 0.0),
            };
            if !self.joints[master].is_moving() {
                return Err(model_err(
                    name_j(),
                    format!("mimics joint '{}', which does not move", self.joints[master].name),
                ));
            }
            // unwind: q_w = mult_w * q_next + off_w = (mult_w * mult) q_master + (mult_w * off + off_w)
            for &w in walk.iter().rev() {
                let (_, mult_w, off_w) = mimic_of[w].expect("the walk holds mimic joints");
                off = mult_w * off + off_w;
                mult *= mult_w;
                if !mult.is_finite() || !off.is_finite() {
                    return Err(model_err(name_j(), "the composed mimic multiplier or offset is not finite"));
                }
                ultimate[w] = Some((master, mult, off));
                state[w] = 2;
            }
        }
        for j in 0..self.joints.len() {
            if let Some((m, mult, off)) = ultimate[j] {
                // (a mimic joint locked by chain extraction while its master moves stays locked)
                if !in_subtree[m] {
                    // the master was cut away with the links above the base: follow its neutral value
                    role[j] = Role::Rigid(mult * neutral_of(&self.joints[m]) + off);
                } else if let Role::Rigid(qm) = role[m] {
                    role[j] = Role::Rigid(mult * qm + off);
                }
            }
        }

        // Depth-first traversal from the root: parents-first joint order.
        let mut model = Model {
            name: self.name.clone(),
            joint_names: vec!["universe".into()],
            parents: vec![0],
            kinds: vec![JointKind::Base],
            parent_from_joint: vec![Se3::identity()],
            inertias: vec![Inertia::zero()],
            coord: vec![0],
            coord_mult: vec![0.0],
            coord_offset: vec![0.0],
            nq: 0,
            coord_joint: Vec::new(),
            coord_names: Vec::new(),
            lower: Vec::new(),
            upper: Vec::new(),
            velocity_limits: Vec::new(),
            effort_limits: Vec::new(),
            armature: Vec::new(),
            damping: Vec::new(),
            friction: Vec::new(),
            frames: Vec::new(),
            gravity: Vec3::new(0.0, 0.0, -9.81),
            end_effector: 0,
            frame_lookup: Default::default(),
        };
        // model joint index of each spec joint (moving ones), link -> (model joint, joint_from_link)
        let mut model_joint_of: Vec<Option<usize>> = vec![None; self.joints.len()];
        let mut link_place: Vec<Option<(usize, Se3)>> = vec![None; self.links.len()];
        let mut link_depth = vec![0usize; self.links.len()];
        let mut order: Vec<usize> = Vec::new(); // links in traversal order
        link_place[root] = Some((0, Se3::identity()));
        // stack of (link, the joint that reaches it); a link is placed when popped, after its parent
        let mut stack: Vec<(usize, Option<usize>)> = vec![(root, None)];
        while let Some((l, via)) = stack.pop() {
            if let Some(j) = via {
                let joint = &self.joints[j];
                let p = link_index[joint.parent.as_str()];
                let (body, body_from_parent) = link_place[p].expect("a parent is placed before its children");
                let body_from_joint = body_from_parent * joint.origin;
                let axis = joint.axis.normalize();
                match role[j] {
                    Role::Rigid(q) => {
                        let motion = match joint.kind {
                            JointType::Revolute | JointType::Continuous => JointKind::Revolute { axis }.transform(q),
                            JointType::Prismatic => JointKind::Prismatic { axis }.transform(q),
                            _ => Se3::identity(),
                        };
                        link_place[l] = Some((body, body_from_joint * motion * joint.joint_from_child));
                        link_depth[l] = link_depth[p];
                    }
                    Role::Moving => {
                        // parents-first: `body` was created when an ancestor was popped, so body < k
                        let k = model.parents.len();
                        model_joint_of[j] = Some(k);
                        model.joint_names.push(joint.name.clone());
                        model.parents.push(body);
                        model.kinds.push(match joint.kind {
                            JointType::Prismatic => JointKind::Prismatic { axis },
                            _ => JointKind::Revolute { axis },
                        });
                        model.parent_from_joint.push(body_from_joint);
                        model.inertias.push(Inertia::zero());
                        model.coord.push(usize::MAX);
                        model.coord_mult.push(1.0);
                        model.coord_offset.push(0.0);
                        link_place[l] = Some((k, joint.joint_from_child));
                        link_depth[l] = link_depth[p] + 1;
                    }
                }
            }
            order.push(l);
            // push children in reverse so that the first-declared child is visited first
            for &j in children[l].iter().rev() {
                stack.push((link_index[self.joints[j].child.as_str()], Some(j)));
            }
        }
        // Independent coordinates in joint order; then mimic joints take their master's coordinate.
        let mut spec_of_model: Vec<usize> = vec![usize::MAX; model.parents.len()];
        for (j, mj) in model_joint_of.iter().enumerate() {
            if let Some(k) = mj {
                spec_of_model[*k] = j;
            }
        }
        for k in 1..model.parents.len() {
            let j = spec_of_model[k];
            if ultimate[j].is_some() {
                continue;
            }
            let joint = &self.joints[j];
            let c = model.nq;
            model.coord[k] = c;
            model.nq += 1;
            model.coord_joint.push(k);
            model.coord_names.push(joint.name.clone());
            let (lo, hi) = match joint.kind {
                JointType::Continuous => (Real::NEG_INFINITY, Real::INFINITY),
                _ => (joint.lower, joint.upper),
            };
            model.lower.push(lo);
            model.upper.push(hi);
            model.velocity_limits.push(joint.velocity);
            model.effort_limits.push(joint.effort);
            model.armature.push(joint.armature);
            model.damping.push(joint.damping);
            model.friction.push(joint.friction);
        }
        for k in 1..model.parents.len() {
            let j = spec_of_model[k];
            if let Some((m, mult, off)) = ultimate[j] {
                let mk = model_joint_of[m].expect("a moving mimic joint has a moving master");
                model.coord[k] = model.coord[mk];
                model.coord_mult[k] = mult;
                model.coord_offset[k] = off;
            }
        }
        // Frames (one per kept link) and inertias merged into their bodies.
        for &l in &order {
            let link = &self.links[l];
            let (body, body_from_link) = link_place[l].expect("every kept link is placed");
            model.frames.push(Frame {
                name: link.name.clone(),
                joint: body,
                joint_from_frame: body_from_link,
                meshes: link.meshes.clone(),
            });
            if let Some(inertial) = &link.inertial {
                let body_from_inertial = body_from_link * inertial.origin;
                let local = Inertia::from_com(inertial.mass, Vec3::zeros(), inertial.inertia);
                model.inertias[body] += local.transform(&body_from_inertial);
            }
        }
        // Default end effector: the named one, the tip, or the deepest leaf (last in order on ties).
        let ee_link = if let Some(name) = &self.end_effector { Some(find_link(name)?) } else { tip_link };
        model.end_effector = match ee_link {
            Some(l) => model.frames.iter().position(|f| f.name == self.links[l].name).unwrap_or(0),
            None => {
                let mut best = 0;
                for (fi, &l) in order.iter().enumerate() {
                    if link_depth[l] >= link_depth[order[best]] {
                        best = fi;
                    }
                }
                best
            }
        };
        model.index_frames();
        Ok(model)
    }

    /// Checks every link and joint on its own: names, numbers, axes, inertias, limits.
    fn validate(&self) -> Result<()> {
        if self.links.is_empty() {
            return Err(model_err("the robot".into(), "has no link"));
        }
        for (what, n) in [("links", self.links.len()), ("joints", self.joints.len())] {
            if n > MAX_LINKS {
                return Err(model_err(
                    "the robot".into(),
                    format!("has {n} {what}, more than armkit's limit of {MAX_LINKS}"),
                ));
            }
        }
        let mut seen = HashMap::new();
        for link in &self.links {
            if seen.insert(link.name.as_str(), ()).is_some() {
                return Err(model_err(format!("link '{}'", link.name), "is declared twice"));
            }
            if let Some(i) = &link.inertial {
                check_inertial(&link.name, i)?;
            }
        }
        let mut seen_j = HashMap::new();
        for joint in &self.joints {
            let el = || format!("joint '{}'", joint.name);
            if seen_j.insert(joint.name.as_str(), ()).is_some() {
                return Err(model_err(el(), "is declared twice"));
            }
            for (what, name) in [("parent", &joint.parent), ("child", &joint.child)] {
                if !seen.contains_key(name.as_str()) {
                    return Err(model_err(el(), format!("names {what} link '{name}', which does not exist")));
                }
            }
            if joint.parent == joint.child {
                return Err(model_err(el(), "is its own parent"));
            }
            match joint.kind {
                JointType::Floating | JointType::Planar => {
                    return Err(Error::Unsupported(format!(
                        "joint '{}' is {}; armkit models fixed-base arms with revolute, continuous, prismatic, fixed and mimic joints",
                        joint.name,
                        if joint.kind == JointType::Floating { "floating" } else { "planar" }
                    )))
                }
                _ => {}
            }
            let finite_origin = [&joint.origin, &joint.joint_from_child]
                .iter()
                .all(|t| t.rot.iter().chain(t.trans.iter()).all(|v| v.is_finite()));
            if !finite_origin {
                return Err(model_err(el(), "origin has a non-finite value"));
            }
            for t in [&joint.origin, &joint.joint_from_child] {
                check_magnitude(el(), "origin", t.trans.as_slice())?;
            }
            if joint.is_moving() {
                let n = joint.axis.norm();
                if !n.is_finite() || n < 1e-9 {
                    return Err(model_err(el(), format!("axis {:?} is zero or not finite", joint.axis.as_slice())));
                }
                if joint.kind != JointType::Continuous
                    && (joint.lower.is_nan() || joint.upper.is_nan() || joint.lower > joint.upper)
                {
                    return Err(model_err(el(), format!("limits lower = {} > upper = {}", joint.lower, joint.upper)));
                }
                for (what, v) in [
                    ("velocity limit", joint.velocity),
                    ("effort limit", joint.effort),
                    ("damping", joint.damping),
                    ("friction", joint.friction),
                    ("armature", joint.armature),
                ] {
                    if v.is_nan() || v < 0.0 {
                        return Err(model_err(el(), format!("{what} {v} is negative or NaN")));
                    }
                }
                if let Some((_, mult, off)) = &joint.mimic {
                    if !mult.is_finite() || !off.is_finite() {
                        return Err(model_err(el(), "mimic multiplier or offset is not finite"));
                    }
                }
            }
        }
        Ok(())
    }
}

/// The position a joint is locked at when it is off an extracted chain.
fn neutral_of(joint: &JointSpec) -> Real {
    let (lo, hi) = if joint.kind == JointType::Continuous {
        (Real::NEG_INFINITY, Real::INFINITY)
    } else {
        (joint.lower, joint.upper)
    };
    crate::model::neutral_value(lo, hi)
}

/// The negative eigenvalue (kg m^2) below which an inertia tensor is rejected as not positive semi-definite.
pub const INERTIA_SLACK: Real = 1e-7;

/// The largest magnitude a model accepts for a length (m), a mass (kg) or an inertia entry (kg m^2).
/// Finite but huge geometry overflows inside the algorithms (a Jacobian entry `L`, `J J^T ~ L^2`,
/// `m c^2` in the mass matrix) and an overflowed matrix can stall an iterative solver (issue 20), so a
/// value above `1e100` is refused at construction: every product of two or three such values stays finite.
pub const MAX_MAGNITUDE: Real = 1e100;

/// [`Error::Model`] when an entry of `values` exceeds [`MAX_MAGNITUDE`] in magnitude.
pub(crate) fn check_magnitude(element: String, what: &str, values: &[Real]) -> Result<()> {
    match values.iter().find(|v| v.abs() > MAX_MAGNITUDE) {
        Some(v) => {
            Err(model_err(element, format!("{what} has the value {v:e}, above the {MAX_MAGNITUDE:e} armkit accepts")))
        }
        None => Ok(()),
    }
}

fn check_inertial(link: &str, i: &InertialSpec) -> Result<()> {
    let el = || format!("link '{link}' inertial");
    if !i.mass.is_finite() || i.mass < 0.0 {
        return Err(model_err(el(), format!("mass {} is negative or not finite", i.mass)));
    }
    if i.inertia.iter().any(|v| !v.is_finite()) {
        return Err(model_err(el(), "inertia has a non-finite value"));
    }
    if !i.origin.rot.iter().chain(i.origin.trans.iter()).all(|v| v.is_finite()) {
        return Err(model_err(el(), "origin has a non-finite value"));
    }
    check_magnitude(el(), "mass", &[i.mass])?;
    check_magnitude(el(), "inertia", i.inertia.as_slice())?;
    check_magnitude(el(), "origin", i.origin.trans.as_slice())?;
    let sym = (i.inertia - i.inertia.transpose()).abs().max();
    let scale = i.inertia.abs().max().max(1e-12);
    if sym > 1e-9 * scale {
        return Err(model_err(el(), "inertia matrix is not symmetric"));
    }
    // Real description files carry rounding and placeholder tensors on tiny links (e.g. TIAGo's 1 mg
    // antennas, indefinite by 3.5e-8 kg m^2): indefiniteness below INERTIA_SLACK is accepted as it is,
    // since its effect on the mass matrix is far below any real link's contribution.
    let eig =
        crate::checked::symmetric_eigenvalues("inertia", i.inertia).map_err(|e| model_err(el(), e.to_string()))?;
    let min = eig.min();
    if min < -(1e-9 * scale + INERTIA_SLACK) {
        return Err(model_err(
            el(),
            format!("inertia matrix is not positive semi-definite (smallest eigenvalue {min:.3e})"),
        ));
    }
    Ok(())
}
