//! Dense linear algebra on column-major slices, allocation-free: the Cholesky factorisation
//! `A = L L^T` of a symmetric positive-definite `n x n` matrix and the two triangular solves. Used by
//! the mass-matrix inverse ([`crate::algo::inverse_mass_matrix`]), the Cholesky path of forward dynamics,
//! the task-space inertia of [`crate::algo::task_space`] and the task-space controllers
//! ([`crate::control::task`]).
//!
//! Storage: entry `(i, j)` of an `n x n` matrix is `a[i + j n]` (nalgebra's `DMat::as_slice` order).
//! Only the lower triangle is read or written; the strict upper triangle is left as it was.

use crate::math::{DMat, Real};

/// Cholesky `A = L L^T` in place of the lower triangle of the column-major `n x n` slice `a`:
/// `L_jj = sqrt(A_jj - sum_{k<j} L_jk^2)`, `L_ij = (A_ij - sum_{k<j} L_ik L_jk) / L_jj` (`i > j`).
/// Returns false when a pivot is not positive (or NaN): `A` is not positive definite.
#[inline(always)]
pub fn cholesky(a: &mut [Real], n: usize) -> bool {
    debug_assert!(a.len() >= n * n);
    for j in 0..n {
        // L_jj = sqrt(A_jj - sum_k L_jk^2)
        let mut d = a[j + j * n];
        for k in 0..j {
            d -= a[j + k * n] * a[j + k * n];
        }
        if d.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return false;
        }
        let ljj = d.sqrt();
        a[j + j * n] = ljj;
        // column j below the diagonal: A_ij -= L_ik L_jk for k < j (column updates), then / L_jj
        for k in 0..j {
            let ljk = a[j + k * n];
            let (head, tail) = a.split_at_mut(j * n);
            let src = &head[k * n + j + 1..(k + 1) * n];
            for (dst, s) in tail[j + 1..n].iter_mut().zip(src) {
                *dst -= s * ljk;
            }
        }
        for v in &mut a[j * n + j + 1..(j + 1) * n] {
            *v /= ljj;
        }
    }
    true
}

/// Solves `L y = b` in place (`b` becomes `y`): `y_j = (b_j - sum_{k<j} L_jk y_k) / L_jj`, `L` the lower
/// triangle of the column-major `n x n` slice `l`.
#[inline(always)]
pub fn solve_lower(l: &[Real], n: usize, b: &mut [Real]) {
    for j in 0..n {
        let yj = b[j] / l[j + j * n];
        b[j] = yj;
        for (bi, lij) in b[j + 1..n].iter_mut().zip(&l[j * n + j + 1..(j + 1) * n]) {
            *bi -= lij * yj;
        }
    }
}

/// Solves `L^T x = y` in place (`y` becomes `x`): `x_i = (y_i - sum_{k>i} L_ki x_k) / L_ii`, `L` the lower
/// triangle of the column-major `n x n` slice `l`.
#[inline(always)]
pub fn solve_lower_transposed(l: &[Real], n: usize, y: &mut [Real]) {
    for i in (0..n).rev() {
        let mut s = y[i];
        for (lki, xk) in l[i * n + i + 1..(i + 1) * n].iter().zip(&y[i + 1..n]) {
            s -= lki * xk;
        }
        y[i] = s / l[i + i * n];
    }
}

/// [`cholesky`] of a square `DMat` in place. False when it is not positive definite.
#[inline]
pub fn cholesky_mat(a: &mut DMat) -> bool {
    let n = a.nrows();
    debug_assert_eq!(n, a.ncols());
    cholesky(a.as_mut_slice(), n)
}

/// Solves `L L^T x = b` in place with the factor of [`cholesky_mat`] (`b` becomes `x`, `n` entries).
#[inline]
pub fn cholesky_solve(l: &DMat, b: &mut [Real]) {
    let n = l.nrows();
    solve_lower(l.as_slice(), n, b);
    solve_lower_transposed(l.as_slice(), n, b);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `L L^T` reproduces `A`, and the solve gives `A x = b`, on a random SPD matrix.
    #[test]
    fn factor_and_solve_reproduce_the_matrix() {
        let n = 7;
        let m = DMat::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 11) as Real / 11.0 - 0.4);
        let a = &m * m.transpose() + DMat::identity(n, n);
        let mut l = a.clone();
        assert!(cholesky_mat(&mut l));
        let lower = DMat::from_fn(n, n, |i, j| if i >= j { l[(i, j)] } else { 0.0 });
        assert!((&lower * lower.transpose() - &a).amax() < 1e-14);
        let b: Vec<Real> = (0..n).map(|k| k as Real - 2.5).collect();
        let mut x = b.clone();
        cholesky_solve(&l, &mut x);
        let ax = &a * crate::math::DVec::from_column_slice(&x);
        for k in 0..n {
            assert!((ax[k] - b[k]).abs() < 1e-13);
        }
        let mut not_pd = -a;
        assert!(!cholesky_mat(&mut not_pd));
    }
}
