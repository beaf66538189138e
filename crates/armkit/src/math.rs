//! The numeric vocabulary of armkit. This is the only file that names the scalar type and the
//! fixed-size aliases; everything else imports them from here, so a generic scalar later touches one file.

/// The scalar type of every computation (SI units, radians).
pub type Real = f64;
/// A 3-vector (a point, a direction, a linear or angular velocity).
pub type Vec3 = nalgebra::Vector3<Real>;
/// A 3x3 matrix (a rotation, an inertia tensor, a skew operator).
pub type Mat3 = nalgebra::Matrix3<Real>;
/// A 4x4 matrix (a homogeneous transform, at the API boundary only).
pub type Mat4 = nalgebra::Matrix4<Real>;
/// A 6-vector: a twist `[v; w]` or a wrench `[f; n]` (linear part first).
pub type Vec6 = nalgebra::Vector6<Real>;
/// A 6x6 matrix: an adjoint, a spatial inertia, a task-space inertia.
pub type Mat6 = nalgebra::Matrix6<Real>;
/// A dynamically sized vector (joint positions, velocities, torques).
pub type DVec = nalgebra::DVector<Real>;
/// A dynamically sized matrix (Jacobians `6 x nq`, mass matrices `nq x nq`).
pub type DMat = nalgebra::DMatrix<Real>;
/// A 6 x n matrix with a fixed number of rows (Jacobians).
pub type Mat6X = nalgebra::Matrix6xX<Real>;
/// A unit quaternion (nalgebra stores it as `[x, y, z, w]`; armkit's API speaks `w, x, y, z`).
pub type Quat = nalgebra::UnitQuaternion<Real>;
/// nalgebra's isometry, for interop with other nalgebra code (armkit itself uses [`crate::spatial::Se3`]).
pub type Iso3 = nalgebra::Isometry3<Real>;

/// The skew-symmetric (cross-product) matrix: `skew(a) * b == a.cross(&b)`.
#[inline]
pub fn skew(a: &Vec3) -> Mat3 {
    Mat3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// The inverse of [`skew`]: the vector of the skew-symmetric part of `m`, `(m - m^T)/2`.
#[inline]
pub fn unskew(m: &Mat3) -> Vec3 {
    Vec3::new(m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)]) * 0.5
}
