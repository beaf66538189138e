//! Analytical derivatives of the dynamics: `d tau / dq`, `d tau / dqd` of inverse dynamics (RNEA) and
//! `d qdd / dq`, `d qdd / dqd`, `d qdd / dtau` of forward dynamics, in `O(n d)` for a tree of `n` joints
//! and depth `d` (`O(n^2)` for a chain), without finite differences.
//!
//! The recursion is the world-frame one of Carpentier and Mansard, "Analytical derivatives of rigid body
//! dynamics algorithms", RSS 2018, written here in a compact pairwise form. Every quantity is a spatial
//! (Plücker) vector in world axes about the world origin: `S_k` a joint's motion subspace, `v_i`, `a_i`
//! body twists and accelerations (`a_0 = -g`), `I_i` body inertias, `F_j = sum_{i in sub(j)} f_i` the
//! wrench joint `j` transmits, `f_i = I_i a_i + v_i x* I_i v_i - f_ext_i`, `tau_j = S_j^T F_j`. For
//! `k` an ancestor of (or equal to) `i`, with `p = parent(k)`,
//!
//! `d S_j / d q_k = S_k x S_j`, `d v_i / d q_k = S_k x v_i + w_k`, `d a_i / d q_k = S_k x a_i + u_k +
//! w_k x v_i`, where `w_k = v_p x S_k` and `u_k = a_p x S_k + v_p x w_k`,
//!
//! and the part of each body's wrench that moves rigidly with joint `k` (`S_k x* f_i`) cancels against
//! `d S_j / d q_k` in `tau_j` (`(S_k x S_j)^T F + S_j^T (S_k x* F) = 0`). What remains, summed over the
//! subtree `m` (the deeper of `j` and `k`), uses the composite inertia `I^c_m` and the composite factor
//! `B^c_m = sum B(I_i, v_i)`, `B(I, v) x = I (x x v) + x x* (I v) + v x* (I x)`:
//!
//! - `k` ancestor of or equal to `j`: `d tau_j / d q_k = S_j^T (I^c_j u_k + B^c_j w_k + E_j S_k)`,
//!   `d tau_j / d qd_k = S_j^T (B^c_j S_k + 2 I^c_j w_k)`;
//! - `j` a strict ancestor of `k`: `d tau_j / d q_k = S_j^T (S_k x* F_k + I^c_k u_k + B^c_k w_k +
//!   E_k S_k)`, `d tau_j / d qd_k = S_j^T (B^c_k S_k + 2 I^c_k w_k)`;
//! - otherwise (different branches) zero.
//!
//! `E_m` corrects for the external wrenches, which are fixed in world axes rather than in the body: for a
//! force `f` and moment `n` (about the point `p`) it is `E S = [w x f; w x n + p x (w x f)]`, `w` the
//! angular part of `S`, summed over the wrenches on the subtree. Mimic joints fold onto the coordinates by
//! `d tau / dq = G^T (d tau_joint / d q_joint) G`; the armature adds `armature qdd`, whose derivatives in
//! `q` and `qd` are zero. Forward dynamics follows from `tau = ID(q, qd, FD(q, qd, tau))`:
//! `d qdd / dx = -H^-1 d tau / dx` at `qdd = FD(q, qd, tau)` for `x = q, qd`, and `d qdd / d tau = H^-1`.
//! As in [`crate::algo::inverse_dynamics`] and [`crate::algo::forward_dynamics`], joint damping and friction
//! are not part of these dynamics (the simulator adds them); the simulated plant's viscous damping
//! `tau_d = -diag(damping) qd` adds `-H^-1 diag(damping)` to `d qdd / dqd`.

use crate::algo::crba::{cholesky_solve_in_place, inverse_mass_matrix};
use crate::algo::forward_dynamics;
use crate::algo::rnea::{rnea_passes, ExternalWrench};
use crate::data::{Data, EAGER_DENSE_MAX_NQ};
use crate::math::{skew, DMat, DVec, Mat3, Mat6, Real, Vec3, Vec6};
use crate::model::Model;
use crate::spatial::{Force, Inertia, Motion};

/// The buffers of the derivative algorithms (a field of [`Data`], `data.derivatives`). Joint arrays have
/// `model.njoints()` entries; every spatial vector is in world axes about the world origin.
#[derive(Clone, Debug)]
pub struct DerivativeData {
    /// `d tau / dq`, `nq x nq` ([`inverse_dynamics_derivatives`], also the intermediate of
    /// [`forward_dynamics_derivatives`]). Lazily sized above `EAGER_DENSE_MAX_NQ` coordinates.
    pub dtau_dq: DMat,
    /// `d tau / dqd`, `nq x nq` (the same).
    pub dtau_dqd: DMat,
    /// `d qdd / dq`, `nq x nq` ([`forward_dynamics_derivatives`]).
    pub dqdd_dq: DMat,
    /// `d qdd / dqd`, `nq x nq` ([`forward_dynamics_derivatives`]).
    pub dqdd_dqd: DMat,
    /// The accelerations `FD(q, qd, tau)`, `nq` ([`forward_dynamics_derivatives`]).
    pub qdd: DVec,
    /// Joint motion subspaces `S_k`, world spatial.
    pub s: Vec<Motion>,
    /// Body twists `v_i`, world spatial.
    pub v: Vec<Motion>,
    /// Body accelerations `a_i` (with `-g` at the base), world spatial.
    pub a: Vec<Motion>,
    /// `w_k = v_parent x S_k`.
    pub w: Vec<Motion>,
    /// `u_k = a_parent x S_k + v_parent x w_k`.
    pub u: Vec<Motion>,
    /// The transmitted wrenches `F_j` (subtree sums, external wrenches subtracted), world spatial.
    pub f: Vec<Force>,
    /// Composite inertias `I^c_j` of each subtree, world axes about the world origin.
    pub composite: Vec<Inertia>,
    /// Composite momenta `sum_{i in sub(j)} I_i v_i`.
    pub momentum: Vec<Force>,
    /// Composite `A^c_j = sum_{i in sub(j)} (v_i x*) I_i` (6x6); `B^c = A^c + A^c^T + (h^c xbar)`.
    pub a_mat: Vec<Mat6>,
    /// The external-wrench correction `E_j` of each subtree as its two 3x3 blocks `[top, bottom]`
    /// (`E S = [top w; bottom w]`).
    pub ext: Vec<[Mat3; 2]>,
}

/// A dense `n x n` zero matrix when `n <= EAGER_DENSE_MAX_NQ`, else an empty one (sized on first use).
fn dense(n: usize) -> DMat {
    if n <= EAGER_DENSE_MAX_NQ {
        DMat::zeros(n, n)
    } else {
        DMat::zeros(0, 0)
    }
}

impl DerivativeData {
    /// Buffers for `model` (`O(njoints)`, plus four `nq x nq` matrices when `nq <= EAGER_DENSE_MAX_NQ`).
    pub fn new(model: &Model) -> Self {
        let nj = model.njoints();
        let nq = model.nq;
        DerivativeData {
            dtau_dq: dense(nq),
            dtau_dqd: dense(nq),
            dqdd_dq: dense(nq),
            dqdd_dqd: dense(nq),
            qdd: DVec::zeros(nq),
            s: vec![Motion::zero(); nj],
            v: vec![Motion::zero(); nj],
            a: vec![Motion::zero(); nj],
            w: vec![Motion::zero(); nj],
            u: vec![Motion::zero(); nj],
            f: vec![Force::zero(); nj],
            composite: vec![Inertia::zero(); nj],
            momentum: vec![Force::zero(); nj],
            a_mat: vec![Mat6::zeros(); nj],
            ext: vec![[Mat3::zeros(); 2]; nj],
        }
    }
}

#[inline]
fn vec6_motion(m: &Motion) -> Vec6 {
    m.to_vec()
}

/// `B x = A x + A^T x + x x* h` for the composite factor `B = A + A^T + (h xbar)`.
#[inline]
fn b_times(a: &Mat6, h: &Force, x: &Motion) -> Force {
    let xv = vec6_motion(x);
    Force::from_vec(&(a * xv + a.tr_mul(&xv))) + x.cross_force(h)
}

/// `B^T x = A x + A^T x - x x* h` (the `xbar` block is antisymmetric).
#[inline]
fn b_transpose_times(a: &Mat6, h: &Force, x: &Motion) -> Force {
    let xv = vec6_motion(x);
    Force::from_vec(&(a * xv + a.tr_mul(&xv))) - x.cross_force(h)
}

/// The partial derivatives of inverse dynamics,
///
/// `d tau / dq` and `d tau / dqd` (both `nq x nq`, row = torque, column = coordinate) of
/// `tau = H(q) qdd + C(q, qd) qd + g(q) - sum_f J_f(q)^T F_f` ([`crate::algo::inverse_dynamics`], the
/// same gravity, armature, mimic map and external wrenches; `F_f` fixed in world axes), by the
/// recursion in the module docs (`d tau / dqdd = H(q)`, [`crate::algo::mass_matrix`]).
///
/// `q`, `qd`, `qdd` have `nq` entries. Returns `(data.derivatives.dtau_dq, data.derivatives.dtau_dqd)`;
/// also leaves `tau` in `data.tau` and RNEA's fields filled. Allocation-free (after the first call on a
/// model with more than `EAGER_DENSE_MAX_NQ` coordinates).
pub fn inverse_dynamics_derivatives<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[Real],
    qd: &[Real],
    qdd: &[Real],
    f_ext: &[ExternalWrench],
) -> (&'a DMat, &'a DMat) {
    debug_assert!(qdd.len() == model.nq);
    rnea_passes(model, data, q, qd, Some(qdd), f_ext);
    // rotor inertia: tau_k += armature_k qdd_k (no q or qd dependence)
    for k in 0..model.nq {
        data.tau[k] += model.armature[k] * qdd[k];
    }
    derivatives_after_rnea(model, data, f_ext);
    (&data.derivatives.dtau_dq, &data.derivatives.dtau_dqd)
}

/// The textbook name of [`inverse_dynamics_derivatives`] (Pinocchio's `computeRNEADerivatives`).
#[inline]
pub fn rnea_derivatives<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[Real],
    qd: &[Real],
    qdd: &[Real],
    f_ext: &[ExternalWrench],
) -> (&'a DMat, &'a DMat) {
    inverse_dynamics_derivatives(model, data, q, qd, qdd, f_ext)
}

/// The derivative passes, after `rnea_passes` filled `data.world_from_joint`, `data.v`, `data.a`
/// (joint frames) and `data.f` (transmitted wrenches in joint frames).
fn derivatives_after_rnea(model: &Model, data: &mut Data, f_ext: &[ExternalWrench]) {
    let n = model.njoints();
    let nq = model.nq;
    let dd = &mut data.derivatives;
    Data::ensure_square(&mut dd.dtau_dq, nq);
    Data::ensure_square(&mut dd.dtau_dqd, nq);
    dd.v[0] = Motion::zero();
    dd.a[0] = Motion::new(-model.gravity, Vec3::zeros());
    // Forward pass: world S_k, v_i, a_i, w_k = v_p x S_k, u_k = a_p x S_k + v_p x w_k, and each body's
    // I_i, h_i = I_i v_i, A_i = (v_i x*) I_i, F_i
    for i in 1..n {
        let p = model.parents[i];
        let x = &data.world_from_joint[i];
        let s = x.act_motion(&model.kinds[i].motion_subspace());
        let v = x.act_motion(&data.v[i]);
        let w = dd.v[p].cross_motion(&s);
        dd.u[i] = dd.a[p].cross_motion(&s) + dd.v[p].cross_motion(&w);
        dd.w[i] = w;
        dd.s[i] = s;
        dd.v[i] = v;
        dd.a[i] = x.act_motion(&data.a[i]);
        dd.f[i] = x.act_force(&data.f[i]);
        let inertia = model.inertias[i].transform(x);
        dd.momentum[i] = inertia.mul_motion(&v);
        dd.a_mat[i] = v.cross_force_matrix() * inertia.to_matrix();
        dd.composite[i] = inertia;
        dd.ext[i] = [Mat3::zeros(); 2];
    }
    // E: top -= [f]x, bottom -= [n]x + [p]x [f]x for each wrench (moment n about its point p)
    for e in f_ext {
        let fr = &model.frames[e.frame];
        let j = fr.joint;
        if j == 0 {
            continue;
        }
        let p = data.world_from_joint[j].act_point(&fr.joint_from_frame.trans);
        let sf = skew(&e.wrench.lin);
        dd.ext[j][0] -= sf;
        dd.ext[j][1] -= skew(&e.wrench.ang) + skew(&p) * sf;
    }
    dd.dtau_dq.fill(0.0);
    dd.dtau_dqd.fill(0.0);
    // Backward pass: composites complete at i, then every pair (i, k) with k on the path from i to the root
    for i in (1..n).rev() {
        let s = dd.s[i];
        let ic = dd.composite[i];
        let (am, h) = (dd.a_mat[i], dd.momentum[i]);
        let [top, bot] = dd.ext[i];
        // alpha = I^c_i S_i, beta = B^c_i^T S_i, eps = E_i^T S_i (an angular 3-vector)
        let alpha = ic.mul_motion(&s);
        let beta = b_transpose_times(&am, &h, &s);
        let eps = top.tr_mul(&s.lin) + bot.tr_mul(&s.ang);
        // gamma = S_i x* F_i + I^c_i u_i + B^c_i w_i + E_i S_i, eta = B^c_i S_i + 2 I^c_i w_i
        let (ui, wi) = (dd.u[i], dd.w[i]);
        let gamma =
            s.cross_force(&dd.f[i]) + ic.mul_motion(&ui) + b_times(&am, &h, &wi) + Force::new(top * s.ang, bot * s.ang);
        let eta = b_times(&am, &h, &s) + ic.mul_motion(&wi) * 2.0;
        let (ci, mi) = (model.coord[i], model.coord_mult[i]);
        let mut k = i;
        while k > 0 {
            let (ck, mk) = (model.coord[k], model.coord_mult[k] * mi);
            let (sk, uk, wk) = (&dd.s[k], &dd.u[k], &dd.w[k]);
            // k ancestor of or equal to i: d tau_i / d q_k, d tau_i / d qd_k
            dd.dtau_dq[(ci, ck)] += mk * (alpha.dot(uk) + beta.dot(wk) + eps.dot(&sk.ang));
            dd.dtau_dqd[(ci, ck)] += mk * (beta.dot(sk) + 2.0 * alpha.dot(wk));
            if k != i {
                // k a strict ancestor of i: d tau_k / d q_i, d tau_k / d qd_i
                dd.dtau_dq[(ck, ci)] += mk * sk.dot(&gamma);
                dd.dtau_dqd[(ck, ci)] += mk * sk.dot(&eta);
            }
            k = model.parents[k];
        }
        let p = model.parents[i];
        if p > 0 {
            let (ic_i, ext_i) = (dd.composite[i], dd.ext[i]);
            dd.composite[p] += ic_i;
            dd.momentum[p] += h;
            dd.a_mat[p] += am;
            dd.ext[p][0] += ext_i[0];
            dd.ext[p][1] += ext_i[1];
        }
    }
}

/// The partial derivatives of forward dynamics `qdd = FD(q, qd, tau)` ([`crate::algo::forward_dynamics`],
/// same model terms and external wrenches):
///
/// `d qdd / dq = -H^-1 d tau / dq`, `d qdd / dqd = -H^-1 d tau / dqd` (inverse dynamics differentiated at
/// `qdd = FD(q, qd, tau)`), `d qdd / d tau = H^-1` (by a Cholesky factorisation of `H`), all `nq x nq`.
///
/// `q`, `qd`, `tau` have `nq` entries. Returns `(dqdd_dq, dqdd_dqd, dqdd_dtau)` =
/// `(data.derivatives.dqdd_dq, data.derivatives.dqdd_dqd, data.mass_matrix_inv)`, and leaves the
/// accelerations in `data.derivatives.qdd` and `d tau/dq`, `d tau/dqd` in `data.derivatives`. A singular
/// `H` gives non-finite entries. Allocation-free (after the first call on a large model).
pub fn forward_dynamics_derivatives<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[Real],
    qd: &[Real],
    tau: &[Real],
    f_ext: &[ExternalWrench],
) -> (&'a DMat, &'a DMat, &'a DMat) {
    let nq = model.nq;
    forward_dynamics(model, data, q, qd, tau, f_ext);
    data.derivatives.qdd.copy_from(&data.qdd);
    // tau = ID(q, qd, qdd) at the forward-dynamics solution: its derivatives, then H^-1
    let qdd = std::mem::replace(&mut data.derivatives.qdd, DVec::zeros(0));
    rnea_passes(model, data, q, qd, Some(qdd.as_slice()), f_ext);
    data.derivatives.qdd = qdd;
    derivatives_after_rnea(model, data, f_ext);
    inverse_mass_matrix(model, data, q);
    let dd = &mut data.derivatives;
    Data::ensure_square(&mut dd.dqdd_dq, nq);
    Data::ensure_square(&mut dd.dqdd_dqd, nq);
    if data.mass_matrix_inv.iter().any(|x| x.is_nan()) {
        dd.dqdd_dq.fill(Real::NAN);
        dd.dqdd_dqd.fill(Real::NAN);
    } else {
        // d qdd / dx = -H^-1 d tau / dx, column by column with the Cholesky factor L (H = L L^T) that
        // inverse_mass_matrix left in data.scratch_qq
        for (out, src) in [(&mut dd.dqdd_dq, &dd.dtau_dq), (&mut dd.dqdd_dqd, &dd.dtau_dqd)] {
            out.copy_from(src);
            *out *= -1.0;
            for col in out.as_mut_slice().chunks_exact_mut(nq.max(1)) {
                cholesky_solve_in_place(&data.scratch_qq, col);
            }
        }
    }
    (&dd.dqdd_dq, &dd.dqdd_dqd, &data.mass_matrix_inv)
}

/// The textbook name of [`forward_dynamics_derivatives`] (Pinocchio's `computeABADerivatives`).
#[inline]
pub fn aba_derivatives<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[Real],
    qd: &[Real],
    tau: &[Real],
    f_ext: &[ExternalWrench],
) -> (&'a DMat, &'a DMat, &'a DMat) {
    forward_dynamics_derivatives(model, data, q, qd, tau, f_ext)
}
