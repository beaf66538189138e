//! Joint kinds: the motion a joint allows, its transform and its motion subspace.

use crate::math::{Real, Vec3};
use crate::spatial::rotation::axis_angle_to_matrix;
use crate::spatial::{Motion, Se3};

/// A one-degree-of-freedom joint, with its unit axis in the joint frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointKind {
    /// The fixed base entry (index 0 of a model); never a moving joint.
    Base,
    /// Rotation by `q` (rad) about `axis` (revolute and continuous URDF joints).
    Revolute {
        /// Unit axis in the joint frame.
        axis: Vec3,
    },
    /// Translation by `q` (m) along `axis`.
    Prismatic {
        /// Unit axis in the joint frame.
        axis: Vec3,
    },
}

impl JointKind {
    /// The joint's motion `joint_from_child` at position `q`: a rotation `exp([axis] q)` or a translation
    /// `axis q`.
    #[inline]
    pub fn transform(&self, q: Real) -> Se3 {
        match self {
            JointKind::Revolute { axis } => Se3::from_rotation(axis_angle_to_matrix(axis, q)),
            JointKind::Prismatic { axis } => Se3::from_translation(axis * q),
            JointKind::Base => Se3::identity(),
        }
    }

    /// The motion subspace `S` (a unit twist in the joint/child frame): `[0; axis]` for a revolute joint,
    /// `[axis; 0]` for a prismatic one. The joint's twist is `S qd`.
    #[inline]
    pub fn motion_subspace(&self) -> Motion {
        match self {
            JointKind::Revolute { axis } => Motion { lin: Vec3::zeros(), ang: *axis },
            JointKind::Prismatic { axis } => Motion { lin: *axis, ang: Vec3::zeros() },
            JointKind::Base => Motion::zero(),
        }
    }

    /// The unit axis (zero for the base).
    #[inline]
    pub fn axis(&self) -> Vec3 {
        match self {
            JointKind::Revolute { axis } | JointKind::Prismatic { axis } => *axis,
            JointKind::Base => Vec3::zeros(),
        }
    }

    /// True for a revolute joint.
    #[inline]
    pub fn is_revolute(&self) -> bool {
        matches!(self, JointKind::Revolute { .. })
    }
}
