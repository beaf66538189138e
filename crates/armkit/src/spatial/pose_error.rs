//! Orientation and pose errors for task-space control and inverse kinematics.
//!
//! Every orientation error takes the desired rotation `rd` and the current rotation `r` (both
//! `world_from_frame`) and is zero exactly when `r = rd` (for the Euler-angle errors: when the angles are
//! equal). Write `rd r^T = exp(theta [a]x)`, `theta` in `[0, pi]`, for the rotation still to go, in world
//! axes. Then, to first order in `theta`, `rotvec = 2 quat = skew = T(phi) euler = theta a`. Under the
//! resolved-rate law `w = k e` (angular velocity in world axes, `k > 0`) the axis `a` stays fixed and:
//!
//! | error | value | `d theta / dt` | singular / spurious equilibria |
//! |---|---|---|---|
//! | [`orientation_error_rotvec`] | `theta a = log(rd r^T)` | `-k theta` | none; the direction jumps at `theta = pi` (both signs valid): almost-global convergence |
//! | [`orientation_error_quat`] | `sin(theta/2) a` | `-k sin(theta/2)` | none (sign chosen with `eta >= 0`, same jump at `pi`): almost-global |
//! | [`orientation_error_skew`] | `sin(theta) a` | `-k sin(theta)` | spurious (unstable) equilibrium at `theta = pi`, where it vanishes; weak beyond `pi/2` |
//! | [`orientation_error_rpy`] / [`orientation_error_zyz`] | `phi_d - phi` (angle space, not world axes) | decoupled in angle space with `w = T(phi) k e` | `T(phi)` singular at `pitch = +-pi/2` (rpy) and `b = 0, pi` (zyz); the angles of nearby rotations jump there |
//!
//! `T(phi)` maps Euler-angle rates to the world angular velocity (`algo::euler_rate_map`).
//!
//! The SE(3) pose errors: [`pose_error_local`] (`log6(current^-1 desired)`, a twist in the current frame,
//! for the Local Jacobian), its Jacobian [`pose_error_local_jacobian`], and the decoupled
//! [`pose_error_world`] (`[p_d - p; log(rd r^T)]`, for the World Jacobian).

use crate::math::{Mat3, Mat6, Real, Vec3, Vec6};
use crate::spatial::rotation::{log_so3, matrix_to_quat, matrix_to_rpy, matrix_to_zyz, quat_normalize};
use crate::spatial::se3::left_jacobian_inv_se3;
use crate::spatial::Se3;
use crate::Result;

/// An angle wrapped to `(-pi, pi]`.
#[inline]
pub fn wrap_angle(x: Real) -> Real {
    use std::f64::consts::{PI, TAU};
    let y = x.rem_euclid(TAU); // [0, 2 pi)
    if y > PI {
        y - TAU
    } else {
        y
    }
}

/// The axis-angle (rotation-vector) orientation error `log(rd r^T)` in world axes, norm in `[0, pi]`:
/// the rotation vector that takes `r` to `rd` (`rd = exp([e]x) r`). Defined for every pair; at a half
/// turn the sign is the one chosen by [`log_so3`].
#[inline]
pub fn orientation_error_rotvec(rd: &Mat3, r: &Mat3) -> Vec3 {
    log_so3(&(rd * r.transpose()))
}

/// An alias of [`orientation_error_rotvec`] (axis-angle error `theta a`).
#[inline]
pub fn orientation_error_axis_angle(rd: &Mat3, r: &Mat3) -> Vec3 {
    orientation_error_rotvec(rd, r)
}

/// The unit-quaternion orientation error of Siciliano et al. (Robotics: Modelling, Planning and Control,
/// 2009, sec. 3.7.3), in world axes, from quaternions `qd = [eta_d, eps_d]`, `qe = [eta_e, eps_e]`
/// of `rd` and `r`: `e_O = eta_e eps_d - eta_d eps_e - eps_d x eps_e`, the vector part of `qd qe^-1`.
///
/// Both inputs are normalised first (errors as [`quat_normalize`]) but their signs are used as given:
/// flipping one flips `e_O`. With `eta = eta_d eta_e + eps_d . eps_e >= 0` it is `sin(theta/2) a`.
pub fn quat_orientation_error(qd: [Real; 4], qe: [Real; 4]) -> Result<Vec3> {
    let qd = quat_normalize(qd)?;
    let qe = quat_normalize(qe)?;
    let eps_d = Vec3::new(qd[1], qd[2], qd[3]);
    let eps_e = Vec3::new(qe[1], qe[2], qe[3]);
    Ok(eps_d * qe[0] - eps_e * qd[0] - eps_d.cross(&eps_e))
}

/// The quaternion orientation error of `rd` and `r` (Siciliano's `e_O`, see [`quat_orientation_error`])
/// with the sign of the error quaternion fixed to `eta >= 0` (the short way round): `sin(theta/2) a`,
/// world axes, norm in `[0, 1]`. Note the factor: to first order it is half of [`orientation_error_rotvec`].
pub fn orientation_error_quat(rd: &Mat3, r: &Mat3) -> Vec3 {
    let qd = matrix_to_quat(rd);
    let qe = matrix_to_quat(r);
    let eps_d = Vec3::new(qd[1], qd[2], qd[3]);
    let eps_e = Vec3::new(qe[1], qe[2], qe[3]);
    // error quaternion qd * qe^-1 = [eta; e_O]
    let eta = qd[0] * qe[0] + eps_d.dot(&eps_e);
    let e = eps_d * qe[0] - eps_e * qd[0] - eps_d.cross(&eps_e);
    if eta < 0.0 {
        -e
    } else {
        e
    }
}

/// The "skew" orientation error `1/2 (n x n_d + s x s_d + a x a_d)` (Siciliano et al. 2009, eq. 3.84; columns
/// `n, s, a` of `r` and `n_d, s_d, a_d` of `rd`), in world axes. It equals the vector of the skew part of
/// `rd r^T`, `sin(theta) a`: it vanishes at `theta = 0` and, spuriously, at `theta = pi`.
pub fn orientation_error_skew(rd: &Mat3, r: &Mat3) -> Vec3 {
    let mut e = Vec3::zeros();
    for k in 0..3 {
        e += r.column(k).cross(&rd.column(k));
    }
    e * 0.5
}

/// The roll-pitch-yaw error `phi_d - phi` (`phi = (roll, pitch, yaw)` from [`matrix_to_rpy`]), each
/// component wrapped to `(-pi, pi]`. A vector in angle space, not world axes: to first order the world
/// error is `T(phi) e`. Meaningless near gimbal lock (`pitch = +-pi/2`), where the angles of nearby
/// rotations jump.
pub fn orientation_error_rpy(rd: &Mat3, r: &Mat3) -> Vec3 {
    let (rd_, pd, yd) = matrix_to_rpy(rd);
    let (r_, p, y) = matrix_to_rpy(r);
    Vec3::new(wrap_angle(rd_ - r_), wrap_angle(pd - p), wrap_angle(yd - y))
}

/// The ZYZ Euler-angle error `phi_d - phi` (`phi = (a, b, c)` from [`matrix_to_zyz`]), wrapped to
/// `(-pi, pi]`. Angle space, like [`orientation_error_rpy`]; meaningless near `b = 0` and `b = pi`.
pub fn orientation_error_zyz(rd: &Mat3, r: &Mat3) -> Vec3 {
    let (ad, bd, cd) = matrix_to_zyz(rd);
    let (a, b, c) = matrix_to_zyz(r);
    Vec3::new(wrap_angle(ad - a), wrap_angle(bd - b), wrap_angle(cd - c))
}

/// The SE(3) pose error `e = log6(current^-1 desired)`, `[v; w]` in the **current** frame's axes: the
/// constant body twist that takes `current` to `desired` in unit time (`desired = current exp(e)`).
/// `current` and `desired` are both `world_from_frame`.
#[inline]
pub fn pose_error_local(current: &Se3, desired: &Se3) -> Vec6 {
    current.inv_compose(desired).log()
}

/// The Jacobian of [`pose_error_local`] with respect to a body-side perturbation of the current pose,
/// `current -> current exp(d)` (`d` a twist in the current frame, as the Local frame Jacobian gives):
/// `e(d) ~ e - J_l^-1(e) d` ([`left_jacobian_inv_se3`]), 6x6. Singular when the rotation error is a half turn.
pub fn pose_error_local_jacobian(current: &Se3, desired: &Se3) -> Mat6 {
    -left_jacobian_inv_se3(&pose_error_local(current, desired))
}

/// The decoupled pose error `[p_d - p; log(rd r^T)]`: position error and axis-angle orientation error, both
/// in world axes (for the World frame Jacobian, whose rows are the origin velocity and the angular velocity
/// in world axes). Moving the current frame with a World twist `[v; w]` for `dt` changes it by
/// `-[v; J_r^-1(e_O) w] dt` (`J_r^-1` = [`crate::spatial::rotation::right_jacobian_inv_so3`], `I` at `e_O = 0`).
pub fn pose_error_world(current: &Se3, desired: &Se3) -> Vec6 {
    let p = desired.trans - current.trans;
    let w = orientation_error_rotvec(&desired.rot, &current.rot);
    Vec6::new(p.x, p.y, p.z, w.x, w.y, w.z)
}
