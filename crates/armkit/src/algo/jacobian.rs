//! Differential kinematics: frame Jacobians in three references, their time derivatives, and frame
//! velocities and accelerations.
//!
//! The three references (the rows of every 6-vector are `[linear; angular]`):
//! - [`Reference::World`]: the geometric Jacobian of the course notes: the velocity of the frame's
//!   **origin** and the angular velocity, both in **world axes** (Pinocchio's `LOCAL_WORLD_ALIGNED`);
//! - [`Reference::Local`]: the same twist in the **frame's own axes** (Pinocchio's `LOCAL`, the body twist);
//! - [`Reference::Spatial`]: the spatial (Plücker) twist in world axes: the linear part is the velocity of
//!   the body point passing through the **world origin** (Pinocchio's `WORLD`).

use crate::algo::kinematics::{forward_kinematics, forward_kinematics_acc, frame_placement};
use crate::data::Data;
use crate::math::{Real, Vec3, Vec6};
use crate::model::Model;
use crate::spatial::{Motion, Se3};
use crate::{Error, Result};

/// In which frame and about which point a twist (or a Jacobian) is expressed. See the module docs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reference {
    /// Origin velocity and angular velocity in world axes (the course's geometric Jacobian).
    World,
    /// The body twist in the frame's own axes.
    Local,
    /// The spatial twist in world axes (linear part at the world origin).
    Spatial,
}

impl std::str::FromStr for Reference {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "world" => Ok(Reference::World),
            "local" => Ok(Reference::Local),
            "spatial" => Ok(Reference::Spatial),
            _ => Err(Error::invalid("reference", format!("'{s}': expected 'world', 'local' or 'spatial'"))),
        }
    }
}

/// Re-expresses a spatial twist (world axes, at the world origin) in `reference` for the frame at
/// `world_from_frame`.
#[inline]
pub fn spatial_to_reference(m: &Motion, world_from_frame: &Se3, reference: Reference) -> Motion {
    match reference {
        Reference::Spatial => *m,
        // v_p = v_0 + w x p
        Reference::World => Motion { lin: m.lin + m.ang.cross(&world_from_frame.trans), ang: m.ang },
        Reference::Local => world_from_frame.inv_act_motion(m),
    }
}

/// The Jacobian of frame `frame` at configuration `q`: fills `data.jacobian` (`6 x nq`) and the
/// placements of [`forward_kinematics`], and returns `world_from_frame`.
///
/// Column `k` is the twist of the frame (in `reference`) for `qd = e_k`. A revolute joint with world axis
/// `z_j` at point `p_j` contributes, in the world reference, `[z_j x (p_e - p_j); z_j]`; a prismatic one
/// `[z_j; 0]` (times the mimic multiplier for a mimic joint).
pub fn frame_jacobian(model: &Model, data: &mut Data, q: &[Real], frame: usize, reference: Reference) -> Se3 {
    forward_kinematics(model, data, q);
    frame_jacobian_after_fk(model, data, frame, reference)
}

/// [`frame_jacobian`] without its forward-kinematics pass (the placements in `data` must be current).
pub fn frame_jacobian_after_fk(model: &Model, data: &mut Data, frame: usize, reference: Reference) -> Se3 {
    let world_from_frame = frame_placement(model, data, frame);
    data.jacobian.fill(0.0);
    let mut j = model.frames[frame].joint;
    while j > 0 {
        let s = data.world_from_joint[j].act_motion(&model.kinds[j].motion_subspace());
        let col = spatial_to_reference(&s, &world_from_frame, reference);
        let k = model.coord[j];
        let m = model.coord_mult[j];
        let mut c = data.jacobian.column_mut(k);
        c[0] += m * col.lin.x;
        c[1] += m * col.lin.y;
        c[2] += m * col.lin.z;
        c[3] += m * col.ang.x;
        c[4] += m * col.ang.y;
        c[5] += m * col.ang.z;
        j = model.parents[j];
    }
    world_from_frame
}

/// Body twists of every joint (in its own frame) and placements: `v_i = X_i^-1 v_parent + S_i qd_i`.
pub fn forward_velocity(model: &Model, data: &mut Data, q: &[Real], qd: &[Real]) {
    forward_kinematics(model, data, q);
    crate::algo::kinematics::joint_rates(model, qd, &mut data.qd_joint);
    data.v[0] = Motion::zero();
    for i in 1..model.njoints() {
        let vj = model.kinds[i].motion_subspace() * data.qd_joint[i];
        data.v[i] = data.parent_from_joint[i].inv_act_motion(&data.v[model.parents[i]]) + vj;
    }
}

/// The time derivative of [`frame_jacobian`] along `qd`: fills `data.jacobian` and `data.jacobian_dot`.
///
/// With `s_j` a joint's spatial column and `v_j` its body's spatial velocity, `d s_j/dt = v_j x s_j`; the
/// world and local references add the motion of the frame (`p_e` moving, the frame's axes turning).
pub fn frame_jacobian_dot(model: &Model, data: &mut Data, q: &[Real], qd: &[Real], frame: usize, reference: Reference) {
    forward_velocity(model, data, q, qd);
    let world_from_frame = frame_placement(model, data, frame);
    let fj = model.frames[frame].joint;
    // the spatial velocity of the frame's body
    let v_frame = data.world_from_joint[fj].act_motion(&data.v[fj]);
    let p_dot = v_frame.lin + v_frame.ang.cross(&world_from_frame.trans);
    data.jacobian.fill(0.0);
    data.jacobian_dot.fill(0.0);
    let mut j = fj;
    while j > 0 {
        let s = data.world_from_joint[j].act_motion(&model.kinds[j].motion_subspace());
        let v_j = data.world_from_joint[j].act_motion(&data.v[j]);
        let ds = v_j.cross_motion(&s);
        let (col, dcol) = match reference {
            Reference::Spatial => (s, ds),
            Reference::World => {
                let p = &world_from_frame.trans;
                (
                    Motion { lin: s.lin + s.ang.cross(p), ang: s.ang },
                    Motion { lin: ds.lin + ds.ang.cross(p) + s.ang.cross(&p_dot), ang: ds.ang },
                )
            }
            Reference::Local => {
                // d/dt (X_f^-1 s) = X_f^-1 (ds - v_f x s)
                (world_from_frame.inv_act_motion(&s), world_from_frame.inv_act_motion(&(ds - v_frame.cross_motion(&s))))
            }
        };
        let k = model.coord[j];
        let m = model.coord_mult[j];
        for r in 0..3 {
            data.jacobian[(r, k)] += m * col.lin[r];
            data.jacobian[(r + 3, k)] += m * col.ang[r];
            data.jacobian_dot[(r, k)] += m * dcol.lin[r];
            data.jacobian_dot[(r + 3, k)] += m * dcol.ang[r];
        }
        j = model.parents[j];
    }
}

/// The twist of frame `frame` in `reference` (`= J(q) qd`), with `data` holding velocities afterwards.
pub fn frame_velocity(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    qd: &[Real],
    frame: usize,
    reference: Reference,
) -> Motion {
    forward_velocity(model, data, q, qd);
    let fr = &model.frames[frame];
    let world_from_frame = frame_placement(model, data, frame);
    let v_spatial = data.world_from_joint[fr.joint].act_motion(&data.v[fr.joint]);
    spatial_to_reference(&v_spatial, &world_from_frame, reference)
}

/// The time derivative of [`frame_velocity`] in the same reference: `J qdd + Jdot qd`.
///
/// For [`Reference::World`] this is the classical acceleration of the frame's origin and the angular
/// acceleration, in world axes; for `Local` and `Spatial` the spatial acceleration in those frames.
pub fn frame_acceleration(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    qd: &[Real],
    qdd: &[Real],
    frame: usize,
    reference: Reference,
) -> Motion {
    forward_kinematics_acc(model, data, q, qd, qdd);
    let fr = &model.frames[frame];
    let x = &fr.joint_from_frame;
    // frame twist and acceleration in its own axes (the frame is fixed on the body)
    let v_f = x.inv_act_motion(&data.v[fr.joint]);
    let a_f = x.inv_act_motion(&data.a[fr.joint]);
    let world_from_frame = frame_placement(model, data, frame);
    match reference {
        Reference::Local => a_f,
        Reference::Spatial => world_from_frame.act_motion(&a_f),
        Reference::World => {
            let r = &world_from_frame.rot;
            Motion { lin: r * (a_f.lin + v_f.ang.cross(&v_f.lin)), ang: r * a_f.ang }
        }
    }
}

/// Converts a world-reference twist `[v; w]` to `[v; d(euler)/dt]`: the analytic Jacobian is
/// `J_A = [I 0; 0 T(phi)^-1] J_world`, with `T` the map from Euler-angle rates to angular velocity.
/// Returns `None` at a representation singularity (`cos(pitch) = 0` for RPY, `sin(beta) = 0` for ZYZ).
pub fn euler_rate_map_inverse(rot: &crate::math::Mat3, euler: Euler) -> Option<crate::math::Mat3> {
    let t = euler_rate_map(rot, euler);
    let det = t.determinant();
    if det.abs() < 1e-12 {
        None
    } else {
        t.try_inverse()
    }
}

/// The Euler-angle conventions of the analytic Jacobian.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Euler {
    /// Roll-pitch-yaw, `R = Rz(y) Ry(p) Rx(r)`, angles `(r, p, y)`.
    Rpy,
    /// ZYZ Euler angles, `R = Rz(a) Ry(b) Rz(c)`, angles `(a, b, c)`.
    Zyz,
}

/// `T(phi)`: angular velocity (world axes) `= T(phi) * d(phi)/dt` for the Euler angles `phi` of `rot`.
pub fn euler_rate_map(rot: &crate::math::Mat3, euler: Euler) -> crate::math::Mat3 {
    use crate::spatial::rotation::{matrix_to_rpy, matrix_to_zyz};
    match euler {
        Euler::Rpy => {
            // w = yd z + pd Rz(y) y + rd Rz(y) Ry(p) x
            let (_r, p, y) = matrix_to_rpy(rot);
            let (sp, cp) = p.sin_cos();
            let (sy, cy) = y.sin_cos();
            crate::math::Mat3::new(cy * cp, -sy, 0.0, sy * cp, cy, 0.0, -sp, 0.0, 1.0)
        }
        Euler::Zyz => {
            // w = ad z + bd Rz(a) y + cd Rz(a) Ry(b) z
            let (a, b, _c) = matrix_to_zyz(rot);
            let (sa, ca) = a.sin_cos();
            let (sb, cb) = b.sin_cos();
            crate::math::Mat3::new(0.0, -sa, ca * sb, 0.0, ca, sa * sb, 1.0, 0.0, cb)
        }
    }
}

/// The analytic Jacobian `J_A = [I 0; 0 T^-1] J_world` of `frame` for Euler angles `euler` (rows:
/// position rates, Euler-angle rates). Fills `data.jacobian` with `J_A`. Errors at a representation
/// singularity of the Euler angles.
pub fn analytic_jacobian(model: &Model, data: &mut Data, q: &[Real], frame: usize, euler: Euler) -> Result<Se3> {
    let x = frame_jacobian(model, data, q, frame, Reference::World);
    let t_inv = euler_rate_map_inverse(&x.rot, euler).ok_or_else(|| {
        Error::invalid("configuration", "the Euler angles of this orientation are at a representation singularity")
    })?;
    for k in 0..model.nq {
        let w = Vec3::new(data.jacobian[(3, k)], data.jacobian[(4, k)], data.jacobian[(5, k)]);
        let e = t_inv * w;
        data.jacobian[(3, k)] = e.x;
        data.jacobian[(4, k)] = e.y;
        data.jacobian[(5, k)] = e.z;
    }
    Ok(x)
}

/// A twist as a 6-vector `[lin; ang]`.
#[inline]
pub fn motion_to_vec(m: &Motion) -> Vec6 {
    m.to_vec()
}
