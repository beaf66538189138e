//! The Coriolis matrix `C(q, qd)` built from the Christoffel symbols, so that `Hdot - 2C` is
//! skew-symmetric, in O(n^2) by a recursion over composite bodies.
//!
//! The construction follows the equations of Echeandia & Wensing, "Numerical methods to compute the
//! Coriolis matrix and Christoffel symbols for rigid-body systems", J. Comput. Nonlinear Dyn. 16(9),
//! 2021. In world spatial coordinates, with `S_j` a joint's motion subspace, `Sdot_j = v_j x S_j` and
//! `I_k` a body's inertia, each body contributes `J_k^T (I_k Jdot_k + B_k J_k)` with the body-level factor
//!
//! `B(I, v) = 1/2 ( v x* I - I (v x) + (I v) xbar )`, where `(f xbar) v = v x* f`,
//!
//! which satisfies `B v = v x* I v` (so `C qd` equals the velocity terms of RNEA) and
//! `Idot - 2B = -(I v) xbar`, a skew operator (so `Hdot - 2C` is skew). Summing over subtrees, with
//! `I^c_i` and `B^c_i` the composite inertia and factor of joint `i`'s subtree, for `j` an ancestor of
//! (or equal to) `i`:
//!
//! `C_ij = S_i^T (I^c_i Sdot_j + B^c_i S_j)`, `C_ji = S_j^T (I^c_i Sdot_i + B^c_i S_i)`.

use crate::algo::kinematics::{forward_kinematics, joint_rates};
use crate::data::Data;
use crate::math::{skew, DMat, Mat3, Mat6, Real};
use crate::model::Model;
use crate::spatial::{Force, Inertia, Motion};

/// The 6x6 matrix of `m x (.)` on twists: `[[ [w]x, [v]x ], [0, [w]x]]` for `m = [v; w]`.
#[inline]
fn cross_motion_matrix(m: &Motion) -> Mat6 {
    let mut x = Mat6::zeros();
    let w = skew(&m.ang);
    x.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
    x.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
    x.fixed_view_mut::<3, 3>(0, 3).copy_from(&skew(&m.lin));
    x
}

/// The matrix of the map `v -> v x* f` (twist to wrench): `[[0, -[f]x], [-[f]x, -[n]x]]` for `f = [f; n]`.
#[inline]
fn cross_bar_matrix(f: &Force) -> Mat6 {
    let mut x = Mat6::zeros();
    let sf: Mat3 = -skew(&f.lin);
    x.fixed_view_mut::<3, 3>(0, 3).copy_from(&sf);
    x.fixed_view_mut::<3, 3>(3, 0).copy_from(&sf);
    x.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-skew(&f.ang)));
    x
}

/// The body-level Coriolis factor `B(I, v) = 1/2 ( v x* I - I (v x) + (I v) xbar )` (6x6, twist to
/// wrench, in the frame both `inertia` and `v` are expressed in).
pub fn coriolis_factor(inertia: &Inertia, v: &Motion) -> Mat6 {
    let m = inertia.to_matrix();
    let crm = cross_motion_matrix(v);
    // v x* = -(v x)^T
    let crf_m = -(crm.transpose() * m);
    let m_crm = m * crm;
    (crf_m - m_crm + cross_bar_matrix(&inertia.mul_motion(v))) * 0.5
}

#[inline]
fn apply(m: &Mat6, s: &Motion) -> Force {
    Force::from_vec(&(m * s.to_vec()))
}

#[inline]
fn apply_transpose(m: &Mat6, s: &Motion) -> Force {
    Force::from_vec(&m.tr_mul(&s.to_vec()))
}

/// The Coriolis matrix `C(q, qd)`, `nq x nq`: `C qd` is the velocity-product term of the equations of
/// motion (`inverse_dynamics(q, qd, 0) = C qd + g`) and `Hdot - 2C` is skew-symmetric (the Christoffel
/// choice `C_ij = sum_k Gamma_ijk qd_k`, `Gamma_ijk = 1/2 (dH_ij/dq_k + dH_ik/dq_j - dH_jk/dq_i)`).
///
/// `q`, `qd` have `nq` entries; returns `data.coriolis`. Fills the placements, `data.s_world`,
/// `data.s_dot_world`, `data.v_world` (spatial twists, world axes), `data.composite` (here in world
/// axes) and `data.composite_b`. With mimic joints, `C = G^T C_joint G`.
pub fn coriolis_matrix<'a>(model: &Model, data: &'a mut Data, q: &[Real], qd: &[Real]) -> &'a DMat {
    debug_assert!(qd.len() == model.nq);
    let n = model.njoints();
    forward_kinematics(model, data, q);
    joint_rates(model, qd, &mut data.qd_joint);
    // Forward pass (world spatial): S_i, v_i = v_p + S_i qd_i, Sdot_i = v_i x S_i, I_i, B(I_i, v_i)
    data.v_world[0] = Motion::zero();
    for i in 1..n {
        let x = &data.world_from_joint[i];
        let s = x.act_motion(&model.kinds[i].motion_subspace());
        let v = data.v_world[model.parents[i]] + s * data.qd_joint[i];
        data.s_world[i] = s;
        data.s_dot_world[i] = v.cross_motion(&s);
        data.v_world[i] = v;
        let inertia = model.inertias[i].transform(x);
        data.composite_b[i] = coriolis_factor(&inertia, &v);
        data.composite[i] = inertia;
    }
    Data::ensure_square(&mut data.coriolis, model.nq);
    data.coriolis.fill(0.0);
    // Backward pass: the subtree sums are plain sums in world coordinates.
    for i in (1..n).rev() {
        let (si, sdi) = (data.s_world[i], data.s_dot_world[i]);
        let ic = data.composite[i];
        let bc = data.composite_b[i];
        // F1 = I^c Sdot_i + B^c S_i (for C_ji), F2 = I^c S_i and F3 = B^c^T S_i (for C_ij)
        let f1 = ic.mul_motion(&sdi) + apply(&bc, &si);
        let f2 = ic.mul_motion(&si);
        let f3 = apply_transpose(&bc, &si);
        let (ci, mi) = (model.coord[i], model.coord_mult[i]);
        data.coriolis[(ci, ci)] += mi * mi * si.dot(&f1);
        let mut j = model.parents[i];
        while j > 0 {
            let m = mi * model.coord_mult[j];
            let cj = model.coord[j];
            let (sj, sdj) = (&data.s_world[j], &data.s_dot_world[j]);
            data.coriolis[(ci, cj)] += m * (sdj.dot(&f2) + sj.dot(&f3));
            data.coriolis[(cj, ci)] += m * sj.dot(&f1);
            j = model.parents[j];
        }
        let p = model.parents[i];
        if p > 0 {
            data.composite[p] += ic;
            data.composite_b[p] += bc;
        }
    }
    &data.coriolis
}
