//! Rigid transforms: the group SE(3), its exponential and logarithm, and the 6x6 adjoint.

use crate::math::{skew, Mat3, Mat4, Mat6, Real, Vec3, Vec6};
use crate::spatial::rotation;
use crate::spatial::{Force, Motion};

/// A rigid transform `a_from_b`: `p_a = rot * p_b + trans`.
///
/// Stored as a rotation matrix and a translation (as the homogeneous matrix `[rot trans; 0 1]`), which
/// keeps composition and point transforms cheap.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Se3 {
    /// The rotation `R_ab` (columns: `b`'s axes in `a`'s coordinates).
    pub rot: Mat3,
    /// The position of `b`'s origin in `a`'s coordinates.
    pub trans: Vec3,
}

impl Default for Se3 {
    fn default() -> Self {
        Self::identity()
    }
}

impl Se3 {
    /// The identity transform.
    #[inline]
    pub fn identity() -> Self {
        Se3 { rot: Mat3::identity(), trans: Vec3::zeros() }
    }

    /// A transform from a rotation and a translation.
    #[inline]
    pub fn new(rot: Mat3, trans: Vec3) -> Self {
        Se3 { rot, trans }
    }

    /// A pure translation.
    #[inline]
    pub fn from_translation(trans: Vec3) -> Self {
        Se3 { rot: Mat3::identity(), trans }
    }

    /// A pure rotation.
    #[inline]
    pub fn from_rotation(rot: Mat3) -> Self {
        Se3 { rot, trans: Vec3::zeros() }
    }

    /// The URDF `<origin xyz rpy>`: `R = Rz(yaw) Ry(pitch) Rx(roll)`, then the translation.
    pub fn from_xyz_rpy(xyz: Vec3, rpy: Vec3) -> Self {
        Se3 { rot: rotation::rpy_to_matrix(rpy.x, rpy.y, rpy.z), trans: xyz }
    }

    /// Composition: `(a_from_b * b_from_c) = a_from_c`.
    #[inline]
    pub fn compose(&self, other: &Se3) -> Se3 {
        Se3 { rot: self.rot * other.rot, trans: self.rot * other.trans + self.trans }
    }

    /// The inverse: `b_from_a` for `self = a_from_b`.
    #[inline]
    pub fn inverse(&self) -> Se3 {
        let rt = self.rot.transpose();
        Se3 { rot: rt, trans: -(rt * self.trans) }
    }

    /// `self.inverse() * other` without forming the inverse.
    #[inline]
    pub fn inv_compose(&self, other: &Se3) -> Se3 {
        let rt = self.rot.transpose();
        Se3 { rot: rt * other.rot, trans: rt * (other.trans - self.trans) }
    }

    /// Maps a point from `b` to `a` coordinates: `R p + t`.
    #[inline]
    pub fn act_point(&self, p: &Vec3) -> Vec3 {
        self.rot * p + self.trans
    }

    /// Maps a point from `a` to `b` coordinates: `R^T (p - t)`.
    #[inline]
    pub fn inv_act_point(&self, p: &Vec3) -> Vec3 {
        self.rot.tr_mul(&(p - self.trans))
    }

    /// A twist in `b` to the same twist in `a`: `w_a = R w_b`, `v_a = R v_b + t x w_a`.
    #[inline]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let ang = self.rot * m.ang;
        Motion { lin: self.rot * m.lin + self.trans.cross(&ang), ang }
    }

    /// A twist in `a` to the same twist in `b` (the inverse of [`Se3::act_motion`]).
    #[inline]
    pub fn inv_act_motion(&self, m: &Motion) -> Motion {
        Motion { lin: self.rot.tr_mul(&(m.lin - self.trans.cross(&m.ang))), ang: self.rot.tr_mul(&m.ang) }
    }

    /// A wrench in `b` to the same wrench in `a`: `f_a = R f_b`, `n_a = R n_b + t x f_a`.
    #[inline]
    pub fn act_force(&self, f: &Force) -> Force {
        let lin = self.rot * f.lin;
        Force { lin, ang: self.rot * f.ang + self.trans.cross(&lin) }
    }

    /// A wrench in `a` to the same wrench in `b` (the inverse of [`Se3::act_force`]).
    #[inline]
    pub fn inv_act_force(&self, f: &Force) -> Force {
        Force { lin: self.rot.tr_mul(&f.lin), ang: self.rot.tr_mul(&(f.ang - self.trans.cross(&f.lin))) }
    }

    /// The 4x4 homogeneous matrix `[R t; 0 1]`.
    pub fn to_homogeneous(&self) -> Mat4 {
        let mut m = Mat4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rot);
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.trans);
        m
    }

    /// Writes the homogeneous matrix row-major into `out[0..16]` (numpy's C order).
    #[inline]
    pub fn write_row_major(&self, out: &mut [Real]) {
        for r in 0..3 {
            out[4 * r] = self.rot[(r, 0)];
            out[4 * r + 1] = self.rot[(r, 1)];
            out[4 * r + 2] = self.rot[(r, 2)];
            out[4 * r + 3] = self.trans[r];
        }
        out[12] = 0.0;
        out[13] = 0.0;
        out[14] = 0.0;
        out[15] = 1.0;
    }

    /// Reads a homogeneous matrix, checking that it is a rigid transform: finite, bottom row `[0 0 0 1]`
    /// and `R^T R = I`, `det R = 1` to within `tol` (use about `1e-6`).
    pub fn from_homogeneous(m: &Mat4, tol: Real) -> crate::Result<Se3> {
        if m.iter().any(|v| !v.is_finite()) {
            return Err(crate::Error::invalid("transform", "contains a non-finite value"));
        }
        let bottom = [m[(3, 0)], m[(3, 1)], m[(3, 2)], m[(3, 3)] - 1.0];
        if bottom.iter().any(|v| v.abs() > tol) {
            return Err(crate::Error::invalid("transform", "bottom row is not [0, 0, 0, 1]"));
        }
        let rot: Mat3 = m.fixed_view::<3, 3>(0, 0).into_owned();
        let ortho = (rot.transpose() * rot - Mat3::identity()).abs().max();
        if ortho > tol || (rot.determinant() - 1.0).abs() > tol {
            return Err(crate::Error::invalid(
                "transform",
                format!("rotation block is not a rotation (|R^T R - I| = {ortho:.2e}, det = {:.6})", rot.determinant()),
            ));
        }
        Ok(Se3 { rot, trans: m.fixed_view::<3, 1>(0, 3).into_owned() })
    }

    /// The 6x6 adjoint acting on twists `[v; w]`: `Ad = [R, [t]x R; 0, R]`, so that
    /// `(self.act_motion(m)).to_vec() == self.adjoint() * m.to_vec()`. Wrenches transform by `Ad^-T`.
    pub fn adjoint(&self) -> Mat6 {
        let mut a = Mat6::zeros();
        a.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rot);
        a.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rot);
        a.fixed_view_mut::<3, 3>(0, 3).copy_from(&(skew(&self.trans) * self.rot));
        a
    }

    /// The exponential map of se(3): the transform reached by following the constant twist
    /// `xi = [v; w]` (body-fixed) for unit time. `exp(log(T)) = T`.
    pub fn exp(xi: &Vec6) -> Se3 {
        let v = Vec3::new(xi[0], xi[1], xi[2]);
        let w = Vec3::new(xi[3], xi[4], xi[5]);
        let rot = rotation::exp_so3(&w);
        Se3 { rot, trans: rotation::left_jacobian_so3(&w) * v }
    }

    /// The logarithm of SE(3): the twist `[v; w]` with `exp(xi) = self`, `|w| <= pi`.
    pub fn log(&self) -> Vec6 {
        let w = rotation::log_so3(&self.rot);
        let v = rotation::left_jacobian_inv_so3(&w) * self.trans;
        Vec6::new(v.x, v.y, v.z, w.x, w.y, w.z)
    }

    /// True when both parts are within `tol` (max abs entry) of `other`.
    pub fn approx_eq(&self, other: &Se3, tol: Real) -> bool {
        (self.rot - other.rot).abs().max() <= tol && (self.trans - other.trans).abs().max() <= tol
    }
}

impl std::ops::Mul for Se3 {
    type Output = Se3;
    #[inline]
    fn mul(self, rhs: Se3) -> Se3 {
        self.compose(&rhs)
    }
}

impl std::ops::Mul<&Se3> for &Se3 {
    type Output = Se3;
    #[inline]
    fn mul(self, rhs: &Se3) -> Se3 {
        self.compose(rhs)
    }
}
