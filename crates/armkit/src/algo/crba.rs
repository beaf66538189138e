//! The joint-space mass matrix by the composite rigid body algorithm (CRBA), its inverse, and the
//! small dense Cholesky factorisation the dynamics algorithms share.
//!
//! Featherstone, *Rigid Body Dynamics Algorithms*, 2008, ch. 6.2: with `I^c_i` the inertia of joint `i`'s
//! whole subtree, `H_ij = S_i^T X I^c_i S_j` for `j` an ancestor of (or equal to) `i`, and 0 for joints
//! on different branches.

use crate::algo::kinematics::forward_kinematics;
use crate::data::Data;
use crate::math::{DMat, Mat3, Real, Vec3};
use crate::model::{JointKind, Model};
use crate::spatial::{Force, Inertia, Motion, Se3};

/// The joint-space mass (inertia) matrix `H(q)`, `nq x nq`, symmetric positive (semi-)definite, with the
/// joint armature `model.armature` added to its diagonal. The kinetic energy is `1/2 qd^T H qd`.
///
/// `q` has `nq` entries; returns `data.mass_matrix`. Fills the placements (`forward_kinematics`),
/// `data.s_world` and `data.composite` (composite inertias in world axes about the world origin).
/// With mimic joints, `H = G^T H_joint G`.
pub fn mass_matrix<'a>(model: &Model, data: &'a mut Data, q: &[Real]) -> &'a DMat {
    debug_assert!(q.len() == model.nq && data.fits(model));
    forward_kinematics(model, data, q);
    mass_matrix_after_placements(model, data);
    &data.mass_matrix
}

/// The textbook name of [`mass_matrix`] (composite rigid body algorithm).
#[inline]
pub fn crba<'a>(model: &Model, data: &'a mut Data, q: &[Real]) -> &'a DMat {
    mass_matrix(model, data, q)
}

/// [`mass_matrix`] from the current `data.world_from_joint`, in world coordinates: with `S_i` the motion
/// subspace as a world spatial twist and `Y_i` the composite inertia of joint `i`'s subtree about the world
/// origin (a plain sum of the bodies' world inertias), `F_i = Y_i S_i` and `H_ij = S_j . F_i` for `j` an
/// ancestor of (or equal to) `i`. No force is moved between frames.
pub(crate) fn mass_matrix_after_placements(model: &Model, data: &mut Data) {
    let n = model.njoints();
    let nq = model.nq;
    let mimic = model.has_mimic();
    // Forward: S_i and the body inertias in world coordinates
    for i in 1..n {
        let x = &data.world_from_joint[i];
        data.s_world[i] = world_subspace(&model.kinds[i], x);
        data.composite[i] = inertia_to_parent(&model.inertias[i], x);
    }
    // a serial chain with one coordinate per joint (joint i drives coordinate i - 1): every entry is
    // an ancestor pair, so the columns are written whole
    let chain = !mimic && (1..n).all(|i| model.parents[i] == i - 1 && model.coord[i] == i - 1);
    if chain {
        chain_backward(model, data);
        return;
    }
    let h = data.mass_matrix.as_mut_slice();
    h.fill(0.0);
    // Backward pass: when joint i is reached, its subtree's composite inertia is complete.
    for i in (1..n).rev() {
        let yi = data.composite[i];
        let si = data.s_world[i];
        let f = yi.mul_motion(&si);
        let ci = model.coord[i];
        if mimic {
            let mi = model.coord_mult[i];
            h[ci * nq + ci] += mi * mi * si.dot(&f);
            let mut j = model.parents[i];
            while j > 0 {
                let hij = mi * model.coord_mult[j] * data.s_world[j].dot(&f);
                let cj = model.coord[j];
                h[ci * nq + cj] += hij;
                h[cj * nq + ci] += hij;
                j = model.parents[j];
            }
        } else {
            // one entry per pair: plain stores
            h[ci * nq + ci] = si.dot(&f);
            let mut j = model.parents[i];
            while j > 0 {
                let hij = data.s_world[j].dot(&f);
                let cj = model.coord[j];
                h[ci * nq + cj] = hij;
                h[cj * nq + ci] = hij;
                j = model.parents[j];
            }
        }
        let p = model.parents[i];
        if p > 0 {
            data.composite[p] += yi;
        }
    }
    for k in 0..nq {
        h[k * nq + k] += model.armature[k];
    }
}

/// The backward pass of [`mass_matrix_after_placements`] for a serial chain with `coord[i] = i - 1`:
/// column `i - 1` of `H` above the diagonal is `S_j . F_i` for `j = 1..=i`, then the lower triangle
/// is mirrored.
fn chain_backward(model: &Model, data: &mut Data) {
    let n = model.njoints();
    let nq = model.nq;
    let h = data.mass_matrix.as_mut_slice();
    for i in (1..n).rev() {
        let yi = data.composite[i];
        let f = yi.mul_motion(&data.s_world[i]);
        let col = &mut h[(i - 1) * nq..(i - 1) * nq + i];
        for (hj, sj) in col.iter_mut().zip(&data.s_world[1..=i]) {
            *hj = sj.dot(&f);
        }
        if i > 1 {
            data.composite[i - 1] += yi;
        }
    }
    for c in 0..nq {
        h[c * nq + c] += model.armature[c];
        for r in c + 1..nq {
            h[c * nq + r] = h[r * nq + c];
        }
    }
}

/// The motion subspace of a joint placed at `world_from_joint = (R, t)` as a world spatial twist:
/// `[t x R a; R a]` (revolute, axis `a`), `[R a; 0]` (prismatic).
#[inline]
fn world_subspace(kind: &JointKind, world_from_joint: &Se3) -> Motion {
    match kind {
        JointKind::Revolute { axis } => {
            let w = world_from_joint.rot * axis;
            Motion { lin: world_from_joint.trans.cross(&w), ang: w }
        }
        JointKind::Prismatic { axis } => Motion { lin: world_from_joint.rot * axis, ang: Vec3::zeros() },
        JointKind::Base => Motion::zero(),
    }
}

/// `S^T f` for a one-degree-of-freedom joint: `axis . n` (revolute) or `axis . f` (prismatic).
#[inline]
pub(crate) fn s_transpose(kind: &JointKind, f: &Force) -> Real {
    match kind {
        JointKind::Revolute { axis } => axis.dot(&f.ang),
        JointKind::Prismatic { axis } => axis.dot(&f.lin),
        JointKind::Base => 0.0,
    }
}

/// `inertia` (in frame `b`) expressed in frame `a`, for `a_from_b = (R, t)`: `h_a = R h + m t`,
/// `I_a = R I R^T - [t]x[R h]x - [h_a]x[t]x`, with `[a]x[b]x = b a^T - (a . b) 1` (the same map as
/// [`Inertia::transform`], with outer products in place of skew-matrix products).
#[inline]
pub(crate) fn inertia_to_parent(inertia: &Inertia, a_from_b: &Se3) -> Inertia {
    let (r, t) = (&a_from_b.rot, &a_from_b.trans);
    let hr = r * inertia.h;
    let h = hr + t * inertia.mass;
    // R I R^T with I symmetric: M = R I, then the upper triangle of M R^T
    let m = r * inertia.i_o;
    let mut i_o = Mat3::zeros();
    for a in 0..3 {
        for b in a..3 {
            let v = m[(a, 0)] * r[(b, 0)] + m[(a, 1)] * r[(b, 1)] + m[(a, 2)] * r[(b, 2)] - hr[a] * t[b] - t[a] * h[b];
            i_o[(a, b)] = v;
        }
    }
    let d = t.dot(&hr) + t.dot(&h);
    i_o[(0, 0)] += d;
    i_o[(1, 1)] += d;
    i_o[(2, 2)] += d;
    i_o[(1, 0)] = i_o[(0, 1)];
    i_o[(2, 0)] = i_o[(0, 2)];
    i_o[(2, 1)] = i_o[(1, 2)];
    Inertia { mass: inertia.mass, h, i_o }
}

/// The inverse mass matrix `H(q)^-1`, `nq x nq`: [`mass_matrix`], a Cholesky factorisation
/// `H = L L^T`, then `H^-1 = L^-T L^-1` column by column (O(nq^3), which for an arm is cheaper than the
/// bookkeeping of the O(nq^2) articulated-body method).
///
/// `q` has `nq` entries; returns `data.mass_matrix_inv` (symmetric). Leaves `L` in the lower triangle
/// of `data.scratch_qq`. When `H` is singular (a massless subtree without armature) the result is
/// filled with NaN.
pub fn inverse_mass_matrix<'a>(model: &Model, data: &'a mut Data, q: &[Real]) -> &'a DMat {
    mass_matrix(model, data, q);
    data.scratch_qq.copy_from(&data.mass_matrix);
    let nq = model.nq;
    if !cholesky_in_place(&mut data.scratch_qq) {
        data.mass_matrix_inv.fill(Real::NAN);
        return &data.mass_matrix_inv;
    }
    data.mass_matrix_inv.fill(0.0);
    for k in 0..nq {
        data.mass_matrix_inv[(k, k)] = 1.0;
        let col = &mut data.mass_matrix_inv.as_mut_slice()[k * nq..(k + 1) * nq];
        cholesky_solve_in_place(&data.scratch_qq, col);
    }
    &data.mass_matrix_inv
}

/// Cholesky factorisation `A = L L^T` in place: the lower triangle of `a` becomes `L` (the strict upper
/// triangle is left as it was). Returns false when `a` is not positive definite.
pub(crate) fn cholesky_in_place(a: &mut DMat) -> bool {
    let n = a.nrows();
    for j in 0..n {
        // L_jj = sqrt(A_jj - sum_k L_jk^2)
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        // (also false for NaN)
        if d.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return false;
        }
        let ljj = d.sqrt();
        a[(j, j)] = ljj;
        // L_ij = (A_ij - sum_k L_ik L_jk) / L_jj
        for i in j + 1..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / ljj;
        }
    }
    true
}

/// Solves `L y = b` in place (`b` becomes `y`), `L` the lower triangle of `l`.
pub(crate) fn forward_substitute(l: &DMat, b: &mut [Real]) {
    let n = l.nrows();
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[(i, k)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
}

/// Solves `L^T x = y` in place (`y` becomes `x`), `L` the lower triangle of `l`.
pub(crate) fn back_substitute(l: &DMat, y: &mut [Real]) {
    let n = l.nrows();
    for i in (0..n).rev() {
        let mut s = y[i];
        for k in i + 1..n {
            s -= l[(k, i)] * y[k];
        }
        y[i] = s / l[(i, i)];
    }
}

/// Solves `L L^T x = b` in place.
pub(crate) fn cholesky_solve_in_place(l: &DMat, b: &mut [Real]) {
    forward_substitute(l, b);
    back_substitute(l, b);
}
