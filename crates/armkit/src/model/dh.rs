//! Denavit-Hartenberg tables (standard and modified conventions) turned into a [`ModelBuilder`].
//!
//! Standard DH (Siciliano et al., sec. 2.8.2): `F_{i-1}_from_F_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)`,
//! the joint acting on `theta_i` (revolute) or `d_i` (prismatic) about/along `z_{i-1}`.
//! Modified DH (Craig): `F_{i-1}_from_F_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)`, the joint
//! acting about/along `z_i`. The joint variable adds to the row's `theta` (or `d`), which acts as an offset.
//!
//! A row may carry the joint's armature, viscous damping and Coulomb friction (as in a Robotics Toolbox
//! `RevoluteDH(Jm=.., G=.., B=.., Tc=..)` link: armature `G^2 Jm`, damping `G^2 B`, friction `|G Tc|`).
//!
//! The built model has links `base` (`F_0`) and `link1 .. linkN` (`F_i`, the DH frames), joints
//! `joint1 .. jointN`, and the default end effector `linkN`.

use crate::math::{Mat3, Real, Vec3};
use crate::model::{InertialSpec, JointSpec, JointType, LinkSpec, ModelBuilder};
use crate::spatial::rotation::axis_angle_to_matrix;
use crate::spatial::Se3;
use crate::{Error, Result};

/// Which DH convention a table uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DhConvention {
    /// Standard (distal) DH.
    Standard,
    /// Modified (proximal, Craig's) DH.
    Modified,
}

/// One row of a DH table, with the joint's type, limits and optional inertial parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct DhRow {
    /// Link length `a` (m).
    pub a: Real,
    /// Link twist `alpha` (rad).
    pub alpha: Real,
    /// Link offset `d` (m); the offset added to `q` for a prismatic joint.
    pub d: Real,
    /// Joint angle offset `theta` (rad), added to `q` for a revolute joint.
    pub theta: Real,
    /// True for a prismatic joint.
    pub prismatic: bool,
    /// Position limits `(lower, upper)`; `None` for unbounded (continuous) revolute joints.
    pub limits: Option<(Real, Real)>,
    /// Velocity limit (`inf` for none).
    pub velocity: Real,
    /// Effort limit (`inf` for none).
    pub effort: Real,
    /// `(mass, com in F_i, inertia about the com in F_i's axes)`.
    pub inertial: Option<(Real, Vec3, Mat3)>,
    /// Reflected motor inertia `G^2 J_m` on the joint (kg m^2; kg for a prismatic joint), default 0.
    pub armature: Real,
    /// Viscous friction `D` (`tau_f = -D qd`, N m s/rad), default 0.
    pub damping: Real,
    /// Coulomb friction `F_c` (`tau_f = -F_c sign(qd)`, N m), default 0.
    pub friction: Real,
}

impl DhRow {
    /// A revolute row with no limits and no inertial.
    pub fn revolute(a: Real, alpha: Real, d: Real, theta: Real) -> Self {
        DhRow {
            a,
            alpha,
            d,
            theta,
            prismatic: false,
            limits: None,
            velocity: Real::INFINITY,
            effort: Real::INFINITY,
            inertial: None,
            armature: 0.0,
            damping: 0.0,
            friction: 0.0,
        }
    }
}

fn rx(t: Real) -> Se3 {
    Se3::from_rotation(axis_angle_to_matrix(&Vec3::x(), t))
}
fn rz(t: Real) -> Se3 {
    Se3::from_rotation(axis_angle_to_matrix(&Vec3::z(), t))
}
fn tx(a: Real) -> Se3 {
    Se3::from_translation(Vec3::new(a, 0.0, 0.0))
}
fn tz(d: Real) -> Se3 {
    Se3::from_translation(Vec3::new(0.0, 0.0, d))
}

/// Builds a [`ModelBuilder`] from a DH table.
///
/// Errors: an empty table, a non-finite number, `lower > upper`, a negative mass.
pub fn builder_from_dh(name: &str, rows: &[DhRow], convention: DhConvention) -> Result<ModelBuilder> {
    if rows.is_empty() {
        return Err(Error::Model { element: "DH table".into(), message: "has no row".into() });
    }
    let mut b = ModelBuilder::new(name);
    b.add_link(LinkSpec { name: "base".into(), ..Default::default() });
    for (i, r) in rows.iter().enumerate() {
        let el = format!("DH row {}", i + 1);
        if ![r.a, r.alpha, r.d, r.theta].iter().all(|v| v.is_finite()) {
            return Err(Error::Model { element: el, message: "a, alpha, d and theta must be finite".into() });
        }
        let (origin, post) = match (convention, r.prismatic) {
            (DhConvention::Standard, false) => (rz(r.theta), tz(r.d) * tx(r.a) * rx(r.alpha)),
            (DhConvention::Standard, true) => (rz(r.theta), tz(r.d) * tx(r.a) * rx(r.alpha)),
            (DhConvention::Modified, false) => (rx(r.alpha) * tx(r.a) * rz(r.theta), tz(r.d)),
            (DhConvention::Modified, true) => (rx(r.alpha) * tx(r.a) * rz(r.theta), tz(r.d)),
        };
        let parent = if i == 0 { "base".to_string() } else { format!("link{i}") };
        let child = format!("link{}", i + 1);
        let kind = match (r.prismatic, r.limits) {
            (true, _) => JointType::Prismatic,
            (false, Some(_)) => JointType::Revolute,
            (false, None) => JointType::Continuous,
        };
        let mut j = JointSpec::new(&format!("joint{}", i + 1), kind, &parent, &child, origin);
        j.joint_from_child = post;
        if let Some((lo, hi)) = r.limits {
            if lo.is_nan() || hi.is_nan() || lo > hi {
                return Err(Error::Model { element: el, message: format!("limits lower = {lo} > upper = {hi}") });
            }
            j.lower = lo;
            j.upper = hi;
        }
        j.velocity = r.velocity;
        j.effort = r.effort;
        for (what, v) in [("armature", r.armature), ("damping", r.damping), ("friction", r.friction)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::Model { element: el, message: format!("{what} {v} must be finite and >= 0") });
            }
        }
        (j.armature, j.damping, j.friction) = (r.armature, r.damping, r.friction);
        b.add_joint(j);
        let inertial =
            r.inertial.map(|(mass, com, inertia)| InertialSpec { mass, origin: Se3::from_translation(com), inertia });
        b.add_link(LinkSpec { name: child.clone(), inertial, meshes: Vec::new() });
        b.end_effector = Some(child);
    }
    Ok(b)
}
