//! Stage 2, contact: the environment's forces at the state, `F_n = max(0, k d^p (1 + c d_dot))` on each
//! sphere touching a plane with a regularised Coulomb `F_t`, plus the disturbance wrenches `w(t)`
//! ([`contact`]). Planes (a wall, a table) are touched by spheres on the robot's frames; each contact
//! force acts on the robot at the contact point, through its body (an [`ExternalWrench`] at the frame's
//! origin, which the dynamics maps by `J^T`).

use super::data::{Forces, SimData};
use super::model::SimModel;
use crate::algo::{self, ExternalWrench};
use crate::data::Data;
use crate::math::{Real, Vec3, Vec6};
use crate::model::Model;
use crate::spatial::Force;
use crate::{Error, Result};

/// Stage 2 at the step's state `(t, q, qd)`: writes `forces.contacts`, `forces.wrenches` (the contacts'
/// then the disturbances') and `contact_wrench`, the contacts' total `[f; (x - o) x f]` about the log
/// frame's origin `o`. With contacts, `kin` then holds the placements and twists at the state.
pub fn contact(model: &SimModel, data: &mut SimData) -> Result<()> {
    environment_at(model, &mut data.kin, data.t, &data.q, &data.qd, &mut data.forces)?;
    let contacts = &data.forces.contacts;
    data.contact_wrench = if contacts.is_empty() {
        Vec6::zeros()
    } else {
        total_wrench(contacts, &world_from_joint_frame_origin(model.robot(), &data.kin, model.ee_frame()))
    };
    Ok(())
}

/// The contact forces and disturbance wrenches at any state `(t, q, qd)` (also an integrator stage's).
/// An `Error::Invalid` when a disturbance is non-finite (or its function fails).
pub fn environment_at(
    model: &SimModel,
    kin: &mut Data,
    t: Real,
    q: &[Real],
    qd: &[Real],
    forces: &mut Forces,
) -> Result<()> {
    let robot = model.robot();
    forces.wrenches.clear();
    forces.contacts.clear();
    if model.max_contacts() > 0 {
        algo::forward_velocity(robot, kin, q, qd);
        contact_forces(
            robot,
            kin,
            model.planes(),
            model.points(),
            model.effects().friction_velocity,
            &mut forces.contacts,
            &mut forces.wrenches,
        );
    }
    for d in model.disturbances() {
        let w = d.profile.wrench(t)?;
        if w.iter().any(|v| !v.is_finite()) {
            return Err(Error::invalid("disturbance", format!("non-finite wrench at t = {t}")));
        }
        forces.wrenches.push(ExternalWrench::new(d.frame, w.fixed_rows::<3>(0).into(), w.fixed_rows::<3>(3).into()));
    }
    Ok(())
}

/// A half-space bounded by a plane: the environment occupies `n . (x - p) < 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// A point `p` of the plane, world frame (m).
    pub point: Vec3,
    /// The unit normal `n`, world axes, pointing out of the environment (towards the free side).
    pub normal: Vec3,
    /// The stiffness `k` of the Hunt-Crossley law (N/m^exponent; N/m for the default exponent 1).
    pub stiffness: Real,
    /// The Hunt-Crossley damping `c` (s/m): the normal force is `k d^p (1 + c d_dot)`, so `k c` is a
    /// viscous coefficient (N s/m for p = 1) that fades with the penetration.
    pub damping: Real,
    /// The Coulomb friction coefficient `mu` (dimensionless).
    pub friction: Real,
    /// The exponent `p` of the penetration (1 = linear spring, 1.5 = Hertz).
    pub exponent: Real,
}

impl Plane {
    /// A plane through `point` with outward normal `normal` (normalised here), a linear (`p = 1`) law.
    /// Errors: a zero or non-finite normal, a negative stiffness, damping or friction.
    pub fn new(point: Vec3, normal: Vec3, stiffness: Real, damping: Real, friction: Real) -> Result<Self> {
        let p = Plane { point, normal, stiffness, damping, friction, exponent: 1.0 };
        p.validated()
    }

    /// The plane with its normal normalised, or an `Error::Invalid` naming the bad field.
    pub fn validated(mut self) -> Result<Self> {
        crate::error::check_finite("plane point", self.point.as_slice())?;
        crate::error::check_finite("plane normal", self.normal.as_slice())?;
        let len = self.normal.norm();
        if len < 1e-12 {
            return Err(Error::invalid("plane normal", "is zero"));
        }
        self.normal /= len;
        for (what, v) in
            [("plane stiffness", self.stiffness), ("plane damping", self.damping), ("plane friction", self.friction)]
        {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(what, format!("{v} is not a finite value >= 0")));
            }
        }
        if !(self.exponent.is_finite() && self.exponent >= 1.0) {
            return Err(Error::invalid("plane exponent", format!("{} is not >= 1", self.exponent)));
        }
        Ok(self)
    }
}

/// A sphere on a frame of the robot that can touch the planes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactPoint {
    /// The frame (an index into `model.frames`).
    pub frame: usize,
    /// The sphere's centre in the frame's axes, relative to its origin (m).
    pub offset: Vec3,
    /// The sphere's radius (m), >= 0 (0: a point).
    pub radius: Real,
}

/// One active contact: the force the environment applies to the robot at a point, world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactForce {
    /// The contact point's frame.
    pub frame: usize,
    /// The joint whose body carries it.
    pub joint: usize,
    /// The point where the force acts: the deepest point of the sphere, world frame (m).
    pub point: Vec3,
    /// The force (N), world axes.
    pub force: Vec3,
}

/// The contact forces at the state whose placements and body twists are in `data`
/// (`world_from_joint`, `v`, as after [`crate::algo::forward_velocity`]).
///
/// For a sphere of centre `s` and radius `r` and a plane `(p, n)`: the penetration is
/// `d = r - n . (s - p)`; when `d > 0` the contact point is `x = s - r n`, its velocity `v_x` (world),
/// `d_dot = -n . v_x`, and
///
/// `F_n = max(0, k d^p (1 + c d_dot))`, `F_t = -mu F_n v_t / sqrt(|v_t|^2 + v_s^2)`,
///
/// with `v_t` the tangential part of `v_x` and `v_s` the friction velocity scale (m/s). The force
/// `F_n n + F_t` is pushed to `contacts` and, as a wrench at the frame's origin `o` (moment
/// `(x - o) x F`), to `wrenches`. Both are cleared first; no allocation within their capacity
/// (`planes.len() * points.len()`).
#[allow(clippy::too_many_arguments)]
pub fn contact_forces(
    model: &Model,
    data: &Data,
    planes: &[Plane],
    points: &[ContactPoint],
    friction_velocity: Real,
    contacts: &mut Vec<ContactForce>,
    wrenches: &mut Vec<ExternalWrench>,
) {
    contacts.clear();
    for cp in points {
        let fr = &model.frames[cp.frame];
        let world_from_joint = &data.world_from_joint[fr.joint];
        let centre_joint = fr.joint_from_frame.act_point(&cp.offset);
        let centre = world_from_joint.act_point(&centre_joint);
        for pl in planes {
            let d = cp.radius - pl.normal.dot(&(centre - pl.point));
            if d <= 0.0 {
                continue;
            }
            let x = centre - pl.normal * cp.radius;
            // the velocity of the body point at x: v_spatial.lin + w x x (world axes)
            let v_spatial = world_from_joint.act_motion(&data.v[fr.joint]);
            let v_x = v_spatial.lin + v_spatial.ang.cross(&x);
            let vn = pl.normal.dot(&v_x);
            let d_dot = -vn;
            let f_n = (pl.stiffness * d.powf(pl.exponent) * (1.0 + pl.damping * d_dot)).max(0.0);
            let v_t = v_x - pl.normal * vn;
            let f_t = v_t * (-pl.friction * f_n / (v_t.norm_squared() + friction_velocity * friction_velocity).sqrt());
            let force = pl.normal * f_n + f_t;
            contacts.push(ContactForce { frame: cp.frame, joint: fr.joint, point: x, force });
        }
    }
    for c in contacts.iter() {
        let o = world_from_joint_frame_origin(model, data, c.frame);
        wrenches.push(ExternalWrench { frame: c.frame, wrench: Force::new(c.force, (c.point - o).cross(&c.force)) });
    }
}

/// The world position of frame `frame`'s origin from the joint placements in `data`.
#[inline]
pub fn world_from_joint_frame_origin(model: &Model, data: &Data, frame: usize) -> Vec3 {
    let fr = &model.frames[frame];
    data.world_from_joint[fr.joint].act_point(&fr.joint_from_frame.trans)
}

/// The sum of the contact forces as one wrench `[f; n]` in world axes, moment about `origin` (world).
pub fn total_wrench(contacts: &[ContactForce], origin: &Vec3) -> Vec6 {
    let mut f = Vec3::zeros();
    let mut n = Vec3::zeros();
    for c in contacts {
        f += c.force;
        n += (c.point - origin).cross(&c.force);
    }
    Vec6::new(f.x, f.y, f.z, n.x, n.y, n.z)
}
