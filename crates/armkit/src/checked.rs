//! Guarded iterative linear algebra: the one place where armkit calls nalgebra's SVD and eigensolvers.
//!
//! nalgebra's `SVD::new`, `SymmetricEigen::new` and `Schur::new` iterate until convergence with no bound,
//! and on a matrix with NaN, infinite or overflowing entries they never converge (issue 20: a Python call
//! that holds the GIL forever). Every decomposition here
//!
//! 1. refuses a matrix with a non-finite entry ([`Error::NonFinite`]),
//! 2. runs nalgebra's `try_new` with an iteration bound of [`MAX_ITERATIONS_PER_DIM`] sweeps per row
//!    (converged SVDs and eigensolvers need a few per row; the bound is only reached by degenerate input),
//!    and returns [`Error::Invalid`] when that bound is hit,
//! 3. checks that every output is finite ([`Error::Invalid`] otherwise: the input overflowed inside the
//!    solver).
//!
//! Empty matrices (a model with no joint) give empty results instead of nalgebra's panic.

use nalgebra::allocator::Allocator;
use nalgebra::{Complex, DefaultAllocator, Dim, DimDiff, DimMin, DimMinimum, DimSub, OMatrix, OVector, U1};

use crate::error::{Error, Result};
use crate::math::Real;

/// The iteration bound of every decomposition, per row of the matrix (at least 8 rows' worth).
pub const MAX_ITERATIONS_PER_DIM: usize = 100;

/// The convergence tolerance (machine epsilon, nalgebra's default).
const EPS: Real = Real::EPSILON;

fn iteration_bound(rows: usize, cols: usize) -> usize {
    MAX_ITERATIONS_PER_DIM * rows.max(cols).max(8)
}

/// [`Error::NonFinite`] at the first non-finite entry (column-major flat index) of `what`.
pub fn finite_matrix<R: Dim, C: Dim>(what: &str, m: &OMatrix<Real, R, C>) -> Result<()>
where
    DefaultAllocator: Allocator<R, C>,
{
    crate::error::check_finite(what, m.as_slice())
}

fn not_converged(what: &str, max_niter: usize) -> Error {
    Error::invalid(
        what,
        format!("the decomposition did not converge in {max_niter} iterations (entries too large or degenerate)"),
    )
}

fn finite_output(what: &str, x: &[Real]) -> Result<()> {
    if x.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Error::invalid(what, "the decomposition overflowed (entries too large)"))
    }
}

/// The singular value decomposition `m = U diag(s) V^T` (`m` is `r x c`, `k = min(r, c)`: `U` `r x k`,
/// `s` `k` in decreasing order, `V^T` `k x c`; `U`, `V^T` only when asked for). Errors: a non-finite
/// entry, no convergence within the iteration bound, a non-finite result.
pub fn svd<R, C>(
    what: &str,
    m: OMatrix<Real, R, C>,
    compute_u: bool,
    compute_v: bool,
) -> Result<nalgebra::SVD<Real, R, C>>
where
    R: DimMin<C>,
    C: Dim,
    DimMinimum<R, C>: DimSub<U1>,
    DefaultAllocator: Allocator<R, C>
        + Allocator<C>
        + Allocator<R>
        + Allocator<DimDiff<DimMinimum<R, C>, U1>>
        + Allocator<DimMinimum<R, C>, C>
        + Allocator<R, DimMinimum<R, C>>
        + Allocator<DimMinimum<R, C>>,
{
    finite_matrix(what, &m)?;
    let (rows, cols) = m.shape_generic();
    if rows.value() == 0 || cols.value() == 0 {
        let k = rows.min(cols);
        return Ok(nalgebra::SVD {
            u: compute_u.then(|| OMatrix::zeros_generic(rows, k)),
            v_t: compute_v.then(|| OMatrix::zeros_generic(k, cols)),
            singular_values: OVector::zeros_generic(k, U1),
        });
    }
    let max_niter = iteration_bound(rows.value(), cols.value());
    let out = nalgebra::SVD::try_new(m, compute_u, compute_v, EPS, max_niter)
        .ok_or_else(|| not_converged(what, max_niter))?;
    finite_output(what, out.singular_values.as_slice())?;
    if let Some(u) = &out.u {
        finite_output(what, u.as_slice())?;
    }
    if let Some(v_t) = &out.v_t {
        finite_output(what, v_t.as_slice())?;
    }
    Ok(out)
}

/// The eigendecomposition `m = Q diag(lambda) Q^T` of a symmetric `n x n` matrix (only its lower
/// triangle is read; eigenvalues unordered, `Q` orthonormal columns). Errors: as [`svd`].
pub fn symmetric_eigen<D>(what: &str, m: OMatrix<Real, D, D>) -> Result<nalgebra::SymmetricEigen<Real, D>>
where
    D: DimSub<U1>,
    DefaultAllocator: Allocator<D, D> + Allocator<DimDiff<D, U1>> + Allocator<D>,
{
    finite_matrix(what, &m)?;
    let n = m.shape_generic().0;
    if n.value() == 0 {
        return Ok(nalgebra::SymmetricEigen {
            eigenvectors: OMatrix::zeros_generic(n, n),
            eigenvalues: OVector::zeros_generic(n, U1),
        });
    }
    let max_niter = iteration_bound(n.value(), n.value());
    let out = nalgebra::SymmetricEigen::try_new(m, EPS, max_niter).ok_or_else(|| not_converged(what, max_niter))?;
    finite_output(what, out.eigenvalues.as_slice())?;
    finite_output(what, out.eigenvectors.as_slice())?;
    Ok(out)
}

/// The eigenvalues of a symmetric `n x n` matrix (unordered; only its lower triangle is read). Errors: as
/// [`svd`].
pub fn symmetric_eigenvalues<D>(what: &str, m: OMatrix<Real, D, D>) -> Result<OVector<Real, D>>
where
    D: DimSub<U1>,
    DefaultAllocator: Allocator<D, D> + Allocator<DimDiff<D, U1>> + Allocator<D>,
{
    Ok(symmetric_eigen(what, m)?.eigenvalues)
}

/// The (complex) eigenvalues of a general square `n x n` matrix, from its real Schur form `m = Q T Q^T`
/// (the 1x1 and 2x2 diagonal blocks of `T`). Errors: as [`svd`].
pub fn complex_eigenvalues<D>(what: &str, m: OMatrix<Real, D, D>) -> Result<OVector<Complex<Real>, D>>
where
    D: DimSub<U1>,
    DefaultAllocator: Allocator<D, D> + Allocator<D, DimDiff<D, U1>> + Allocator<DimDiff<D, U1>> + Allocator<D>,
{
    finite_matrix(what, &m)?;
    let n = m.shape_generic().0;
    if n.value() == 0 {
        return Ok(OVector::from_element_generic(n, U1, Complex::new(0.0, 0.0)));
    }
    let max_niter = iteration_bound(n.value(), n.value());
    let schur = nalgebra::Schur::try_new(m, EPS, max_niter).ok_or_else(|| not_converged(what, max_niter))?;
    let ev = schur.complex_eigenvalues();
    if ev.iter().all(|c| c.re.is_finite() && c.im.is_finite()) {
        Ok(ev)
    } else {
        Err(Error::invalid(what, "the decomposition overflowed (entries too large)"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{DMat, Mat3};

    #[test]
    fn nan_and_overflowing_matrices_return_errors_instead_of_looping() {
        let mut m = DMat::from_element(6, 3, 1.0);
        m[(2, 1)] = Real::NAN;
        assert!(matches!(svd("J", m.clone(), true, true), Err(Error::NonFinite { index: 8, .. })));
        m[(2, 1)] = Real::INFINITY;
        assert!(matches!(svd("J", m, false, false), Err(Error::NonFinite { .. })));
        let huge = DMat::from_fn(4, 4, |i, j| if (i + j) % 2 == 0 { 1e308 } else { -1e308 });
        // finite input: either a finite decomposition or an error, and in bounded time
        if let Ok(e) = complex_eigenvalues("A", huge.clone()) {
            assert!(e.iter().all(|c| c.re.is_finite()));
        }
        if let Ok(s) = svd("A", huge, true, true) {
            assert!(s.singular_values.iter().all(|x| x.is_finite()));
        }
    }

    #[test]
    fn empty_matrices_give_empty_results() {
        let s = svd("J", DMat::zeros(6, 0), true, true).unwrap();
        assert_eq!((s.singular_values.len(), s.u.unwrap().shape(), s.v_t.unwrap().shape()), (0, (6, 0), (0, 0)));
        assert_eq!(symmetric_eigen("M", DMat::zeros(0, 0)).unwrap().eigenvalues.len(), 0);
        assert_eq!(complex_eigenvalues("A", DMat::zeros(0, 0)).unwrap().len(), 0);
    }

    #[test]
    fn results_match_the_definitions() {
        // U diag(s) V^T reproduces m; the eigenvalues of a rotation by 0.3 rad about z are 1, e^(+-0.3 i)
        let m = DMat::from_fn(3, 5, |i, j| ((i * 5 + j) as Real).sin());
        let s = svd("m", m.clone(), true, true).unwrap();
        let back = s.u.as_ref().unwrap() * DMat::from_diagonal(&s.singular_values) * s.v_t.as_ref().unwrap();
        assert!((back - m).abs().max() < 1e-14);
        let (c, si) = (0.3_f64.cos(), 0.3_f64.sin());
        let r = Mat3::new(c, -si, 0.0, si, c, 0.0, 0.0, 0.0, 1.0);
        let mut ev: Vec<(Real, Real)> = complex_eigenvalues("R", r).unwrap().iter().map(|z| (z.re, z.im)).collect();
        ev.sort_by(|a, b| a.1.total_cmp(&b.1));
        let want = [(c, -si), (1.0, 0.0), (c, si)];
        for (g, w) in ev.iter().zip(want) {
            assert!((g.0 - w.0).abs() < 1e-14 && (g.1 - w.1).abs() < 1e-14, "{g:?} vs {w:?}");
        }
        let sym = DMat::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 2.0]);
        let mut l: Vec<Real> = symmetric_eigenvalues("S", sym).unwrap().iter().copied().collect();
        l.sort_by(Real::total_cmp);
        assert!((l[0] - 1.0).abs() < 1e-14 && (l[1] - 3.0).abs() < 1e-14);
    }
}
