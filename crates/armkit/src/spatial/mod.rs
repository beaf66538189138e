//! Spatial algebra: rotations, rigid transforms (SE(3)), twists ([`Motion`]), wrenches ([`Force`]),
//! rigid-body inertias ([`Inertia`]), and orientation / pose errors ([`pose_error`]).
//!
//! Rotations are plain functions over [`crate::math::Mat3`] and arrays in [`rotation`]: the matrix is the
//! hub every representation converts to and from (quaternion `[w, x, y, z]`, scalar first; axis-angle;
//! rotation vector; roll-pitch-yaw `Rz(y) Ry(p) Rx(r)`; ZYZ Euler angles), and quaternions also convert
//! directly to and from axis-angle and rotation vectors. Each function documents its singular cases.
//!
//! Conventions (used everywhere in armkit):
//! - a 6-vector is `[linear; angular]`: a twist `[v; w]`, a wrench `[f; n]`;
//! - a transform `a_from_b` maps coordinates in frame `b` to frame `a`, and transforms compose right to
//!   left: `world_from_tool = world_from_link * link_from_tool`;
//! - a twist expressed in frame `b` has `v` = the velocity of the point at `b`'s origin and `w` the angular
//!   velocity, both in `b`'s axes; a wrench in frame `b` has the moment about `b`'s origin.

pub mod inertia;
pub mod motion;
pub mod pose_error;
pub mod rotation;
pub mod se3;

pub use inertia::Inertia;
pub use motion::{Force, Motion};
pub use se3::Se3;
