//! The orientation error of the task-space controllers: one choice among five representations, with the
//! velocity of the error and the maps between "error space" (where the gains act) and world axes.
//!
//! Write `rd r^T = exp(theta [a]x)` (`theta` in `[0, pi]`, world axes) for the rotation still to go from
//! the current rotation `r` to the desired `rd` (both `world_from_frame`). The errors:
//!
//! | choice | `e_O` | space of `e_O` | notes |
//! |---|---|---|---|
//! | `rotation_matrix` | `1/2 sum_k r_k x rd_k = sin(theta) a` (Siciliano et al. 2009, eq. 3.84) | world axes | spurious equilibrium at `theta = pi` |
//! | `angle_axis` | `log(rd r^T) = theta a` | world axes | direction jumps at `theta = pi` |
//! | `quaternion` | `2 eps`, `[eta; eps] = qd qe^-1` with `eta >= 0` (short way), `= 2 sin(theta/2) a` | world axes | q and -q give the same error |
//! | `euler_rpy` | `phi_d - phi`, `phi = (roll, pitch, yaw)` | angle space | `T(phi)` singular at `cos(pitch) = 0` |
//! | `euler_zyz` | `phi_d - phi`, `phi = (a, b, c)` | angle space | singular at `sin(b) = 0` |
//!
//! The quaternion error is scaled by 2 so that every world-axes error equals `theta a` to first order and
//! the same gains mean the same stiffness. Its velocity is taken as `e_O' = w_d - w` for the world-axes
//! errors (exact at `e_O = 0`, the usual choice of the PD laws); for the Euler angles it is
//! `phi_d' - phi' = T(phi_d)^-1 w_d - T(phi)^-1 w` exactly (the analytic Jacobian
//! `J_A = [I 0; 0 T^-1] J`, Siciliano et al. 2009, sec. 3.6).
//!
//! The maps (see [`OrientationMaps`]): an angular acceleration command `phi''_c` in angle space becomes
//! the world angular acceleration `alpha = T phi''_c + T' phi'`, and a generalised force `F_phi` on the
//! angles the world moment `n = T^-T F_phi` (equal power: `n . w = F_phi . phi'`). The world-axes errors
//! use the identity.

use crate::math::{Mat3, Real, Vec3};
use crate::spatial::pose_error::{
    orientation_error_quat, orientation_error_rotvec, orientation_error_skew, wrap_angle,
};
use crate::spatial::rotation::{matrix_to_rpy, matrix_to_zyz};
use crate::{Error, Result};

/// Which orientation error a task-space controller regulates (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OrientationError {
    /// `sin(theta) a` from the columns of the rotation matrices (world axes).
    RotationMatrix,
    /// `theta a = log(rd r^T)` (world axes).
    AngleAxis,
    /// Roll-pitch-yaw angle difference (angle space, analytic Jacobian).
    EulerRpy,
    /// ZYZ Euler angle difference (angle space, analytic Jacobian).
    EulerZyz,
    /// `2 sin(theta/2) a`, shortest path (world axes).
    Quaternion,
}

impl std::str::FromStr for OrientationError {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "rotation_matrix" => Ok(OrientationError::RotationMatrix),
            "angle_axis" => Ok(OrientationError::AngleAxis),
            "euler_rpy" => Ok(OrientationError::EulerRpy),
            "euler_zyz" => Ok(OrientationError::EulerZyz),
            "quaternion" => Ok(OrientationError::Quaternion),
            _ => Err(Error::invalid(
                "orientation_error",
                format!("'{s}': expected 'rotation_matrix', 'angle_axis', 'euler_rpy', 'euler_zyz' or 'quaternion'"),
            )),
        }
    }
}

impl OrientationError {
    /// The name accepted by `from_str`.
    pub fn as_str(&self) -> &'static str {
        match self {
            OrientationError::RotationMatrix => "rotation_matrix",
            OrientationError::AngleAxis => "angle_axis",
            OrientationError::EulerRpy => "euler_rpy",
            OrientationError::EulerZyz => "euler_zyz",
            OrientationError::Quaternion => "quaternion",
        }
    }

    /// True for the Euler-angle errors (angle space, analytic Jacobian).
    pub fn is_euler(&self) -> bool {
        matches!(self, OrientationError::EulerRpy | OrientationError::EulerZyz)
    }
}

/// The Euler angles of `r` in the convention of `kind` (`(roll, pitch, yaw)` or `(a, b, c)`); zeros for
/// the world-axes errors.
pub fn euler_angles(kind: OrientationError, r: &Mat3) -> Vec3 {
    match kind {
        OrientationError::EulerRpy => {
            let (a, b, c) = matrix_to_rpy(r);
            Vec3::new(a, b, c)
        }
        OrientationError::EulerZyz => {
            let (a, b, c) = matrix_to_zyz(r);
            Vec3::new(a, b, c)
        }
        _ => Vec3::zeros(),
    }
}

/// `T(phi)` with `w = T(phi) phi'` (world axes) and its partial derivatives `dT/dphi_k`, for the Euler
/// angles `phi` of `kind` (identity and zeros for the world-axes errors).
///
/// RPY (`R = Rz(y) Ry(p) Rx(r)`): `T = [cy cp, -sy, 0; sy cp, cy, 0; -sp, 0, 1]`, `det T = cos p`.
/// ZYZ (`R = Rz(a) Ry(b) Rz(c)`): `T = [0, -sa, ca sb; 0, ca, sa sb; 1, 0, cb]`, `det T = -sin b`.
pub fn euler_rate_map_of_angles(kind: OrientationError, phi: &Vec3) -> (Mat3, [Mat3; 3]) {
    match kind {
        OrientationError::EulerRpy => {
            let (sp, cp) = phi.y.sin_cos();
            let (sy, cy) = phi.z.sin_cos();
            let t = Mat3::new(cy * cp, -sy, 0.0, sy * cp, cy, 0.0, -sp, 0.0, 1.0);
            let d_p = Mat3::new(-cy * sp, 0.0, 0.0, -sy * sp, 0.0, 0.0, -cp, 0.0, 0.0);
            let d_y = Mat3::new(-sy * cp, -cy, 0.0, cy * cp, -sy, 0.0, 0.0, 0.0, 0.0);
            (t, [Mat3::zeros(), d_p, d_y])
        }
        OrientationError::EulerZyz => {
            let (sa, ca) = phi.x.sin_cos();
            let (sb, cb) = phi.y.sin_cos();
            let t = Mat3::new(0.0, -sa, ca * sb, 0.0, ca, sa * sb, 1.0, 0.0, cb);
            let d_a = Mat3::new(0.0, -ca, -sa * sb, 0.0, -sa, ca * sb, 0.0, 0.0, 0.0);
            let d_b = Mat3::new(0.0, 0.0, ca * cb, 0.0, 0.0, sa * cb, 0.0, 0.0, -sb);
            (t, [d_a, d_b, Mat3::zeros()])
        }
        _ => (Mat3::identity(), [Mat3::zeros(); 3]),
    }
}

/// The orientation error of the current rotation `r` towards `rd` in the representation `kind` (see the
/// module table): world axes, or angle space for the Euler angles (wrapped to `(-pi, pi]`).
pub fn orientation_error(kind: OrientationError, rd: &Mat3, r: &Mat3) -> Vec3 {
    match kind {
        OrientationError::RotationMatrix => orientation_error_skew(rd, r),
        OrientationError::AngleAxis => orientation_error_rotvec(rd, r),
        OrientationError::Quaternion => orientation_error_quat(rd, r) * 2.0,
        OrientationError::EulerRpy | OrientationError::EulerZyz => {
            let d = euler_angles(kind, rd) - euler_angles(kind, r);
            Vec3::new(wrap_angle(d.x), wrap_angle(d.y), wrap_angle(d.z))
        }
    }
}

/// The current linearisation of an orientation error: `T(phi)`, `T^-1`, `T' phi'` at the current angles
/// and the desired angle rates and accelerations (for the world-axes errors: identities and zeros).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrientationMaps {
    /// `T(phi)` at the current angles (`w = T phi'`).
    pub t: Mat3,
    /// `T(phi)^-1`.
    pub t_inv: Mat3,
    /// `T'(phi, phi') phi'` at the current angles and rates (rad/s^2, world axes).
    pub tdot_phidot: Vec3,
    /// `|det T|` at the current angles (1 for the world-axes errors): `|cos pitch|` or `|sin b|`.
    pub det: Real,
    /// The desired angle rates `phi_d' = T(phi_d)^-1 w_d` (rad/s; zero for the world-axes errors).
    pub phidot_d: Vec3,
    /// The desired angle accelerations `phi_d'' = T(phi_d)^-1 (alpha_d - T'_d phi_d')` (rad/s^2).
    pub phiddot_d: Vec3,
}

impl Default for OrientationMaps {
    fn default() -> Self {
        OrientationMaps {
            t: Mat3::identity(),
            t_inv: Mat3::identity(),
            tdot_phidot: Vec3::zeros(),
            det: 1.0,
            phidot_d: Vec3::zeros(),
            phiddot_d: Vec3::zeros(),
        }
    }
}

fn tdot_times(dt: &[Mat3; 3], rate: &Vec3) -> Vec3 {
    (dt[0] * rate.x + dt[1] * rate.y + dt[2] * rate.z) * rate
}

/// The orientation error, its velocity and the maps of `kind` for the current rotation `r` with angular
/// velocity `w` (world axes) and the desired `rd`, `w_d`, `alpha_d` (world axes).
///
/// Returns `(e_O, e_O', maps)`: see the module docs. Errors: for the Euler angles, `Error::Invalid` when
/// the current or the desired orientation is within `tol` of the representation singularity
/// (`|det T| < tol`: `|cos pitch|` for RPY, `|sin b|` for ZYZ), where the analytic Jacobian does not exist.
pub fn orientation_error_and_rate(
    kind: OrientationError,
    rd: &Mat3,
    w_d: &Vec3,
    alpha_d: &Vec3,
    r: &Mat3,
    w: &Vec3,
    tol: Real,
) -> Result<(Vec3, Vec3, OrientationMaps)> {
    let e = orientation_error(kind, rd, r);
    if !kind.is_euler() {
        return Ok((e, w_d - w, OrientationMaps::default()));
    }
    let phi = euler_angles(kind, r);
    let phi_d = euler_angles(kind, rd);
    let (t, dt) = euler_rate_map_of_angles(kind, &phi);
    let (t_d, dt_d) = euler_rate_map_of_angles(kind, &phi_d);
    let det = t.determinant().abs();
    let det_d = t_d.determinant().abs();
    let what = if kind == OrientationError::EulerRpy { "|cos(pitch)|" } else { "|sin(b)|" };
    if !(det >= tol) || !(det_d >= tol) {
        let (which, v) = if !(det >= tol) { ("current", det) } else { ("desired", det_d) };
        return Err(Error::invalid(
            &format!("orientation error '{}'", kind.as_str()),
            format!(
                "the {which} orientation is at a representation singularity of the Euler angles ({what} = {v:.3e} \
                 < {tol:.1e}): the analytic Jacobian does not exist; use 'quaternion' or 'angle_axis'"
            ),
        ));
    }
    let t_inv = t.try_inverse().unwrap_or_else(Mat3::zeros);
    let t_d_inv = t_d.try_inverse().unwrap_or_else(Mat3::zeros);
    let phidot = t_inv * w;
    let phidot_d = t_d_inv * w_d;
    let phiddot_d = t_d_inv * (alpha_d - tdot_times(&dt_d, &phidot_d));
    let maps = OrientationMaps { t, t_inv, tdot_phidot: tdot_times(&dt, &phidot), det, phidot_d, phiddot_d };
    Ok((e, phidot_d - phidot, maps))
}
