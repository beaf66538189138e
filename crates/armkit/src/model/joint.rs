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

    /// `parent_from_joint * transform(q)`: a joint's placement followed by its motion, with a fast path
    /// for revolute joints about a frame axis (`+-x`, `+-y`, `+-z`, the common case), which rotate two
    /// columns of the placement instead of multiplying two rotation matrices.
    #[inline(always)]
    pub fn placed_transform(&self, parent_from_joint: &Se3, q: Real) -> Se3 {
        let r = &parent_from_joint.rot;
        match self {
            JointKind::Revolute { axis } => {
                let (s, c) = q.sin_cos();
                let (a, b, k) = if axis.y == 0.0 && axis.z == 0.0 {
                    (1, 2, axis.x) // R Rx: col1 = c r1 + s r2, col2 = c r2 - s r1
                } else if axis.x == 0.0 && axis.z == 0.0 {
                    (2, 0, axis.y) // R Ry: col2 = c r2 + s r0, col0 = c r0 - s r2
                } else if axis.x == 0.0 && axis.y == 0.0 {
                    (0, 1, axis.z) // R Rz: col0 = c r0 + s r1, col1 = c r1 - s r0
                } else {
                    return Se3 { rot: r * axis_angle_to_matrix(axis, q), trans: parent_from_joint.trans };
                };
                // a unit axis along -e rotates by -q about e
                let s = s * k;
                let (ca, cb) = (r.column(a).into_owned(), r.column(b).into_owned());
                let mut rot = *r;
                rot.set_column(a, &(ca * c + cb * s));
                rot.set_column(b, &(cb * c - ca * s));
                Se3 { rot, trans: parent_from_joint.trans }
            }
            JointKind::Prismatic { axis } => Se3 { rot: *r, trans: parent_from_joint.trans + r * (axis * q) },
            JointKind::Base => *parent_from_joint,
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
