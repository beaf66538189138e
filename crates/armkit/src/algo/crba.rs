//! The joint-space mass matrix by the composite rigid body algorithm (CRBA), its inverse, and the
//! small dense Cholesky factorisation the dynamics algorithms share.
//!
//! Featherstone, *Rigid Body Dynamics Algorithms*, 2008, ch. 6.2: with `I^c_i` the inertia of joint `i`'s
//! whole subtree, `H_ij = S_i^T X I^c_i S_j` for `j` an ancestor of (or equal to) `i`, and 0 for joints
//! on different branches.

use crate::algo::kinematics::forward_kinematics;
use crate::data::Data;
use crate::math::{skew, DMat, Mat3, Real, Vec3};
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
    Data::ensure_square(&mut data.mass_matrix, nq);
    let mimic = model.has_mimic();
    // Forward: S_i and the body inertias in world coordinates
    let stale = model.inertias[1..].iter().zip(&data.body_factors_of[1..]).fold(0, |d, (a, b)| d | bit_diff(a, b));
    if stale != 0 {
        for i in 1..n {
            if bit_diff(&data.body_factors_of[i], &model.inertias[i]) != 0 {
                data.body_factors[i] = BodyFactors::new(&model.inertias[i]);
                data.body_factors_of[i] = model.inertias[i];
            }
        }
    }
    for i in 1..n {
        let x = &data.world_from_joint[i];
        data.s_world[i] = world_subspace(&model.kinds[i], x);
        data.composite[i] = data.body_factors[i].transform(x);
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

/// A body's inertia as mass `m`, centre of mass `c` and the rotational inertia about the centre of
/// mass split as `I_c = lambda 1 + u_0 u_0^T + u_1 u_1^T` (from its eigen-decomposition: `lambda` the
/// smallest eigenvalue, `u_k = sqrt(lambda_k - lambda) e_k` for the other two; exact for any symmetric
/// `I_c`), all in the body's frame. Rotating it costs two matrix-vector products instead of `R I R^T`.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct BodyFactors {
    mass: Real,
    c: Vec3,
    lambda: Real,
    u: [Vec3; 2],
}

impl BodyFactors {
    pub(crate) fn new(inertia: &Inertia) -> Self {
        let (mass, c) = (inertia.mass, inertia.com());
        // I_c = I_o + m [c]x^2; for a massless body c = 0 and I_c = I_o
        let sc = skew(&c);
        let i_c = inertia.i_o + sc * sc * mass;
        let (values, vectors) = jacobi_eigen(&((i_c + i_c.transpose()) * 0.5));
        let mut k = [0, 1, 2];
        k.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
        let lambda = values[k[0]];
        let u = [1, 2].map(|m| vectors.column(k[m]) * (values[k[m]] - lambda).max(0.0).sqrt());
        BodyFactors { mass, c, lambda, u }
    }

    /// The inertia expressed in `a`, for the body in `b` and `a_from_b = (R, t)`: with `c_a = R c + t`,
    /// `h_a = m c_a`, `v_k = R u_k`: `I_a = (lambda + h_a . c_a) 1 + v_0 v_0^T + v_1 v_1^T - h_a c_a^T`
    /// (the parallel-axis theorem `I_a = R I_c R^T - m [c_a]x^2`).
    #[inline]
    fn transform(&self, a_from_b: &Se3) -> Inertia {
        let r = &a_from_b.rot;
        let c = r * self.c + a_from_b.trans;
        let h = c * self.mass;
        let (v0, v1) = (r * self.u[0], r * self.u[1]);
        let d = self.lambda + h.dot(&c);
        let mut i_o = Mat3::zeros();
        for a in 0..3 {
            for b in a..3 {
                i_o[(a, b)] = v0[a] * v0[b] + v1[a] * v1[b] - h[a] * c[b];
            }
        }
        i_o[(0, 0)] += d;
        i_o[(1, 1)] += d;
        i_o[(2, 2)] += d;
        i_o[(1, 0)] = i_o[(0, 1)];
        i_o[(2, 0)] = i_o[(0, 2)];
        i_o[(2, 1)] = i_o[(1, 2)];
        Inertia { mass: self.mass, h, i_o }
    }
}

/// Eigenvalues and orthonormal eigenvectors (columns) of a symmetric 3x3 matrix by cyclic Jacobi
/// rotations (Golub and Van Loan, *Matrix Computations*, 4th ed., 8.5), accurate to rounding; NaN
/// input gives NaN values.
fn jacobi_eigen(a: &Mat3) -> (Vec3, Mat3) {
    let mut a = *a;
    let mut v = Mat3::identity();
    for _ in 0..64 {
        let off = a[(0, 1)].powi(2) + a[(0, 2)].powi(2) + a[(1, 2)].powi(2);
        let diag = a[(0, 0)].powi(2) + a[(1, 1)].powi(2) + a[(2, 2)].powi(2);
        if !(off > Real::EPSILON * Real::EPSILON * 1e-4 * diag) {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[(p, q)] == 0.0 {
                continue;
            }
            // the rotation that zeroes a_pq: tan = t, the smaller root of t^2 + 2 theta t - 1 = 0
            let theta = (a[(q, q)] - a[(p, p)]) / (2.0 * a[(p, q)]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let cs = 1.0 / (t * t + 1.0).sqrt();
            let sn = t * cs;
            let mut j = Mat3::identity();
            j[(p, p)] = cs;
            j[(q, q)] = cs;
            j[(p, q)] = sn;
            j[(q, p)] = -sn;
            a = j.transpose() * a * j;
            a[(p, q)] = 0.0;
            a[(q, p)] = 0.0;
            v *= j;
        }
    }
    (a.diagonal(), v)
}

/// Zero exactly when two inertias are bit for bit the same (a branch-free check, cheap enough for
/// every call).
#[inline]
fn bit_diff(a: &Inertia, b: &Inertia) -> u64 {
    let (ia, ib) = (a.i_o.as_slice(), b.i_o.as_slice());
    let mut diff = (a.mass.to_bits() ^ b.mass.to_bits())
        | (a.h.x.to_bits() ^ b.h.x.to_bits())
        | (a.h.y.to_bits() ^ b.h.y.to_bits())
        | (a.h.z.to_bits() ^ b.h.z.to_bits());
    for k in 0..9 {
        diff |= ia[k].to_bits() ^ ib[k].to_bits();
    }
    diff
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

/// The inverse mass matrix `H(q)^-1`, `nq x nq`: [`mass_matrix`], a Cholesky factorisation
/// `H = L L^T`, then `H^-1 = L^-T L^-1` column by column (O(nq^3), which for an arm is cheaper than the
/// bookkeeping of the O(nq^2) articulated-body method).
///
/// `q` has `nq` entries; returns `data.mass_matrix_inv` (symmetric). Leaves `L` in the lower triangle
/// of `data.scratch_qq`. When `H` is singular (a massless subtree without armature) the result is
/// filled with NaN.
pub fn inverse_mass_matrix<'a>(model: &Model, data: &'a mut Data, q: &[Real]) -> &'a DMat {
    mass_matrix(model, data, q);
    let nq = model.nq;
    Data::ensure_square(&mut data.scratch_qq, nq);
    Data::ensure_square(&mut data.mass_matrix_inv, nq);
    data.scratch_qq.copy_from(&data.mass_matrix);
    if !crate::linalg::cholesky_mat(&mut data.scratch_qq) {
        data.mass_matrix_inv.fill(Real::NAN);
        return &data.mass_matrix_inv;
    }
    data.mass_matrix_inv.fill(0.0);
    for k in 0..nq {
        data.mass_matrix_inv[(k, k)] = 1.0;
        let col = &mut data.mass_matrix_inv.as_mut_slice()[k * nq..(k + 1) * nq];
        crate::linalg::cholesky_solve(&data.scratch_qq, col);
    }
    &data.mass_matrix_inv
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::rotation::axis_angle_to_matrix;

    /// The factored transform equals `Inertia::transform` (general, point-mass, rod-like, massless,
    /// zero and non-physical inertias).
    #[test]
    fn body_factors_transform_matches_inertia_transform() {
        let x = Se3 {
            rot: axis_angle_to_matrix(&Vec3::new(0.3, -0.8, 0.5).normalize(), 2.1),
            trans: Vec3::new(0.4, -1.2, 0.7),
        };
        let c = Vec3::new(0.1, -0.05, 0.3);
        let general = Mat3::new(0.7, 0.01, -0.02, 0.01, 0.5, 0.03, -0.02, 0.03, 0.2);
        let rod = Mat3::from_diagonal(&Vec3::new(0.1, 0.1, 0.0));
        let cases = [
            Inertia::from_com(3.2, c, general),
            Inertia::from_com(1.5, c, Mat3::zeros()),
            Inertia::from_com(0.8, c, rod),
            Inertia { mass: 0.0, h: Vec3::zeros(), i_o: general },
            Inertia::zero(),
            Inertia::from_com(2.0, c, Mat3::from_diagonal(&Vec3::new(1.0, 0.1, -0.3))),
        ];
        for inertia in cases {
            let (want, got) = (inertia.transform(&x), BodyFactors::new(&inertia).transform(&x));
            let scale = 1.0 + want.i_o.abs().max();
            assert!((got.i_o - want.i_o).abs().max() < 1e-14 * scale, "{inertia:?}");
            assert!((got.h - want.h).abs().max() < 1e-14 * scale && got.mass == want.mass, "{inertia:?}");
        }
    }
}
