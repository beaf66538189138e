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

    /// The inverse adjoint `Ad^-1 = Ad(self^-1) = [R^T, -R^T [t]x; 0, R^T]` (twists in `a` to twists in `b`).
    pub fn adjoint_inv(&self) -> Mat6 {
        let rt = self.rot.transpose();
        let mut a = Mat6::zeros();
        a.fixed_view_mut::<3, 3>(0, 0).copy_from(&rt);
        a.fixed_view_mut::<3, 3>(3, 3).copy_from(&rt);
        a.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-(rt * skew(&self.trans))));
        a
    }

    /// The 6x6 wrench transform (the "forces transformation"), `Ad^-T = [R, 0; [t]x R, R]` acting on
    /// `[f; n]`: `(self.act_force(f)).to_vec() == self.force_adjoint() * f.to_vec()`. It is the matrix that
    /// keeps power invariant: `<Ad v, Ad^-T f> = <v, f>`.
    pub fn force_adjoint(&self) -> Mat6 {
        let mut a = Mat6::zeros();
        a.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rot);
        a.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rot);
        a.fixed_view_mut::<3, 3>(3, 0).copy_from(&(skew(&self.trans) * self.rot));
        a
    }

    /// [`Se3::act_motion`] on a 6-vector twist `[v; w]` in `b`, returning it in `a`: `Ad * xi`.
    #[inline]
    pub fn act_motion_vec(&self, xi: &Vec6) -> Vec6 {
        self.act_motion(&Motion::from_vec(xi)).to_vec()
    }

    /// [`Se3::inv_act_motion`] on a 6-vector twist in `a`, returning it in `b`: `Ad^-1 * xi`.
    #[inline]
    pub fn inv_act_motion_vec(&self, xi: &Vec6) -> Vec6 {
        self.inv_act_motion(&Motion::from_vec(xi)).to_vec()
    }

    /// [`Se3::act_force`] on a 6-vector wrench `[f; n]` in `b`, returning it in `a`: `Ad^-T * w`.
    #[inline]
    pub fn act_force_vec(&self, w: &Vec6) -> Vec6 {
        self.act_force(&Force::from_vec(w)).to_vec()
    }

    /// [`Se3::inv_act_force`] on a 6-vector wrench in `a`, returning it in `b`: `Ad^T * w`.
    #[inline]
    pub fn inv_act_force_vec(&self, w: &Vec6) -> Vec6 {
        self.inv_act_force(&Force::from_vec(w)).to_vec()
    }

    /// The geodesic (constant body twist, a screw motion) from `a` (`t = 0`) to `b` (`t = 1`):
    /// `a * exp(t log(a^-1 b))`. Values of `t` outside `[0, 1]` extrapolate along the same screw. When the
    /// relative rotation is a half turn the direction is the one chosen by [`rotation::log_so3`].
    pub fn interpolate(a: &Se3, b: &Se3, t: Real) -> Se3 {
        a.compose(&Se3::exp(&(a.inv_compose(b).log() * t)))
    }

    /// A transform from six uniform samples in `[0, 1)`: a uniformly distributed rotation from `u[0..3]`
    /// ([`rotation::quat_from_uniform`]) and a translation uniform in the cube `[-half_extent, half_extent]^3`
    /// from `u[3..6]`. For tests and sampling (armkit itself has no random number generator).
    pub fn from_uniform(u: [Real; 6], half_extent: Real) -> Se3 {
        let rot = rotation::unit_quat_to_matrix(rotation::quat_from_uniform([u[0], u[1], u[2]]));
        let trans = Vec3::new(u[3], u[4], u[5]).map(|x| (2.0 * x - 1.0) * half_extent);
        Se3 { rot, trans }
    }

    /// From a translation and a quaternion `[w, x, y, z]` (normalised first; errors as
    /// [`rotation::quat_to_matrix`]).
    pub fn from_trans_quat(trans: Vec3, quat: [Real; 4]) -> crate::Result<Se3> {
        crate::error::check_finite("translation", trans.as_slice())?;
        Ok(Se3 { rot: rotation::quat_to_matrix(quat)?, trans })
    }

    /// The rotation as a unit quaternion `[w, x, y, z]` in canonical sign ([`rotation::matrix_to_quat`]).
    pub fn quat(&self) -> [Real; 4] {
        rotation::matrix_to_quat(&self.rot)
    }

    /// The Jacobian of the SE(3) log under a body-side perturbation (Pinocchio's `Jlog6`):
    /// `log(self * exp(d)) ~ log(self) + J_r^-1(log self) d`, see [`right_jacobian_inv_se3`]. Singular
    /// at a rotation by a half turn.
    pub fn jlog6(&self) -> Mat6 {
        right_jacobian_inv_se3(&self.log())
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

/// The coefficients of Barfoot's `Q(rho, phi)` (State Estimation for Robotics, 2017, eq. 7.86):
/// `c1 = (t - sin t)/t^3`, `c2 = (t^2 + 2 cos t - 2)/(2 t^4)`, `c3 = (2 t - 3 sin t + t cos t)/(2 t^5)`.
/// Below `t = 1/2` the closed forms lose digits to cancellation, so their Taylor series are summed:
/// `c1 = sum (-1)^j t^2j/(2j+3)!`, `c2 = sum (-1)^j t^2j/(2j+4)!`, `c3 = sum (-1)^j (j+1) t^2j/(2j+5)!`
/// (nine terms: truncation below `1e-20`).
fn q_coefficients(t: Real) -> (Real, Real, Real) {
    let t2 = t * t;
    if t < 0.5 {
        let (mut c1, mut c2, mut c3) = (0.0, 0.0, 0.0);
        let mut p = 1.0 / 6.0; // (-1)^j t^2j / (2j+3)!
        for j in 0..9 {
            let n = (2 * j + 3) as Real;
            c1 += p;
            c2 += p / (n + 1.0);
            c3 += p * (j + 1) as Real / ((n + 1.0) * (n + 2.0));
            p *= -t2 / ((n + 1.0) * (n + 2.0));
        }
        (c1, c2, c3)
    } else {
        let (s, c) = t.sin_cos();
        ((t - s) / (t2 * t), (t2 + 2.0 * c - 2.0) / (2.0 * t2 * t2), (2.0 * t - 3.0 * s + t * c) / (2.0 * t2 * t2 * t))
    }
}

/// Barfoot's `Q(rho, phi)`: the upper-right block of the SE(3) left Jacobian,
/// `Q = [rho]/2 + c1 ([phi][rho] + [rho][phi] + [phi][rho][phi]) + c2 ([phi]^2[rho] + [rho][phi]^2
/// - 3 [phi][rho][phi]) + c3 ([phi][rho][phi]^2 + [phi]^2[rho][phi])`.
fn q_block(xi: &Vec6) -> Mat3 {
    let rho = skew(&Vec3::new(xi[0], xi[1], xi[2]));
    let w = Vec3::new(xi[3], xi[4], xi[5]);
    let phi = skew(&w);
    let (c1, c2, c3) = q_coefficients(w.norm());
    let prp = phi * rho * phi;
    let pp = phi * phi;
    rho * 0.5
        + (phi * rho + rho * phi + prp) * c1
        + (pp * rho + rho * pp - prp * 3.0) * c2
        + (prp * phi + pp * rho * phi) * c3
}

/// The left Jacobian of SE(3) for `xi = [v; w]`: `exp(xi + d) ~ exp(J_l(xi) d) exp(xi)`,
/// `J_l = [J_l(w), Q; 0, J_l(w)]` (Barfoot 2017, eq. 7.85; `J_l(w)` = [`rotation::left_jacobian_so3`]).
pub fn left_jacobian_se3(xi: &Vec6) -> Mat6 {
    let j = rotation::left_jacobian_so3(&Vec3::new(xi[3], xi[4], xi[5]));
    let mut m = Mat6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&j);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&j);
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&q_block(xi));
    m
}

/// The inverse of [`left_jacobian_se3`]: `[J^-1, -J^-1 Q J^-1; 0, J^-1]`. It is the Jacobian of the SE(3)
/// log under a world-side perturbation: `log(exp(d) T) ~ log(T) + J_l^-1(log T) d`. Singular at `|w| = 2 pi`
/// (never reached by [`Se3::log`], whose `|w| <= pi`).
pub fn left_jacobian_inv_se3(xi: &Vec6) -> Mat6 {
    let ji = rotation::left_jacobian_inv_so3(&Vec3::new(xi[3], xi[4], xi[5]));
    let mut m = Mat6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&ji);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&ji);
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-(ji * q_block(xi) * ji)));
    m
}

/// The right Jacobian of SE(3): `J_r(xi) = J_l(-xi)`, `exp(xi + d) ~ exp(xi) exp(J_r(xi) d)`.
#[inline]
pub fn right_jacobian_se3(xi: &Vec6) -> Mat6 {
    left_jacobian_se3(&(-xi))
}

/// The inverse of [`right_jacobian_se3`], `J_l^-1(-xi)`: the Jacobian of the SE(3) log under a body-side
/// perturbation, `log(T exp(d)) ~ log(T) + J_r^-1(log T) d` (see [`Se3::jlog6`]).
#[inline]
pub fn right_jacobian_inv_se3(xi: &Vec6) -> Mat6 {
    left_jacobian_inv_se3(&(-xi))
}
