//! [`Data`]: every buffer that one evaluation of an algorithm writes, sized once from a [`Model`].
//! One `Data` per thread; algorithms take `(&Model, &mut Data, inputs)` and allocate nothing.
//!
//! Memory is linear in the model size except for the dense `nq x nq` matrices (`mass_matrix`,
//! `mass_matrix_inv`, `coriolis`, `scratch_qq`, `mass_matrix_joint`): for `nq <= EAGER_DENSE_MAX_NQ` they
//! are allocated by [`Data::new`]; above, they start empty (`0 x 0`) and the algorithm that needs one
//! sizes it on its first call (one allocation, then none). A 20,000-joint chain thus costs tens of MB for
//! kinematics and RNEA instead of gigabytes up front.

use crate::algo::aba::ArticulatedInertia;
use crate::algo::crba::BodyFactors;
use crate::algo::derivatives::DerivativeData;
use crate::math::{DMat, DVec, Mat6, Mat6X, Real, Vec3};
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
    /// Spatial twists in world axes (linear part at the world origin), `njoints` entries
    /// (`coriolis_matrix`).
    pub v_world: Vec<Motion>,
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
    /// Joint torques of every joint (before folding onto coordinates), `njoints` entries
    /// (`inverse_dynamics`, `gravity_torques`, `nonlinear_effects`).
    pub tau_joint: Vec<Real>,
    /// Generalised forces, `nq` (`inverse_dynamics`, `gravity_torques`, `nonlinear_effects`).
    pub tau: DVec,
    /// The joint-space mass matrix `H`, `nq x nq`, symmetric, armature on the diagonal (`mass_matrix`).
    /// Lazily sized (see the module docs): `0 x 0` until the first `mass_matrix` when
    /// `nq > EAGER_DENSE_MAX_NQ`.
    pub mass_matrix: DMat,
    /// The mass matrix over all moving joints, `(njoints-1) x (njoints-1)` (reserved; the algorithms fold
    /// mimic joints straight onto `mass_matrix`). `0 x 0` when `nq > EAGER_DENSE_MAX_NQ`.
    pub mass_matrix_joint: DMat,
    /// Its inverse `H^-1`, `nq x nq` (`inverse_mass_matrix`). Lazily sized.
    pub mass_matrix_inv: DMat,
    /// The Coriolis matrix `C(q, qd)`, `nq x nq`, with `Hdot - 2C` skew-symmetric (`coriolis_matrix`).
    /// Lazily sized.
    pub coriolis: DMat,
    /// Composite-body inertias, `njoints` entries: in each joint's frame (`mass_matrix`), or in world
    /// axes about the world origin (`coriolis_matrix`).
    pub composite: Vec<Inertia>,
    /// Composite Coriolis factors `sum_k B(I_k, v_k)` over each joint's subtree, 6x6 in world spatial
    /// coordinates, `njoints` entries (`coriolis_matrix`).
    pub composite_b: Vec<Mat6>,
    /// Time derivative of `s_world` along the motion, `v_i x s_i` (world spatial), `njoints` entries
    /// (`coriolis_matrix`).
    pub s_dot_world: Vec<Motion>,
    /// Joint accelerations, `nq` (`forward_dynamics`).
    pub qdd: DVec,
    /// Articulated-body inertias, in each joint's frame, `njoints` entries (`forward_dynamics`).
    pub articulated: Vec<ArticulatedInertia>,
    /// Articulated-body bias forces `p^A_i`, in each joint's frame (`forward_dynamics`).
    pub bias: Vec<Force>,
    /// Velocity-product accelerations `c_i = v_i x S_i qd_i`, in each joint's frame (`forward_dynamics`).
    pub bias_acc: Vec<Motion>,
    /// `U_i = I^A_i S_i`, in each joint's frame (`forward_dynamics`).
    pub u: Vec<Force>,
    /// `D_i = S_i^T U_i + armature_i` (`forward_dynamics`).
    pub d: Vec<Real>,
    /// `u_i = tau_i - S_i^T p^A_i` (`forward_dynamics`).
    pub u_bias: Vec<Real>,
    /// Mass of each joint's subtree (kg), `njoints` entries (`center_of_mass`; entry 0 = total mass).
    pub subtree_mass: Vec<Real>,
    /// First moment `sum m_k c_k` of each joint's subtree, world axes (kg m), `njoints` entries
    /// (`center_of_mass`).
    pub subtree_moment: Vec<Vec3>,
    /// The centre-of-mass Jacobian, `3 x nq`, world axes (`center_of_mass_jacobian`).
    pub com_jacobian: nalgebra::Matrix3xX<Real>,
    /// The task-space inertia `Lambda`: the top-left `m x m` block for an `m`-row task, zero elsewhere
    /// (`task_space_inertia`).
    pub task_inertia: Mat6,
    /// The dynamically consistent inverse `J-bar = H^-1 J^T Lambda`, `nq x 6`, the first `m` columns used
    /// (`task_space_inertia`).
    pub jacobian_bar: DMat,
    /// Scratch `nq x 6` (`task_space_inertia`: `L^-1 J^T`).
    pub scratch_q6: DMat,
    /// The joints from the base to a frame's joint (scratch of the Jacobian algorithms).
    pub support: Vec<usize>,
    /// A general `nq` scratch vector.
    pub scratch_q: DVec,
    /// A general `nq x nq` scratch matrix (Cholesky factors). Lazily sized: call
    /// [`Data::ensure_square`] before using it outside armkit's algorithms.
    pub scratch_qq: DMat,
    /// Each body's inertia in the factored form `mass_matrix` rotates cheaply, `njoints` entries.
    pub(crate) body_factors: Vec<BodyFactors>,
    /// The `model.inertias` that `body_factors` were computed from (NaN until the first `mass_matrix`);
    /// a changed inertia is refactored on the next call.
    pub(crate) body_factors_of: Vec<Inertia>,
    /// The buffers and results of the dynamics derivatives (`inverse_dynamics_derivatives`,
    /// `forward_dynamics_derivatives`).
    pub derivatives: DerivativeData,
}

/// The largest `nq` for which [`Data::new`] allocates the dense `nq x nq` matrices up front (64: at most
/// 32 KiB each). Above, they are sized on first use.
pub const EAGER_DENSE_MAX_NQ: usize = 64;

/// An `n x n` zero matrix when `n <= EAGER_DENSE_MAX_NQ`, else an empty one (sized on first use).
fn dense(n: usize) -> DMat {
    if n <= EAGER_DENSE_MAX_NQ {
        DMat::zeros(n, n)
    } else {
        DMat::zeros(0, 0)
    }
}

impl Data {
    /// Buffers for `model`; the only allocation of an evaluation (the dense `nq x nq` matrices of a model
    /// with `nq > EAGER_DENSE_MAX_NQ` excepted: they are allocated by the first algorithm that needs them).
    /// Memory: `O(njoints + nframes)`, plus `O(nq^2)` only when `nq <= EAGER_DENSE_MAX_NQ`.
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
            v_world: vec![Motion::zero(); nj],
            a: vec![Motion::zero(); nj],
            f: vec![Force::zero(); nj],
            s_world: vec![Motion::zero(); nj],
            jacobian: Mat6X::zeros(nq),
            jacobian_dot: Mat6X::zeros(nq),
            tau_joint: vec![0.0; nj],
            tau: DVec::zeros(nq),
            mass_matrix: dense(nq),
            mass_matrix_joint: if nq <= EAGER_DENSE_MAX_NQ { dense(nj - 1) } else { DMat::zeros(0, 0) },
            mass_matrix_inv: dense(nq),
            coriolis: dense(nq),
            composite: vec![Inertia::zero(); nj],
            composite_b: vec![Mat6::zeros(); nj],
            s_dot_world: vec![Motion::zero(); nj],
            qdd: DVec::zeros(nq),
            articulated: vec![ArticulatedInertia::zero(); nj],
            bias: vec![Force::zero(); nj],
            bias_acc: vec![Motion::zero(); nj],
            u: vec![Force::zero(); nj],
            d: vec![0.0; nj],
            u_bias: vec![0.0; nj],
            subtree_mass: vec![0.0; nj],
            subtree_moment: vec![Vec3::zeros(); nj],
            com_jacobian: nalgebra::Matrix3xX::zeros(nq),
            task_inertia: Mat6::zeros(),
            jacobian_bar: DMat::zeros(nq, 6),
            scratch_q6: DMat::zeros(nq, 6),
            support: Vec::with_capacity(nj),
            scratch_q: DVec::zeros(nq),
            scratch_qq: dense(nq),
            body_factors: vec![BodyFactors::default(); nj],
            body_factors_of: vec![Inertia { mass: Real::NAN, ..Inertia::zero() }; nj],
            derivatives: DerivativeData::new(model),
        }
    }

    /// Sizes `m` to `n x n` (zeros) unless it has that size already: the lazy allocation of the dense
    /// buffers, a no-op after the first call.
    #[inline]
    pub fn ensure_square(m: &mut DMat, n: usize) {
        if m.nrows() != n || m.ncols() != n {
            *m = DMat::zeros(n, n);
        }
    }

    /// True when this `Data` can serve `model` (used in debug assertions): sized for its joints and
    /// coordinates, with room for at least its frames (a `Data` made after frames were added to a copy of
    /// the model still serves the original).
    pub fn fits(&self, model: &Model) -> bool {
        self.q_joint.len() == model.njoints()
            && self.world_from_frame.len() >= model.frames.len()
            && self.tau.len() == model.nq
    }
}
