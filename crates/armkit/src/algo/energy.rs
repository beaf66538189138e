//! Energies and the centre of mass: kinetic and potential energy, the centre of mass, the total mass
//! and the centre-of-mass Jacobian.

use crate::algo::jacobian::forward_velocity;
use crate::algo::kinematics::forward_kinematics;
use crate::data::Data;
use crate::math::{Real, Vec3};
use crate::model::Model;

/// The kinetic energy `T = 1/2 qd^T H(q) qd` (J), armature included:
/// `sum_i 1/2 v_i^T I_i v_i + sum_k 1/2 armature_k qd_k^2`.
///
/// `q`, `qd` have `nq` entries. Fills the placements and `data.v` (body twists) like
/// [`forward_velocity`].
pub fn kinetic_energy(model: &Model, data: &mut Data, q: &[Real], qd: &[Real]) -> Real {
    forward_velocity(model, data, q, qd);
    let bodies: Real = (1..model.njoints()).map(|i| model.inertias[i].kinetic_energy(&data.v[i])).sum();
    let rotors: Real = (0..model.nq).map(|k| 0.5 * model.armature[k] * qd[k] * qd[k]).sum();
    bodies + rotors
}

/// The potential energy of gravity `V = -sum_i m_i g . c_i` (J), with `c_i` each body's centre of mass
/// in the world frame and `g = model.gravity` (so `V = M g_0 z_com` for `g = [0, 0, -g_0]`). Its gradient
/// is [`crate::algo::gravity_torques`].
///
/// `q` has `nq` entries. Fills the placements and `data.subtree_mass`, `data.subtree_moment` (see
/// [`center_of_mass`]).
pub fn potential_energy(model: &Model, data: &mut Data, q: &[Real]) -> Real {
    center_of_mass(model, data, q);
    -model.gravity.dot(&data.subtree_moment[0])
}

/// The centre of mass of the moving bodies in the world frame (m) and their total mass (kg), as
/// `(com, mass)`. The com is the world origin for a massless robot.
///
/// `q` has `nq` entries. Fills the placements, `data.subtree_mass` and `data.subtree_moment` (the mass
/// and first moment `sum m_k c_k`, world axes, of each joint's subtree; entry 0 is the whole robot).
pub fn center_of_mass(model: &Model, data: &mut Data, q: &[Real]) -> (Vec3, Real) {
    forward_kinematics(model, data, q);
    subtree_masses(model, data);
    let (m, h) = (data.subtree_mass[0], data.subtree_moment[0]);
    (if m > 0.0 { h / m } else { Vec3::zeros() }, m)
}

/// Subtree masses and first moments in world axes, from the current placements.
fn subtree_masses(model: &Model, data: &mut Data) {
    let n = model.njoints();
    data.subtree_mass[0] = 0.0;
    data.subtree_moment[0] = Vec3::zeros();
    for i in 1..n {
        // h_world = R h + m t
        let x = &data.world_from_joint[i];
        let inertia = &model.inertias[i];
        data.subtree_mass[i] = inertia.mass;
        data.subtree_moment[i] = x.rot * inertia.h + x.trans * inertia.mass;
    }
    for i in (1..n).rev() {
        let p = model.parents[i];
        let (m, h) = (data.subtree_mass[i], data.subtree_moment[i]);
        data.subtree_mass[p] += m;
        data.subtree_moment[p] += h;
    }
}

/// The centre-of-mass Jacobian `J_com = d c / dq`, `3 x nq`, world axes: `c_dot = J_com qd`. Returns the
/// centre of mass as `(com, mass)` like [`center_of_mass`] and fills `data.com_jacobian`.
///
/// Column of joint `j`: with `s_j = [v_j; w_j]` its spatial axis (world) and `(M_j, h_j)` the mass and
/// first moment of its subtree, `(M_j v_j + w_j x h_j) / M` (times the mimic multiplier).
pub fn center_of_mass_jacobian(model: &Model, data: &mut Data, q: &[Real]) -> (Vec3, Real) {
    let (com, mass) = center_of_mass(model, data, q);
    data.com_jacobian.fill(0.0);
    if mass <= 0.0 {
        return (com, mass);
    }
    for j in 1..model.njoints() {
        let s = data.world_from_joint[j].act_motion(&model.kinds[j].motion_subspace());
        let col = (s.lin * data.subtree_mass[j] + s.ang.cross(&data.subtree_moment[j])) * (model.coord_mult[j] / mass);
        let mut c = data.com_jacobian.column_mut(model.coord[j]);
        c += col;
    }
    (com, mass)
}
