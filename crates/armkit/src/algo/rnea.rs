//! Inverse dynamics by the recursive Newton-Euler algorithm (RNEA), and its cheap special cases: the
//! gravity torques `g(q)` and the nonlinear effects `C(q, qd) qd + g(q)`.
//!
//! Every pass works in the joints' own frames (Featherstone, *Rigid Body Dynamics Algorithms*, 2008,
//! ch. 5.3). Gravity enters as a fictitious acceleration `-g` of the base. Mimic joints are handled by
//! the coordinate map `G` (`q_joint = G q + offset`): `tau = G^T tau_joint(G q + offset, G qd, G qdd)`.

use crate::algo::crba::s_transpose;
use crate::algo::kinematics::{joint_positions, joint_rates};
use crate::data::Data;
use crate::math::{DVec, Real, Vec3};
use crate::model::Model;
use crate::spatial::{Force, Motion};

/// An external wrench `[force; moment]` acting at the origin of frame `frame`, in world axes
/// (N and N m; the moment is about the frame's origin). It is the wrench the environment applies to the
/// robot, so it adds `-J^T [f; n]` to the torques of [`inverse_dynamics`], with `J` the frame's
/// [`crate::algo::Reference::World`] Jacobian.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExternalWrench {
    /// The frame whose origin the wrench acts at (an index into `model.frames`).
    pub frame: usize,
    /// The wrench `[f; n]`, world axes, moment about the frame's origin.
    pub wrench: Force,
}

impl ExternalWrench {
    /// A wrench at `frame`'s origin from the force `f` and moment `n` (world axes).
    pub fn new(frame: usize, f: Vec3, n: Vec3) -> Self {
        ExternalWrench { frame, wrench: Force::new(f, n) }
    }
}

/// Subtracts each external wrench, re-expressed in its body's joint frame, from `data.f`.
/// Needs `data.world_from_joint`.
pub(crate) fn subtract_external_wrenches(model: &Model, data: &mut Data, f_ext: &[ExternalWrench]) {
    for w in f_ext {
        let fr = &model.frames[w.frame];
        let j = fr.joint;
        if j == 0 {
            continue;
        }
        // f_j = R^T f, n_j = R^T n + p x f_j, with p the frame origin in joint j's frame
        let r = &data.world_from_joint[j].rot;
        let f = r.tr_mul(&w.wrench.lin);
        let n = r.tr_mul(&w.wrench.ang) + fr.joint_from_frame.trans.cross(&f);
        data.f[j] -= Force::new(f, n);
    }
}

/// Folds joint torques onto the coordinates: `tau[coord_i] += mult_i tau_joint[i]` (that is `G^T`).
#[inline]
pub(crate) fn fold_joint_torques(model: &Model, data: &mut Data) {
    data.tau.fill(0.0);
    for i in 1..model.njoints() {
        data.tau[model.coord[i]] += model.coord_mult[i] * data.tau_joint[i];
    }
}

/// The forward and backward passes shared by [`inverse_dynamics`] and [`nonlinear_effects`]
/// (`qdd = None` is a zero acceleration).
pub(crate) fn rnea_passes(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    qd: &[Real],
    qdd: Option<&[Real]>,
    f_ext: &[ExternalWrench],
) {
    debug_assert!(q.len() == model.nq && qd.len() == model.nq && data.fits(model));
    let n = model.njoints();
    joint_positions(model, data, q);
    joint_rates(model, qd, &mut data.qd_joint);
    match qdd {
        Some(qdd) => joint_rates(model, qdd, &mut data.qdd_joint),
        None => data.qdd_joint.fill(0.0),
    }
    data.v[0] = Motion::zero();
    data.a[0] = Motion::new(-model.gravity, Vec3::zeros());
    // Forward pass: v_i = X_i^-1 v_p + S_i qd_i, a_i = X_i^-1 a_p + S_i qdd_i + v_i x S_i qd_i,
    // f_i = I_i a_i + v_i x* I_i v_i
    for i in 1..n {
        let p = model.parents[i];
        let x = model.kinds[i].placed_transform(&model.parent_from_joint[i], data.q_joint[i]);
        data.parent_from_joint[i] = x;
        data.world_from_joint[i] = data.world_from_joint[p] * x;
        let s = model.kinds[i].motion_subspace();
        let vj = s * data.qd_joint[i];
        let v = x.inv_act_motion(&data.v[p]) + vj;
        let a = x.inv_act_motion(&data.a[p]) + s * data.qdd_joint[i] + v.cross_motion(&vj);
        let inertia = &model.inertias[i];
        data.f[i] = inertia.mul_motion(&a) + v.cross_force(&inertia.mul_motion(&v));
        data.v[i] = v;
        data.a[i] = a;
    }
    // f_i -= f_ext_i
    subtract_external_wrenches(model, data, f_ext);
    backward_pass(model, data);
}

/// Inverse dynamics: the generalised forces that produce the acceleration `qdd` at state `(q, qd)`,
///
/// `tau = H(q) qdd + C(q, qd) qd + g(q) - sum_f J_f(q)^T F_f`,
///
/// with `H` including the joint armature (`model.armature` on its diagonal) and `F_f` the external
/// wrenches (world axes, at each frame's origin, see [`ExternalWrench`]). Gravity is `model.gravity`;
/// joint damping and friction are not included (they belong to the simulator).
///
/// `q`, `qd`, `qdd` have `nq` entries; returns `data.tau` (`nq`). Also fills `data.parent_from_joint`,
/// `data.world_from_joint`, `data.v` (body twists), `data.a` (body accelerations including `-g` at the
/// base), `data.f` (the wrench each body transmits to its parent, in its joint's frame) and
/// `data.tau_joint`. With mimic joints, `tau = G^T tau_joint(G q + offset, G qd, G qdd)`.
pub fn inverse_dynamics<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[Real],
    qd: &[Real],
    qdd: &[Real],
    f_ext: &[ExternalWrench],
) -> &'a DVec {
    debug_assert!(qdd.len() == model.nq);
    rnea_passes(model, data, q, qd, Some(qdd), f_ext);
    // rotor inertia: tau_k += armature_k qdd_k
    for k in 0..model.nq {
        data.tau[k] += model.armature[k] * qdd[k];
    }
    &data.tau
}

/// The textbook name of [`inverse_dynamics`] (recursive Newton-Euler algorithm).
#[inline]
pub fn rnea<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[Real],
    qd: &[Real],
    qdd: &[Real],
    f_ext: &[ExternalWrench],
) -> &'a DVec {
    inverse_dynamics(model, data, q, qd, qdd, f_ext)
}

/// The nonlinear effects `C(q, qd) qd + g(q)` (inverse dynamics at zero acceleration, no external
/// wrench): `q`, `qd` with `nq` entries; returns `data.tau` (`nq`). Fills the same fields as
/// [`inverse_dynamics`].
pub fn nonlinear_effects<'a>(model: &Model, data: &'a mut Data, q: &[Real], qd: &[Real]) -> &'a DVec {
    rnea_passes(model, data, q, qd, None, &[]);
    &data.tau
}

/// The gravity torques `g(q) = dV/dq`, the torques that hold the robot still against `model.gravity`.
///
/// A static RNEA: each body's wrench is `I_i a_g` with `a_g = -g` rotated into its frame. `q` has `nq`
/// entries; returns `data.tau` (`nq`). Fills `data.parent_from_joint`, `data.f` and `data.tau_joint`
/// (not `world_from_joint`).
pub fn gravity_torques<'a>(model: &Model, data: &'a mut Data, q: &[Real]) -> &'a DVec {
    debug_assert!(q.len() == model.nq && data.fits(model));
    let n = model.njoints();
    joint_positions(model, data, q);
    // the base's fictitious acceleration, re-expressed down the tree: a_i = R_i^T a_p (no angular part)
    data.a[0] = Motion::new(-model.gravity, Vec3::zeros());
    for i in 1..n {
        let x = model.kinds[i].placed_transform(&model.parent_from_joint[i], data.q_joint[i]);
        data.parent_from_joint[i] = x;
        let a = x.rot.tr_mul(&data.a[model.parents[i]].lin);
        data.a[i] = Motion::new(a, Vec3::zeros());
        // f_i = I_i [a; 0] = [m a; h x a]
        let inertia = &model.inertias[i];
        data.f[i] = Force::new(a * inertia.mass, inertia.h.cross(&a));
    }
    backward_pass(model, data);
    &data.tau
}

/// RNEA's backward pass from the body wrenches in `data.f` (each in its joint's frame):
/// `tau_i = S_i^T f_i`, `f_parent += X_i f_i`, then the joint torques folded onto the coordinates.
#[inline]
fn backward_pass(model: &Model, data: &mut Data) {
    for i in (1..model.njoints()).rev() {
        let fi = data.f[i];
        data.tau_joint[i] = s_transpose(&model.kinds[i], &fi);
        let p = model.parents[i];
        if p > 0 {
            let fp = data.parent_from_joint[i].act_force(&fi);
            data.f[p] += fp;
        }
    }
    fold_joint_torques(model, data);
}
