//! Forward dynamics by the articulated-body algorithm (ABA), O(n).
//!
//! Featherstone, *Rigid Body Dynamics Algorithms*, 2008, ch. 7.3, in the joints' own frames. A model
//! with mimic joints is not a tree of independent joints, so for it [`forward_dynamics`] solves
//! `H qdd = tau - C qd - g + J^T F` with a Cholesky factorisation of the CRBA mass matrix instead.

use crate::algo::crba::{cholesky_in_place, cholesky_solve_in_place, mass_matrix, s_transpose};
use crate::algo::kinematics::{joint_positions, joint_rates};
use crate::algo::rnea::{rnea_passes, subtract_external_wrenches, ExternalWrench};
use crate::data::Data;
use crate::math::{skew, DVec, Mat3, Real, Vec3};
use crate::model::{JointKind, Model};
use crate::spatial::{Force, Inertia, Motion, Se3};

/// A symmetric 6x6 spatial inertia (rigid or articulated) acting on twists `[v; w]`, stored as 3x3
/// blocks: `[f; n] = [[ll, la], [la^T, aa]] [v; w]`, `ll` and `aa` symmetric.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArticulatedInertia {
    /// The linear-linear block (a rigid body's `m 1`).
    pub ll: Mat3,
    /// The linear-angular block (a rigid body's `-[h]x`).
    pub la: Mat3,
    /// The angular-angular block (a rigid body's `I_o`).
    pub aa: Mat3,
}

impl Default for ArticulatedInertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl ArticulatedInertia {
    /// The zero inertia.
    #[inline]
    pub fn zero() -> Self {
        ArticulatedInertia { ll: Mat3::zeros(), la: Mat3::zeros(), aa: Mat3::zeros() }
    }

    /// The 6x6 form of a rigid-body inertia: `[[m 1, -[h]x], [[h]x, I_o]]`.
    #[inline]
    pub fn from_rigid(i: &Inertia) -> Self {
        ArticulatedInertia { ll: Mat3::identity() * i.mass, la: -skew(&i.h), aa: i.i_o }
    }

    /// `[f; n] = M [v; w]`.
    #[inline]
    pub fn mul_motion(&self, m: &Motion) -> Force {
        Force { lin: self.ll * m.lin + self.la * m.ang, ang: self.la.tr_mul(&m.lin) + self.aa * m.ang }
    }

    /// `M S` for a joint's motion subspace: `[la a; aa a]` (revolute, axis `a`), `[ll a; la^T a]`
    /// (prismatic); a revolute axis `+-z` takes one column of each block.
    #[inline]
    pub fn times_s(&self, kind: &JointKind) -> Force {
        match kind {
            // axis +-z (every Panda and UR5 joint): one column, exactly `M [0; 0; k]`
            JointKind::Revolute { axis } if axis.x == 0.0 && axis.y == 0.0 => {
                Force { lin: self.la.column(2) * axis.z, ang: self.aa.column(2) * axis.z }
            }
            JointKind::Revolute { axis } => Force { lin: self.la * axis, ang: self.aa * axis },
            JointKind::Prismatic { axis } => Force { lin: self.ll * axis, ang: self.la.tr_mul(axis) },
            JointKind::Base => Force::zero(),
        }
    }

    /// `self -= u u^T / d` (the articulated inertia a joint passes to its parent).
    #[inline]
    pub fn sub_rank_one(&mut self, u: &Force, d: Real) {
        let inv = 1.0 / d;
        let ul = u.lin * inv;
        self.ll -= ul * u.lin.transpose();
        self.la -= ul * u.ang.transpose();
        self.aa -= u.ang * inv * u.ang.transpose();
    }

    /// The same inertia expressed in `a`, for `self` in `b` and `a_from_b = (R, t)`:
    /// `M_a = X* M_b X^-1`. With `A, B, C` the rotated blocks `R (.) R^T` and `T = [t]x`:
    /// `ll = A`, `la = B - A T`, `aa = C - T A T + T B - B^T T`.
    ///
    /// `A` and `C` are computed as exact symmetric matrices (upper triangle, mirrored), and the products
    /// with `T` as cross products, which skips the multiplications by the skew matrix's zeros.
    #[inline]
    pub fn transform(&self, a_from_b: &Se3) -> Self {
        let r = &a_from_b.rot;
        let a = congruence_sym(r, &self.ll);
        let b = r * self.la * r.transpose();
        let c = congruence_sym(r, &self.aa);
        let t = &a_from_b.trans;
        let at = mul_skew(&a, t);
        let tb = skew_mul(t, &b);
        let tat = skew_mul(t, &at);
        ArticulatedInertia { ll: a, la: b - at, aa: c - tat + tb + tb.transpose() }
    }
}

/// `R S R^T` for a symmetric 3x3 `S`: the upper triangle of `(R S) R^T`, mirrored.
#[inline(always)]
fn congruence_sym(r: &Mat3, s: &Mat3) -> Mat3 {
    let p = r * s;
    let d = |i: usize, j: usize| p[(i, 0)] * r[(j, 0)] + p[(i, 1)] * r[(j, 1)] + p[(i, 2)] * r[(j, 2)];
    let (m00, m01, m02, m11, m12, m22) = (d(0, 0), d(0, 1), d(0, 2), d(1, 1), d(1, 2), d(2, 2));
    Mat3::new(m00, m01, m02, m01, m11, m12, m02, m12, m22)
}

/// `M [t]x`: row `i` is `m_i x t` (`m_i` the row of `M`).
#[inline(always)]
fn mul_skew(m: &Mat3, t: &Vec3) -> Mat3 {
    let (x, y, z) = (t.x, t.y, t.z);
    let mut out = Mat3::zeros();
    for i in 0..3 {
        let (u0, u1, u2) = (m[(i, 0)], m[(i, 1)], m[(i, 2)]);
        out[(i, 0)] = u1 * z - u2 * y;
        out[(i, 1)] = u2 * x - u0 * z;
        out[(i, 2)] = u0 * y - u1 * x;
    }
    out
}

/// `[t]x M`: column `j` is `t x m_j` (`m_j` the column of `M`).
#[inline(always)]
fn skew_mul(t: &Vec3, m: &Mat3) -> Mat3 {
    let (x, y, z) = (t.x, t.y, t.z);
    let mut out = Mat3::zeros();
    for j in 0..3 {
        let (u0, u1, u2) = (m[(0, j)], m[(1, j)], m[(2, j)]);
        out[(0, j)] = y * u2 - z * u1;
        out[(1, j)] = z * u0 - x * u2;
        out[(2, j)] = x * u1 - y * u0;
    }
    out
}

impl std::ops::AddAssign for ArticulatedInertia {
    #[inline]
    fn add_assign(&mut self, o: ArticulatedInertia) {
        self.ll += o.ll;
        self.la += o.la;
        self.aa += o.aa;
    }
}

/// Forward dynamics: the joint accelerations at state `(q, qd)` under the generalised forces `tau` and
/// external wrenches `f_ext` (world axes, at each frame's origin, see [`ExternalWrench`]):
///
/// `qdd = H(q)^-1 (tau - C(q, qd) qd - g(q) + sum_f J_f^T F_f)`,
///
/// with `H` including the armature, so that `inverse_dynamics(q, qd, qdd, f_ext) = tau`. Joint damping
/// and friction are not included (they belong to the simulator).
///
/// `q`, `qd`, `tau` have `nq` entries; returns `data.qdd` (`nq`). Without mimic joints this is the O(n)
/// articulated-body algorithm; it fills `data.parent_from_joint`, `data.world_from_joint`, `data.v`,
/// `data.a` (body accelerations including `-g` at the base), `data.articulated`, `data.bias`,
/// `data.bias_acc`, `data.u`, `data.d`, `data.u_bias`. With mimic joints it solves
/// `H qdd = tau - nle` by a Cholesky factorisation (O(n^3); `data.mass_matrix`, `data.tau` and
/// `data.scratch_qq` are overwritten). A singular `H` (a massless subtree without armature) gives
/// non-finite accelerations.
pub fn forward_dynamics<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[Real],
    qd: &[Real],
    tau: &[Real],
    f_ext: &[ExternalWrench],
) -> &'a DVec {
    articulated_body(model, data, q, qd, tau, f_ext, None)
}

/// [`forward_dynamics`] with an extra diagonal `E` (`nq`, >= 0) added to the mass matrix:
///
/// `qdd = (H(q) + diag(E))^-1 (tau - C(q, qd) qd - g(q) + sum_f J_f^T F_f)`,
///
/// still O(n): `E_k` joins the armature on joint `k`'s articulated diagonal `D_i` (with mimic joints, the
/// Cholesky path adds it to `H`'s diagonal). The simulator's semi-implicit Euler passes `E = dt D` (D the
/// viscous joint damping) to treat the damping implicitly, as MuJoCo's Euler integrator does. Fills the
/// same buffers as [`forward_dynamics`].
pub fn forward_dynamics_with_diagonal<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[Real],
    qd: &[Real],
    tau: &[Real],
    f_ext: &[ExternalWrench],
    extra_diagonal: &[Real],
) -> &'a DVec {
    debug_assert!(extra_diagonal.len() == model.nq);
    articulated_body(model, data, q, qd, tau, f_ext, Some(extra_diagonal))
}

/// ABA with an optional extra mass-matrix diagonal (inlined into both entry points, so the plain call
/// pays nothing for the option).
#[inline(always)]
fn articulated_body<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[Real],
    qd: &[Real],
    tau: &[Real],
    f_ext: &[ExternalWrench],
    extra: Option<&[Real]>,
) -> &'a DVec {
    debug_assert!(q.len() == model.nq && qd.len() == model.nq && tau.len() == model.nq && data.fits(model));
    if model.has_mimic() {
        return forward_dynamics_cholesky(model, data, q, qd, tau, f_ext, extra);
    }
    let n = model.njoints();
    joint_positions(model, data, q);
    joint_rates(model, qd, &mut data.qd_joint);
    // Pass 1: v_i = X_i^-1 v_p + S_i qd_i, c_i = v_i x S_i qd_i, I^A_i = I_i, p^A_i = v_i x* I_i v_i
    data.v[0] = Motion::zero();
    for i in 1..n {
        let p = model.parents[i];
        let x = model.kinds[i].placed_transform(&model.parent_from_joint[i], data.q_joint[i]);
        data.parent_from_joint[i] = x;
        data.world_from_joint[i] = data.world_from_joint[p] * x;
        let vj = model.kinds[i].motion_subspace() * data.qd_joint[i];
        let v = x.inv_act_motion(&data.v[p]) + vj;
        data.v[i] = v;
        data.bias_acc[i] = v.cross_motion(&vj);
        let inertia = &model.inertias[i];
        data.articulated[i] = ArticulatedInertia::from_rigid(inertia);
        data.bias[i] = v.cross_force(&inertia.mul_motion(&v));
    }
    // p^A_i -= f_ext_i (the external wrenches, in their joint frames, through data.f)
    if !f_ext.is_empty() {
        for i in 1..n {
            data.f[i] = Force::zero();
        }
        subtract_external_wrenches(model, data, f_ext);
        for i in 1..n {
            let fi = data.f[i];
            data.bias[i] += fi;
        }
    }
    // Pass 2 (leaves to root): U_i = I^A_i S_i, D_i = S_i^T U_i + armature (+ E), u_i = tau_i - S_i^T p^A_i;
    // the parent receives I^a = I^A - U U^T / D and p^a = p^A + I^a c + U u / D.
    for i in (1..n).rev() {
        let kind = &model.kinds[i];
        let k = model.coord[i];
        let u = data.articulated[i].times_s(kind);
        let d = s_transpose(kind, &u) + model.armature[k] + extra.map_or(0.0, |e| e[k]);
        let ub = tau[k] - s_transpose(kind, &data.bias[i]);
        data.u[i] = u;
        data.d[i] = d;
        data.u_bias[i] = ub;
        let p = model.parents[i];
        if p > 0 {
            let c = data.bias_acc[i];
            let ia = &data.articulated[i];
            // p^a = p^A + I^A c + U (u - U^T c) / D
            let pa = data.bias[i] + ia.mul_motion(&c) + u * ((ub - c.dot(&u)) / d);
            let mut ia_child = *ia;
            ia_child.sub_rank_one(&u, d);
            let x = &data.parent_from_joint[i];
            let moved = ia_child.transform(x);
            data.articulated[p] += moved;
            let pf = x.act_force(&pa);
            data.bias[p] += pf;
        }
    }
    // Pass 3 (root to leaves): a' = X_i^-1 a_p + c_i, qdd_i = (u_i - U_i^T a') / D_i, a_i = a' + S_i qdd_i
    data.a[0] = Motion::new(-model.gravity, Vec3::zeros());
    for i in 1..n {
        let a_in = data.parent_from_joint[i].inv_act_motion(&data.a[model.parents[i]]) + data.bias_acc[i];
        let qdd = (data.u_bias[i] - a_in.dot(&data.u[i])) / data.d[i];
        data.qdd_joint[i] = qdd;
        data.qdd[model.coord[i]] = qdd;
        data.a[i] = a_in + model.kinds[i].motion_subspace() * qdd;
    }
    &data.qdd
}

/// The textbook name of [`forward_dynamics`] (articulated-body algorithm).
#[inline]
pub fn aba<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[Real],
    qd: &[Real],
    tau: &[Real],
    f_ext: &[ExternalWrench],
) -> &'a DVec {
    forward_dynamics(model, data, q, qd, tau, f_ext)
}

/// `H qdd = tau - nle(q, qd, f_ext)` by Cholesky (the path for models with mimic joints).
fn forward_dynamics_cholesky<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[Real],
    qd: &[Real],
    tau: &[Real],
    f_ext: &[ExternalWrench],
    extra: Option<&[Real]>,
) -> &'a DVec {
    // rhs = tau - (C qd + g - J^T F): inverse dynamics at qdd = 0 (data.qdd as the zero vector)
    rnea_passes(model, data, q, qd, None, f_ext);
    for k in 0..model.nq {
        data.qdd[k] = tau[k] - data.tau[k];
    }
    mass_matrix(model, data, q);
    Data::ensure_square(&mut data.scratch_qq, model.nq);
    data.scratch_qq.copy_from(&data.mass_matrix);
    if let Some(e) = extra {
        for k in 0..model.nq {
            data.scratch_qq[(k, k)] += e[k];
        }
    }
    if cholesky_in_place(&mut data.scratch_qq) {
        cholesky_solve_in_place(&data.scratch_qq, data.qdd.as_mut_slice());
    } else {
        data.qdd.fill(Real::NAN);
    }
    &data.qdd
}
