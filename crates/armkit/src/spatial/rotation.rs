//! Rotations: SO(3) exp/log and its Jacobians, and the representations armkit converts between
//! (matrix, unit quaternion, axis-angle, rotation vector, roll-pitch-yaw, ZYZ Euler angles).

use crate::error::check_finite;
use crate::math::{skew, unskew, Mat3, Real, Vec3};
use crate::{Error, Result};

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
    // a = (1 - cos t)/t^2 = 2 sin^2(t/2)/t^2 (no cancellation); b = (t - sin t)/t^3 by its series near 0,
    // where the difference cancels.
    let a = if t < 1e-4 {
        0.5 - t2 / 24.0
    } else {
        let sh = (0.5 * t).sin();
        2.0 * sh * sh / t2
    };
    let b = if t < 1e-2 { 1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0 } else { (t - t.sin()) / (t2 * t) };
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

/// Below this `cos(pitch)` (roll-pitch-yaw) or `sin(b)` (ZYZ) the Euler angles are treated as locked
/// (`4 eps`: setting the free angle to 0 there moves the rebuilt matrix by no more than rounding).
pub const GIMBAL_LOCK_TOL: Real = 4.0 * Real::EPSILON;

/// Roll-pitch-yaw angles `(roll, pitch, yaw)` of `r = Rz(yaw) Ry(pitch) Rx(roll)`: pitch in
/// `[-pi/2, pi/2]`, roll and yaw in `(-pi, pi]`.
///
/// `pitch = atan2(-r20, hypot(r00, r10))`, `roll = atan2(r21, r22)`, and yaw is read from the second column
/// of `r Rx(roll)^T = Rz(yaw) Ry(pitch)`, i.e. `yaw = atan2(r02 sin(roll) - r01 cos(roll), r11 cos(roll) -
/// r12 sin(roll))`, which stays well conditioned near gimbal lock: `rpy_to_matrix(matrix_to_rpy(r)) = r`
/// to rounding for every rotation. At gimbal lock (`cos(pitch) < GIMBAL_LOCK_TOL`, `pitch = +-pi/2`) only
/// `yaw -/+ roll` is defined: roll is set to 0 and yaw carries the whole rotation about z.
pub fn matrix_to_rpy(r: &Mat3) -> (Real, Real, Real) {
    let sp = (-r[(2, 0)]).clamp(-1.0, 1.0);
    let cp = (r[(0, 0)] * r[(0, 0)] + r[(1, 0)] * r[(1, 0)]).sqrt();
    let pitch = sp.atan2(cp);
    let roll = if cp < GIMBAL_LOCK_TOL { 0.0 } else { r[(2, 1)].atan2(r[(2, 2)]) };
    let (sr, cr) = roll.sin_cos();
    // r Rx(roll)^T = Rz(yaw) Ry(pitch), whose second column is [-sin(yaw), cos(yaw), 0]
    let yaw = (r[(0, 2)] * sr - r[(0, 1)] * cr).atan2(r[(1, 1)] * cr - r[(1, 2)] * sr);
    (roll, pitch, yaw)
}

/// ZYZ Euler angles `(a, b, c)` of `r = Rz(a) Ry(b) Rz(c)`: `b` in `[0, pi]`, `a` and `c` in `(-pi, pi]`.
///
/// `b = atan2(hypot(r02, r12), r22)`, `c = atan2(r21, -r20)`, and `a` is read from the second column of
/// `r Rz(c)^T = Rz(a) Ry(b)`, `a = atan2(-(r00 sin c + r01 cos c), r10 sin c + r11 cos c)`, which stays well
/// conditioned near the singularity: `zyz_to_matrix(matrix_to_zyz(r)) = r` to rounding. At `b = 0` or
/// `b = pi` (`sin b < GIMBAL_LOCK_TOL`) only `a + c` (resp. `a - c`) is defined: `c` is set to 0.
pub fn matrix_to_zyz(r: &Mat3) -> (Real, Real, Real) {
    let cb = r[(2, 2)].clamp(-1.0, 1.0);
    let sb = (r[(0, 2)] * r[(0, 2)] + r[(1, 2)] * r[(1, 2)]).sqrt();
    let b = sb.atan2(cb);
    let c = if sb < GIMBAL_LOCK_TOL { 0.0 } else { r[(2, 1)].atan2(-r[(2, 0)]) };
    let (sc, cc) = c.sin_cos();
    // r Rz(c)^T = Rz(a) Ry(b), whose second column is [-sin(a), cos(a), 0]
    let a = (-(r[(0, 0)] * sc + r[(0, 1)] * cc)).atan2(r[(1, 0)] * sc + r[(1, 1)] * cc);
    (a, b, c)
}

/// `R = Rz(a) Ry(b) Rz(c)`.
pub fn zyz_to_matrix(a: Real, b: Real, c: Real) -> Mat3 {
    axis_angle_to_matrix(&Vec3::z(), a) * axis_angle_to_matrix(&Vec3::y(), b) * axis_angle_to_matrix(&Vec3::z(), c)
}

/// The right Jacobian of SO(3): `J_r(w) = J_l(-w) = J_l(w)^T`. It relates a perturbation of the rotation
/// vector to a body-side increment: `exp(w + d) ~ exp(w) exp(J_r(w) d)`.
#[inline]
pub fn right_jacobian_so3(w: &Vec3) -> Mat3 {
    left_jacobian_so3(&(-w))
}

/// The inverse of [`right_jacobian_so3`]: `J_r^-1(w) = J_l^-1(-w)`. This is the Jacobian of the SO(3) log
/// under a body-side perturbation: `log(R exp(d)) ~ log(R) + J_r^-1(log R) d`.
#[inline]
pub fn right_jacobian_inv_so3(w: &Vec3) -> Mat3 {
    left_jacobian_inv_so3(&(-w))
}

/// The Jacobian of the SO(3) log under a world-side perturbation:
/// `log(exp(d) R) ~ log(R) + J_l^-1(log R) d` (`J_l^-1` = [`left_jacobian_inv_so3`]). Singular at a half
/// turn (`|log R| = pi`), where the log itself is discontinuous.
#[inline]
pub fn log_so3_jacobian_world(r: &Mat3) -> Mat3 {
    left_jacobian_inv_so3(&log_so3(r))
}

/// The Jacobian of the SO(3) log under a body-side perturbation:
/// `log(R exp(d)) ~ log(R) + J_r^-1(log R) d` (`J_r^-1` = [`right_jacobian_inv_so3`]; Pinocchio's `Jlog3`).
/// Singular at a half turn.
#[inline]
pub fn log_so3_jacobian_body(r: &Mat3) -> Mat3 {
    right_jacobian_inv_so3(&log_so3(r))
}

// ---------------------------------------------------------------------------------------------------------
// Rotation vector and axis-angle
// ---------------------------------------------------------------------------------------------------------

/// The axis returned for a zero rotation, where any axis is valid: `+x = [1, 0, 0]`.
pub const DEFAULT_AXIS: Vec3 = Vec3::new(1.0, 0.0, 0.0);

/// The rotation of the rotation vector `w` (axis `w/|w|`, angle `|w|`): an alias of [`exp_so3`].
#[inline]
pub fn rotvec_to_matrix(w: &Vec3) -> Mat3 {
    exp_so3(w)
}

/// The rotation vector of `r`, `|w|` in `[0, pi]`: an alias of [`log_so3`]. At a half turn both `w` and
/// `-w` are valid; the sign then follows the (tiny) skew part of `r`.
#[inline]
pub fn matrix_to_rotvec(r: &Mat3) -> Vec3 {
    log_so3(r)
}

/// The axis and angle `(a, t)` of a rotation matrix, `t` in `[0, pi]`, `|a| = 1`, `r = Rodrigues(a, t)`.
///
/// Singular cases: at `t = 0` any axis is valid and [`DEFAULT_AXIS`] (`+x`) is returned; at `t = pi` both
/// `a` and `-a` are valid (see [`log_so3`]).
pub fn matrix_to_axis_angle(r: &Mat3) -> (Vec3, Real) {
    rotvec_to_axis_angle(&log_so3(r))
}

/// Splits a rotation vector into `(axis, angle)`, angle `|w|`; [`DEFAULT_AXIS`] for `w = 0`.
pub fn rotvec_to_axis_angle(w: &Vec3) -> (Vec3, Real) {
    let t = w.norm();
    if t > 1e-150 {
        (w / t, t)
    } else {
        (DEFAULT_AXIS, 0.0)
    }
}

// ---------------------------------------------------------------------------------------------------------
// Unit quaternions, scalar first: q = [w, x, y, z] = [cos(t/2), sin(t/2) a]
// ---------------------------------------------------------------------------------------------------------

/// Normalises a quaternion `[w, x, y, z]` to unit length.
///
/// Errors: [`Error::NonFinite`] for a NaN/infinite entry, [`Error::Invalid`] for the zero quaternion. Any
/// other scale is accepted (the input is divided by its largest entry before normalising, so tiny or
/// huge quaternions do not under/overflow).
pub fn quat_normalize(q: [Real; 4]) -> Result<[Real; 4]> {
    check_finite("quaternion", &q)?;
    let m = q.iter().fold(0.0, |m: Real, v| m.max(v.abs()));
    if m == 0.0 {
        return Err(Error::invalid("quaternion", "the zero quaternion is not a rotation"));
    }
    let s = q.map(|v| v / m);
    let n = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2] + s[3] * s[3]).sqrt();
    Ok(s.map(|v| v / n))
}

/// The canonical sign of a unit quaternion (`q` and `-q` are the same rotation): `w > 0`, or, when
/// `w = 0` (a half turn), the first non-zero entry of `[x, y, z]` positive.
pub fn quat_canonical(q: [Real; 4]) -> [Real; 4] {
    let first = q.iter().copied().find(|v| *v != 0.0).unwrap_or(0.0);
    if first < 0.0 {
        q.map(|v| -v)
    } else {
        q
    }
}

/// The rotation matrix of a quaternion `[w, x, y, z]` (normalised first, see [`quat_normalize`]):
/// `R = (w^2 - e.e) I + 2 e e^T + 2 w [e]x`, `e = [x, y, z]`. `q` and `-q` give the same matrix.
pub fn quat_to_matrix(q: [Real; 4]) -> Result<Mat3> {
    Ok(unit_quat_to_matrix(quat_normalize(q)?))
}

/// [`quat_to_matrix`] for a quaternion already known to be of unit length (no check, no normalisation).
#[inline]
pub fn unit_quat_to_matrix(q: [Real; 4]) -> Mat3 {
    let [w, x, y, z] = q;
    let (xx, yy, zz) = (x * x, y * y, z * z);
    let (xy, xz, yz) = (x * y, x * z, y * z);
    let (wx, wy, wz) = (w * x, w * y, w * z);
    Mat3::new(
        1.0 - 2.0 * (yy + zz),
        2.0 * (xy - wz),
        2.0 * (xz + wy),
        2.0 * (xy + wz),
        1.0 - 2.0 * (xx + zz),
        2.0 * (yz - wx),
        2.0 * (xz - wy),
        2.0 * (yz + wx),
        1.0 - 2.0 * (xx + yy),
    )
}

/// The unit quaternion `[w, x, y, z]` of a rotation matrix, in canonical sign ([`quat_canonical`]).
///
/// Shepperd's method: of `4w^2 = 1 + tr R` and `4x^2 = 1 + 2 R_00 - tr R` (and `y`, `z` alike) the largest
/// is taken by a square root and the other three entries follow from the off-diagonal sums and differences,
/// so no division is by less than `1/2`. Exact for a rotation; for a slightly non-orthogonal `r` the result
/// is normalised (project a noisy matrix with [`nearest_rotation`] first for the best estimate).
pub fn matrix_to_quat(r: &Mat3) -> [Real; 4] {
    let (r00, r11, r22) = (r[(0, 0)], r[(1, 1)], r[(2, 2)]);
    let tr = r00 + r11 + r22;
    let q = if tr >= r00 && tr >= r11 && tr >= r22 {
        let w2 = 2.0 * (1.0 + tr).max(0.0).sqrt(); // 4 w
        [0.25 * w2, (r[(2, 1)] - r[(1, 2)]) / w2, (r[(0, 2)] - r[(2, 0)]) / w2, (r[(1, 0)] - r[(0, 1)]) / w2]
    } else if r00 >= r11 && r00 >= r22 {
        let x4 = 2.0 * (1.0 + 2.0 * r00 - tr).max(0.0).sqrt(); // 4 x
        [(r[(2, 1)] - r[(1, 2)]) / x4, 0.25 * x4, (r[(0, 1)] + r[(1, 0)]) / x4, (r[(0, 2)] + r[(2, 0)]) / x4]
    } else if r11 >= r22 {
        let y4 = 2.0 * (1.0 + 2.0 * r11 - tr).max(0.0).sqrt(); // 4 y
        [(r[(0, 2)] - r[(2, 0)]) / y4, (r[(0, 1)] + r[(1, 0)]) / y4, 0.25 * y4, (r[(1, 2)] + r[(2, 1)]) / y4]
    } else {
        let z4 = 2.0 * (1.0 + 2.0 * r22 - tr).max(0.0).sqrt(); // 4 z
        [(r[(1, 0)] - r[(0, 1)]) / z4, (r[(0, 2)] + r[(2, 0)]) / z4, (r[(1, 2)] + r[(2, 1)]) / z4, 0.25 * z4]
    };
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    quat_canonical(q.map(|v| v / n))
}

/// The Hamilton product `a * b` of quaternions `[w, x, y, z]`: the rotation `R(a) R(b)`.
#[inline]
pub fn quat_mul(a: [Real; 4], b: [Real; 4]) -> [Real; 4] {
    let [aw, ax, ay, az] = a;
    let [bw, bx, by, bz] = b;
    [
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    ]
}

/// The conjugate `[w, -x, -y, -z]`: the inverse rotation of a unit quaternion.
#[inline]
pub fn quat_conj(q: [Real; 4]) -> [Real; 4] {
    [q[0], -q[1], -q[2], -q[3]]
}

/// The unit quaternion of a unit `axis` and an `angle`: `[cos(t/2), sin(t/2) a]` (not canonicalised: an
/// angle beyond `pi` gives `w < 0`).
#[inline]
pub fn axis_angle_to_quat(axis: &Vec3, angle: Real) -> [Real; 4] {
    let (s, c) = (0.5 * angle).sin_cos();
    [c, s * axis.x, s * axis.y, s * axis.z]
}

/// The axis and angle `(a, t)` of a quaternion (normalised first), `t = 2 atan2(|e|, |w|)` in `[0, pi]`:
/// the sign of `q` is chosen with `w >= 0`. At `t = 0` the axis is [`DEFAULT_AXIS`].
pub fn quat_to_axis_angle(q: [Real; 4]) -> Result<(Vec3, Real)> {
    Ok(rotvec_to_axis_angle(&quat_to_rotvec(q)?))
}

/// The unit quaternion of the rotation vector `w` (axis `w/|w|`, angle `|w|`):
/// `[cos(|w|/2), sin(|w|/2) w/|w|]` (the series `[1 - t^2/8, (1/2 - t^2/48) w]` near 0).
pub fn rotvec_to_quat(w: &Vec3) -> [Real; 4] {
    let t2 = w.norm_squared();
    let t = t2.sqrt();
    let (c, k) = if t < 1e-4 {
        (1.0 - t2 / 8.0 + t2 * t2 / 384.0, 0.5 - t2 / 48.0)
    } else {
        let (s, c) = (0.5 * t).sin_cos();
        (c, s / t)
    };
    [c, k * w.x, k * w.y, k * w.z]
}

/// The rotation vector (`|w|` in `[0, pi]`) of a quaternion (normalised first). `q` and `-q` give the
/// same vector except at exactly a half turn (`w = 0`), where `w` and `-w` are both valid.
pub fn quat_to_rotvec(q: [Real; 4]) -> Result<Vec3> {
    let q = quat_normalize(q)?;
    // q and -q are the same rotation: use w >= 0 so the angle 2 atan2(|e|, w) is in [0, pi].
    let q = if q[0] < 0.0 { q.map(|v| -v) } else { q };
    let e = Vec3::new(q[1], q[2], q[3]);
    let s = e.norm();
    if s < 1e-8 {
        // 2 atan2(s, w) / s = (2 / w) (1 - s^2 / (3 w^2) + ...), w ~ 1
        return Ok(e * (2.0 / q[0]));
    }
    Ok(e * (2.0 * s.atan2(q[0]) / s))
}

/// A uniformly distributed random rotation from three uniform samples `u` in `[0, 1)` (Shoemake,
/// "Uniform random rotations", Graphics Gems III, 1992). For tests and sampling; armkit has no RNG.
pub fn quat_from_uniform(u: [Real; 3]) -> [Real; 4] {
    let (a, b) = ((1.0 - u[0]).sqrt(), u[0].sqrt());
    let (s1, c1) = (std::f64::consts::TAU * u[1]).sin_cos();
    let (s2, c2) = (std::f64::consts::TAU * u[2]).sin_cos();
    [b * c2, a * s1, a * c1, b * s2]
}

/// Spherical linear interpolation: the rotation `ra exp(t log(ra^T rb))`, `t` in `[0, 1]`, along the
/// shortest geodesic from `ra` (`t = 0`) to `rb` (`t = 1`). At a half turn between them the direction is
/// the one chosen by [`log_so3`].
pub fn interpolate_rotation(ra: &Mat3, rb: &Mat3, t: Real) -> Mat3 {
    ra * exp_so3(&(log_so3(&(ra.transpose() * rb)) * t))
}

// ---------------------------------------------------------------------------------------------------------
// Checks and projection
// ---------------------------------------------------------------------------------------------------------

/// True when `m` is finite and a rotation to within `tol`: `max |R^T R - I| <= tol` and `|det R - 1| <= tol`.
pub fn is_rotation(m: &Mat3, tol: Real) -> bool {
    m.iter().all(|v| v.is_finite())
        && (m.transpose() * m - Mat3::identity()).abs().max() <= tol
        && (m.determinant() - 1.0).abs() <= tol
}

/// The rotation nearest to `m` in the Frobenius norm (the orthogonal Procrustes / polar projection),
/// `argmax_R tr(R^T m)` over SO(3).
///
/// With `m = U S V^T`, `R = U diag(1, 1, d) V^T`, `d = sign det(U V^T)` applied to the smallest singular
/// value's direction; for `det m > 0` this is the orthogonal factor of the polar decomposition `m = R P`.
/// The SVD estimate is then polished by Newton steps on the optimality condition "`R^T m` symmetric"
/// (`R <- R exp(d)`, `d = H^-1 unskew(R^T m)`, `H = (tr(A) I - sym(A))/2`, `A = R^T m`), which makes the
/// result accurate to rounding. Unique when `m` has full rank (and, for `det m < 0`, a simple smallest
/// singular value); otherwise one of the minimisers. Errors: [`Error::NonFinite`].
pub fn nearest_rotation(m: &Mat3) -> Result<Mat3> {
    check_finite("matrix", m.as_slice())?;
    let svd = crate::checked::svd("matrix", *m, true, true)?;
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else { unreachable!("checked::svd computes U and V^T when asked") };
    let mut d = Vec3::new(1.0, 1.0, 1.0);
    if (u * v_t).determinant() < 0.0 {
        d[svd.singular_values.imin()] = -1.0;
    }
    let mut r = u * Mat3::from_diagonal(&d) * v_t;
    let scale = m.norm();
    for _ in 0..4 {
        // stationarity of tr(R^T m) under R -> R exp(d): unskew(R^T m) = 0
        let a = r.transpose() * m;
        let w = unskew(&a);
        if w.norm() <= 1e-16 * scale {
            break;
        }
        let h = (Mat3::identity() * a.trace() - (a + a.transpose()) * 0.5) * 0.5;
        match h.try_inverse() {
            Some(hi) => r *= exp_so3(&(hi * w)),
            None => break,
        }
    }
    Ok(r)
}
