//! Direct kinematics: joint and frame placements, frame velocities and accelerations.

use crate::data::Data;
use crate::math::Real;
use crate::model::Model;
use crate::spatial::{Motion, Se3};

/// Fills `data.q_joint` from the coordinates: `q_joint[i] = mult_i q[coord_i] + offset_i`.
#[inline]
pub(crate) fn joint_positions(model: &Model, data: &mut Data, q: &[Real]) {
    for i in 1..model.njoints() {
        data.q_joint[i] = model.coord_mult[i] * q[model.coord[i]] + model.coord_offset[i];
    }
}

/// The same map for velocities or accelerations (no offset): `x_joint[i] = mult_i x[coord_i]`.
#[inline]
pub(crate) fn joint_rates(model: &Model, x: &[Real], out: &mut [Real]) {
    for i in 1..model.njoints() {
        out[i] = model.coord_mult[i] * x[model.coord[i]];
    }
}

/// Forward kinematics of the joints: fills `data.parent_from_joint` and `data.world_from_joint`.
///
/// `world_from_joint[i] = world_from_joint[parent(i)] * parent_from_joint_0[i] * motion_i(q_joint[i])`.
/// `q` has `nq` entries (unchecked here: the Python layer checks every input once).
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[Real]) {
    debug_assert!(q.len() == model.nq && data.fits(model));
    joint_positions(model, data, q);
    for i in 1..model.njoints() {
        let local = model.kinds[i].placed_transform(&model.parent_from_joint[i], data.q_joint[i]);
        data.parent_from_joint[i] = local;
        data.world_from_joint[i] = data.world_from_joint[model.parents[i]] * local;
    }
}

/// Frame placements from the joint placements: `world_from_frame = world_from_joint * joint_from_frame`.
/// Call after [`forward_kinematics`].
pub fn update_frame_placements(model: &Model, data: &mut Data) {
    for (f, frame) in model.frames.iter().enumerate() {
        data.world_from_frame[f] = data.world_from_joint[frame.joint] * frame.joint_from_frame;
    }
}

/// [`forward_kinematics`] then [`update_frame_placements`]: every frame's `world_from_frame`.
pub fn forward_kinematics_frames(model: &Model, data: &mut Data, q: &[Real]) {
    forward_kinematics(model, data, q);
    update_frame_placements(model, data);
}

/// `world_from_frame` of one frame, after [`forward_kinematics`].
#[inline]
pub fn frame_placement(model: &Model, data: &Data, frame: usize) -> Se3 {
    let fr = &model.frames[frame];
    data.world_from_joint[fr.joint] * fr.joint_from_frame
}

/// Forward kinematics with velocities and accelerations: fills placements, `data.v` (body twists in each
/// joint's frame) and `data.a` (body accelerations, classical-spatial, in each joint's frame; no gravity).
///
/// `v_i = X_i v_parent + S_i qd_i`, `a_i = X_i a_parent + S_i qdd_i + v_i x S_i qd_i`.
pub fn forward_kinematics_acc(model: &Model, data: &mut Data, q: &[Real], qd: &[Real], qdd: &[Real]) {
    forward_kinematics(model, data, q);
    joint_rates(model, qd, &mut data.qd_joint);
    joint_rates(model, qdd, &mut data.qdd_joint);
    data.v[0] = Motion::zero();
    data.a[0] = Motion::zero();
    for i in 1..model.njoints() {
        let s = model.kinds[i].motion_subspace();
        let x = &data.parent_from_joint[i];
        let vj = s * data.qd_joint[i];
        let v = x.inv_act_motion(&data.v[model.parents[i]]) + vj;
        data.a[i] = x.inv_act_motion(&data.a[model.parents[i]]) + s * data.qdd_joint[i] + v.cross_motion(&vj);
        data.v[i] = v;
    }
}
