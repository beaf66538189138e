//! Rotations: SO(3) exp/log and its Jacobians, and the representations armkit converts between
//! (matrix, unit quaternion, axis-angle, rotation vector, roll-pitch-yaw, ZYZ Euler angles).

use crate::math::{skew, unskew, Mat3, Real, Vec3};

/// The URDF roll-pitch-yaw convention: `R = Rz(yaw) * Ry(pitch) * Rx(roll)` (fixed axes X, Y, Z).
pub fn rpy_to_matrix(roll: Real, pitch: Real, yaw: Real) -> Mat3 {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    Mat3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// Rodrigues' formula for a unit `axis` and an `angle`: `R = I + sin(t) [a]x + (1 - cos(t)) [a]x^2`.
#[inline]
pub fn axis_angle_to_matrix(axis: &Vec3, angle: Real) -> Mat3 {
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    let (x, y, z) = (axis.x, axis.y, axis.z);
    Mat3::new(
        c + t * x * x,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        c + t * y * y,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        c + t * z * z,
    )
}

/// The exponential of so(3): the rotation by `|w|` about `w/|w|` (the identity for `w = 0`).
pub fn exp_so3(w: &Vec3) -> Mat3 {
    let t2 = w.norm_squared();
    let t = t2.sqrt();
    if t < 1e-8 {
        // Second-order Taylor expansion: I + [w] + [w]^2 / 2
        let s = skew(w);
        return Mat3::identity() + s + s * s * 0.5;
    }
    axis_angle_to_matrix(&(w / t), t)
}

/// The logarithm of SO(3): the rotation vector `w` (|w| in [0, pi]) with `exp_so3(w) = r`.
/// Accurate near the identity and near a half turn (where the axis is read from the symmetric part).
pub fn log_so3(r: &Mat3) -> Vec3 {
    let c = ((r.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    let v = unskew(r); // = sin(t) * axis
    let s = v.norm();
    let t = s.atan2(c);
    if t < 1e-6 {
        // t / sin t ~ 1 + t^2/6
        return v * (1.0 + t * t / 6.0);
    }
    if t < 3.0 {
        return v * (t / s);
    }
    // Near pi: (R + R^T)/2 - cos(t) I = (1 - cos t) a a^T; take the best-conditioned column.
    let b = (r + r.transpose()) * 0.5 - Mat3::identity() * c;
    let k = if b[(0, 0)] >= b[(1, 1)] && b[(0, 0)] >= b[(2, 2)] {
        0
    } else if b[(1, 1)] >= b[(2, 2)] {
        1
    } else {
        2
    };
    let mut a: Vec3 = b.column(k).into_owned();
    a /= a.norm();
    // The sign of the axis follows the skew part (sin t a); at exactly pi either sign is a valid log.
    if a.dot(&v) < 0.0 {
        a = -a;
    }
    a * t
}

/// The left Jacobian of SO(3): `J(w) = I + (1 - cos t)/t^2 [w] + (t - sin t)/t^3 [w]^2`, `t = |w|`.
/// It maps a body twist's linear part to the translation of `exp`: `p = J(w) v`.
pub fn left_jacobian_so3(w: &Vec3) -> Mat3 {
    let t2 = w.norm_squared();
    let t = t2.sqrt();
    let s = skew(w);
    let (a, b) = if t < 1e-4 {
        (0.5 - t2 / 24.0, 1.0 / 6.0 - t2 / 120.0)
    } else {
        ((1.0 - t.cos()) / t2, (t - t.sin()) / (t2 * t))
    };
    Mat3::identity() + s * a + s * s * b
}

/// The inverse of [`left_jacobian_so3`]:
/// `J^-1(w) = I - [w]/2 + (1 - (t/2) cot(t/2)) / t^2 [w]^2`.
pub fn left_jacobian_inv_so3(w: &Vec3) -> Mat3 {
    let t2 = w.norm_squared();
    let t = t2.sqrt();
    let s = skew(w);
    let b = if t < 1e-4 {
        1.0 / 12.0 + t2 / 720.0
    } else {
        let h = 0.5 * t;
        (1.0 - h * h.cos() / h.sin()) / t2
    };
    Mat3::identity() - s * 0.5 + s * s * b
}

/// Roll-pitch-yaw angles `(roll, pitch, yaw)` of `r = Rz(yaw) Ry(pitch) Rx(roll)`, pitch in
/// `[-pi/2, pi/2]`. At gimbal lock (`|pitch| = pi/2`) only `yaw -/+ roll` is defined: roll is set to 0.
pub fn matrix_to_rpy(r: &Mat3) -> (Real, Real, Real) {
    let sp = (-r[(2, 0)]).clamp(-1.0, 1.0);
    let cp = (r[(0, 0)] * r[(0, 0)] + r[(1, 0)] * r[(1, 0)]).sqrt();
    let pitch = sp.atan2(cp);
    if cp < 1e-10 {
        // gimbal lock: R = Rz(yaw) Ry(+-pi/2) Rx(roll) depends on yaw -/+ roll only
        let yaw = (-r[(0, 1)]).atan2(r[(1, 1)]);
        return (0.0, pitch, yaw);
    }
    let roll = r[(2, 1)].atan2(r[(2, 2)]);
    let yaw = r[(1, 0)].atan2(r[(0, 0)]);
    (roll, pitch, yaw)
}

/// ZYZ Euler angles `(a, b, c)` of `r = Rz(a) Ry(b) Rz(c)`, `b` in `[0, pi]`. At `b = 0` or `pi` only
/// `a +/- c` is defined: `c` is set to 0.
pub fn matrix_to_zyz(r: &Mat3) -> (Real, Real, Real) {
    let cb = r[(2, 2)].clamp(-1.0, 1.0);
    let sb = (r[(0, 2)] * r[(0, 2)] + r[(1, 2)] * r[(1, 2)]).sqrt();
    let b = sb.atan2(cb);
    if sb < 1e-10 {
        // R = Rz(a +/- c) (times Ry(pi) for b = pi)
        let a = if cb > 0.0 { r[(1, 0)].atan2(r[(0, 0)]) } else { (-r[(1, 0)]).atan2(-r[(0, 0)]) };
        return (a, b, 0.0);
    }
    let a = r[(1, 2)].atan2(r[(0, 2)]);
    let c = r[(2, 1)].atan2(-r[(2, 0)]);
    (a, b, c)
}

/// `R = Rz(a) Ry(b) Rz(c)`.
pub fn zyz_to_matrix(a: Real, b: Real, c: Real) -> Mat3 {
    axis_angle_to_matrix(&Vec3::z(), a) * axis_angle_to_matrix(&Vec3::y(), b) * axis_angle_to_matrix(&Vec3::z(), c)
}
