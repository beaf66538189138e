//! [`Data`]: every buffer that one evaluation of an algorithm writes, sized once from a [`Model`].
//! One `Data` per thread; algorithms take `(&Model, &mut Data, inputs)` and allocate nothing.

use crate::math::{DMat, DVec, Mat6X, Real};
use crate::model::Model;
use crate::spatial::{Force, Inertia, Motion, Se3};

/// Scratch space and results of armkit's algorithms for one model.
///
/// Joint arrays have `model.njoints()` entries (entry 0 the fixed base); coordinate arrays `model.nq`.
/// Each field says which algorithm fills it. A field is only meaningful right after that algorithm ran.
#[derive(Clone, Debug)]
pub struct Data {
    /// Joint positions `q_joint[i] = mult_i q[coord_i] + offset_i` (filled by every forward pass).
    pub q_joint: Vec<Real>,
    /// Joint velocities (filled by passes that take `qd`).
    pub qd_joint: Vec<Real>,
    /// Joint accelerations (filled by passes that take `qdd`).
    pub qdd_joint: Vec<Real>,
    /// `parent_from_joint(q)` of each joint: the fixed placement times the joint's motion
    /// (`forward_kinematics`).
    pub parent_from_joint: Vec<Se3>,
    /// `world_from_joint` of each joint (`forward_kinematics`).
    pub world_from_joint: Vec<Se3>,
    /// `world_from_frame` of each frame (`update_frame_placements`, `forward_kinematics_frames`).
    pub world_from_frame: Vec<Se3>,
    /// Body twists, in each joint's frame (`forward_velocity`, dynamics).
    pub v: Vec<Motion>,
    /// Body accelerations (spatial, in each joint's frame; RNEA includes `-gravity` at the base).
    pub a: Vec<Motion>,
    /// Body wrenches, in each joint's frame (RNEA's backward pass).
    pub f: Vec<Force>,
    /// Motion subspace of each joint in world axes, spatial (Plücker) form (`joint_jacobians`).
    pub s_world: Vec<Motion>,
    /// The frame Jacobian, `6 x nq`, rows `[linear; angular]` (`frame_jacobian`).
    pub jacobian: Mat6X,
    /// Its time derivative, `6 x nq` (`frame_jacobian_dot`).
    pub jacobian_dot: Mat6X,
    /// Joint torques of every joint (before folding onto coordinates), `njoints` entries.
    pub tau_joint: Vec<Real>,
    /// Generalised forces, `nq` (`inverse_dynamics`, `gravity_torques`, `nonlinear_effects`).
    pub tau: DVec,
    /// The joint-space mass matrix `H`, `nq x nq`, symmetric (`mass_matrix`).
    pub mass_matrix: DMat,
    /// The mass matrix over all moving joints, `(njoints-1) x (njoints-1)` (used with mimic joints).
    pub mass_matrix_joint: DMat,
    /// Composite-body inertias, in each joint's frame (`mass_matrix`).
    pub composite: Vec<Inertia>,
    /// Joint accelerations, `nq` (`forward_dynamics`).
    pub qdd: DVec,
    /// Scratch for articulated-body inertias (6x6 per joint, column-major, `forward_dynamics`).
    pub articulated: Vec<nalgebra::Matrix6<Real>>,
    /// Scratch for articulated-body bias forces (`forward_dynamics`).
    pub bias: Vec<Force>,
    /// Scratch `U_i = I^A_i S_i` (`forward_dynamics`).
    pub u: Vec<Force>,
    /// Scratch `D_i = S_i^T U_i` (`forward_dynamics`).
    pub d: Vec<Real>,
    /// Scratch `u_i = tau_i - S_i^T p^A_i` (`forward_dynamics`).
    pub u_bias: Vec<Real>,
    /// The joints from the base to a frame's joint (scratch of the Jacobian algorithms).
    pub support: Vec<usize>,
    /// A general `nq` scratch vector.
    pub scratch_q: DVec,
    /// A general `nq x nq` scratch matrix.
    pub scratch_qq: DMat,
}

impl Data {
    /// Buffers for `model`; the only allocation of an evaluation.
    pub fn new(model: &Model) -> Self {
        let nj = model.njoints();
        let nq = model.nq;
        Data {
            q_joint: vec![0.0; nj],
            qd_joint: vec![0.0; nj],
            qdd_joint: vec![0.0; nj],
            parent_from_joint: vec![Se3::identity(); nj],
            world_from_joint: vec![Se3::identity(); nj],
            world_from_frame: vec![Se3::identity(); model.frames.len()],
            v: vec![Motion::zero(); nj],
            a: vec![Motion::zero(); nj],
            f: vec![Force::zero(); nj],
            s_world: vec![Motion::zero(); nj],
            jacobian: Mat6X::zeros(nq),
            jacobian_dot: Mat6X::zeros(nq),
            tau_joint: vec![0.0; nj],
            tau: DVec::zeros(nq),
            mass_matrix: DMat::zeros(nq, nq),
            mass_matrix_joint: DMat::zeros(nj - 1, nj - 1),
            composite: vec![Inertia::zero(); nj],
            qdd: DVec::zeros(nq),
            articulated: vec![nalgebra::Matrix6::zeros(); nj],
            bias: vec![Force::zero(); nj],
            u: vec![Force::zero(); nj],
            d: vec![0.0; nj],
            u_bias: vec![0.0; nj],
            support: Vec::with_capacity(nj),
            scratch_q: DVec::zeros(nq),
            scratch_qq: DMat::zeros(nq, nq),
        }
    }

    /// True when this `Data` was sized for `model` (used in debug assertions).
    pub fn fits(&self, model: &Model) -> bool {
        self.q_joint.len() == model.njoints()
            && self.world_from_frame.len() == model.frames.len()
            && self.tau.len() == model.nq
    }
}
