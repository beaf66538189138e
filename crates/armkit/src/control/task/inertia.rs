//! The task inertia `Lambda = (J_s H^-1 J_s^T)^-1` and the dynamically consistent inverse
//! `J-bar = H^-1 J_s^T Lambda` (Khatib 1987), from one Cholesky factorisation `H = L L^T`
//! ([`crate::linalg`]): `Y = L^-1 J_s^T`, `A = Y^T Y`, `Lambda = A^-1` (damped near singularities, see
//! [`Damping`]), `J-bar = L^-T (Y Lambda)`; and the damped pseudo-inverse `J^+ = J^T (J J^T)^-1`.

use crate::algo::crba::mass_matrix_after_placements;
use crate::control::task::TaskCore;
use crate::data::Data;
use crate::linalg::{cholesky, solve_lower, solve_lower_transposed};
use crate::math::{DMat, Mat6, Real};

/// How the task inertia is damped near a singularity: with `A = J H^-1 J^T = V diag(s) V^T` (or
/// `A = J J^T` for a pseudo-inverse) and `s_min` its smallest eigenvalue, `d^2 = d_max^2 (1 - (s_min /
/// threshold)^2)` when `s_min < threshold` (else 0), and `A^-1` is replaced by `V diag(s / (s^2 + d^2)) V^T`
/// (continuous at the threshold, bounded at the singularity).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Damping {
    /// `d_max` (units of `A`'s eigenvalues).
    pub max: Real,
    /// `threshold` on `s_min`.
    pub threshold: Real,
}

impl Default for Damping {
    fn default() -> Self {
        Damping { max: 1e-2, threshold: 1e-2 }
    }
}

/// A symmetric positive semi-definite `m x m` block (top-left of `a`) inverted with the adaptive damping
/// of [`Damping`]: returns `(A^-1 padded with zeros, d, s_min)`. A fast path (Cholesky) skips the
/// eigen-decomposition when `trace(A^-1) < 1 / threshold`, which guarantees `s_min > threshold` (`s_min` is
/// then reported as its lower bound `1 / trace(A^-1)`).
pub fn damped_inverse(a: &Mat6, m: usize, damping: &Damping) -> (Mat6, Real, Real) {
    // pad the unselected block with a large multiple of the identity (it decouples and is discarded)
    let pad = 1e3 * damping.threshold.max(1.0);
    let mut full = Mat6::identity() * pad;
    full.view_mut((0, 0), (m, m)).copy_from(&a.view((0, 0), (m, m)));
    let mut out = Mat6::zeros();
    if let Some(ch) = full.cholesky() {
        let inv = ch.inverse();
        let tr: Real = (0..m).map(|k| inv[(k, k)]).sum();
        if tr * damping.threshold < 1.0 && tr.is_finite() {
            out.view_mut((0, 0), (m, m)).copy_from(&inv.view((0, 0), (m, m)));
            return (out, 0.0, if tr > 0.0 { 1.0 / tr } else { Real::INFINITY });
        }
    }
    // A^-1 ~ V diag(s / (s^2 + d^2)) V^T
    let eig = full.symmetric_eigen();
    let s_min = (0..6).map(|k| eig.eigenvalues[k]).fold(Real::INFINITY, Real::min).max(0.0);
    let d2 = if s_min < damping.threshold {
        let r = s_min / damping.threshold;
        damping.max * damping.max * (1.0 - r * r)
    } else {
        0.0
    };
    let mut inv = Mat6::zeros();
    for k in 0..6 {
        let s = eig.eigenvalues[k].max(0.0);
        let f = if s * s + d2 > 0.0 { s / (s * s + d2) } else { 0.0 };
        let v = eig.eigenvectors.column(k);
        inv += v * v.transpose() * f;
    }
    out.view_mut((0, 0), (m, m)).copy_from(&inv.view((0, 0), (m, m)));
    (out, d2.sqrt(), s_min)
}

impl TaskCore {
    /// `Lambda = (J_s H^-1 J_s^T)^-1` (damped, see [`Damping`]) and `J-bar = H^-1 J_s^T Lambda`, after the
    /// kinematics (needs the placements of `q`). Returns false (and fills NaN) for a singular `H`.
    pub(super) fn task_inertia(&mut self) -> bool {
        mass_matrix_after_placements(&self.model, &mut self.data);
        // the common arm sizes get a copy of the kernel with `nq` a constant (unrolled, no bounds checks)
        match self.model.nq {
            6 => self.task_inertia_kernel(6),
            7 => self.task_inertia_kernel(7),
            nq => self.task_inertia_kernel(nq),
        }
    }

    /// [`TaskCore::task_inertia`] after the mass matrix, for `nq` coordinates (inlined so that a constant
    /// `nq` specialises it).
    #[inline(always)]
    fn task_inertia_kernel(&mut self, nq: usize) -> bool {
        let data = &mut self.data;
        let st = &mut self.st;
        // H = L L^T (lower triangle of `l`, column-major slices: (i, j) at i + j nq)
        Data::ensure_square(&mut data.scratch_qq, nq);
        let l = data.scratch_qq.as_mut_slice();
        l.copy_from_slice(data.mass_matrix.as_slice());
        if !cholesky(l, nq) {
            st.lambda.fill(Real::NAN);
            st.jbar.fill(Real::NAN);
            return false;
        }
        let l = &*l;
        // Y = L^-1 J_s^T (column c of Y in scratch_q6's column c), A = Y^T Y
        let m = st.m;
        let y = data.scratch_q6.as_mut_slice();
        for c in 0..m {
            let col = &mut y[c * nq..(c + 1) * nq];
            let jr = st.rows[c];
            for (k, v) in col.iter_mut().enumerate() {
                *v = st.jac[(jr, k)];
            }
            solve_lower(l, nq, col);
        }
        let mut a = Mat6::zeros();
        for r in 0..m {
            let yr = &y[r * nq..(r + 1) * nq];
            for c in 0..=r {
                let yc = &y[c * nq..(c + 1) * nq];
                let v: Real = yr.iter().zip(yc).map(|(p, q)| p * q).sum();
                a[(r, c)] = v;
                a[(c, r)] = v;
            }
        }
        let (lambda, d, s) = damped_inverse(&a, m, &self.cfg.damping);
        st.a = a;
        st.lambda = lambda;
        st.damping_applied = d;
        st.sigma_min = s;
        // J-bar = L^-T (Y Lambda)
        let jbar = st.jbar.as_mut_slice();
        jbar.fill(0.0);
        for c in 0..m {
            let col = &mut jbar[c * nq..(c + 1) * nq];
            for r in 0..m {
                let w = lambda[(r, c)];
                for (o, v) in col.iter_mut().zip(&y[r * nq..(r + 1) * nq]) {
                    *o += v * w;
                }
            }
            solve_lower_transposed(l, nq, col);
        }
        true
    }

    /// The mass matrix `H` of the last task-inertia evaluation (armature included), `nq x nq`.
    pub fn mass_matrix(&self) -> &DMat {
        &self.data.mass_matrix
    }

    /// The damped `(J_s J_s^T)^-1` (top-left `m x m`, see [`Damping`]); records the damping applied and
    /// `sigma_min` in the state.
    pub fn damped_jjt_inverse(&mut self) -> Mat6 {
        let st = &self.st;
        let nq = self.model.nq;
        let mut jjt = Mat6::zeros();
        for i in 0..st.m {
            for k in 0..st.m {
                jjt[(i, k)] = (0..nq).map(|j| st.jac[(st.rows[i], j)] * st.jac[(st.rows[k], j)]).sum();
            }
        }
        let (inv, d, s_min) = damped_inverse(&jjt, st.m, &self.cfg.damping);
        self.st.damping_applied = d;
        self.st.sigma_min = s_min;
        inv
    }
}
