//! Algebraic Riccati equations, the design equations of the linear-quadratic regulator.
//!
//! - [`solve_care`]: the continuous equation `A^T P + P A - P B R^-1 B^T P + Q = 0` by the matrix sign
//!   function of the Hamiltonian with determinant scaling (Roberts 1971; Byers, "Solving the algebraic
//!   Riccati equation with the matrix sign function", Linear Algebra Appl. 85, 1987), refined by
//!   Newton-Kleinman steps (Kleinman, IEEE TAC 13, 1968) whose Lyapunov equations are solved exactly;
//! - [`solve_dare`]: the discrete equation `P = A^T P A - A^T P B (R + B^T P B)^-1 B^T P A + Q` by the
//!   structure-preserving doubling algorithm (Chu, Fan and Lin, "A structure-preserving doubling
//!   algorithm for continuous-time algebraic Riccati equations", Linear Algebra Appl. 396, 2005; the
//!   discrete form of their section 2).
//!
//! Both return the stabilising solution (symmetric positive semidefinite), or an error when the data
//! have none (e.g. `(A, B)` not stabilisable or `R` not positive definite).

use crate::math::{DMat, Real};
use crate::{Error, Result};

/// The iteration limit of the sign function and of the doubling algorithm (both converge
/// quadratically: tens of iterations even for poorly conditioned data).
pub const MAX_ITERATIONS: usize = 100;

/// The size of the state above which the Newton-Kleinman refinement of [`solve_care`] (a dense
/// `n^2 x n^2` Lyapunov system) is skipped.
const NEWTON_MAX_N: usize = 24;

fn check(a: &DMat, b: &DMat, q: &DMat, r: &DMat) -> Result<()> {
    let n = a.nrows();
    let m = b.ncols();
    if a.ncols() != n || b.nrows() != n || q.shape() != (n, n) || r.shape() != (m, m) {
        return Err(Error::invalid(
            "riccati",
            format!(
                "shapes: A {:?}, B {:?}, Q {:?}, R {:?} (expected (n, n), (n, m), (n, n), (m, m))",
                a.shape(),
                b.shape(),
                q.shape(),
                r.shape()
            ),
        ));
    }
    for (name, x) in [("A", a), ("B", b), ("Q", q), ("R", r)] {
        if x.iter().any(|v| !v.is_finite()) {
            return Err(Error::invalid("riccati", format!("{name} has non-finite entries")));
        }
    }
    let sym = |x: &DMat| (x - x.transpose()).amax() <= 1e-10 * (1.0 + x.amax());
    if !sym(q) || !sym(r) {
        return Err(Error::invalid("riccati", "Q and R must be symmetric"));
    }
    if r.clone().cholesky().is_none() {
        return Err(Error::invalid("riccati", "R must be positive definite"));
    }
    Ok(())
}

/// The stabilising solution `P` (`n x n`) of the continuous algebraic Riccati equation
///
/// `A^T P + P A - P B R^-1 B^T P + Q = 0`,
///
/// with `A` `n x n`, `B` `n x m`, `Q` `n x n` symmetric positive semidefinite, `R` `m x m` symmetric
/// positive definite; `A - B R^-1 B^T P` is then Hurwitz and `K = R^-1 B^T P` is the LQR gain of
/// `x_dot = A x + B u`, cost `int x^T Q x + u^T R u dt`.
///
/// The Hamiltonian `Z = [[A, -G], [-Q, -A^T]]`, `G = B R^-1 B^T`, is iterated to its sign by
/// `Z <- (Z / c + c Z^-1) / 2`, `c = |det Z|^(1/2n)`; `P` solves `[W12; W22 + I] P = -[W11 + I; W21]` in
/// the least-squares sense (`W = sign Z`), then (for `n <= 24`) Newton-Kleinman steps
/// `(A - G P)^T X + X (A - G P) = -(Q + P G P)` polish it to round-off. Errors: bad shapes or values,
/// `R` not positive definite, or no stabilising solution (eigenvalues of `Z` on the imaginary axis,
/// e.g. `(A, B)` not stabilisable) as `Error::Invalid`.
pub fn solve_care(a: &DMat, b: &DMat, q: &DMat, r: &DMat) -> Result<DMat> {
    check(a, b, q, r)?;
    let n = a.nrows();
    let r_inv =
        r.clone().cholesky().map(|c| c.inverse()).ok_or_else(|| Error::invalid("R", "not positive definite"))?;
    let g = b * &r_inv * b.transpose();
    let mut z = DMat::zeros(2 * n, 2 * n);
    z.view_mut((0, 0), (n, n)).copy_from(a);
    z.view_mut((0, n), (n, n)).copy_from(&(-&g));
    z.view_mut((n, 0), (n, n)).copy_from(&(-q));
    z.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    let no_solution = || {
        Error::invalid("riccati", "no stabilising solution (the Hamiltonian has eigenvalues on the imaginary axis: is (A, B) stabilisable and (A, Q) detectable?)")
    };
    let mut converged = false;
    for _ in 0..MAX_ITERATIONS {
        let lu = z.clone().lu();
        let det = lu.determinant();
        let Some(z_inv) = lu.try_inverse() else { return Err(no_solution()) };
        // c = |det Z|^(1/2n), the determinant scaling
        let c = if det.is_finite() && det != 0.0 { det.abs().powf(1.0 / (2 * n) as Real) } else { 1.0 };
        let next = (&z / c + &z_inv * c) * 0.5;
        let change = (&next - &z).lp_norm(1);
        let size = next.lp_norm(1);
        z = next;
        if !change.is_finite() {
            return Err(no_solution());
        }
        if change <= 1e-13 * size {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(no_solution());
    }
    // [W12; W22 + I] P = -[W11 + I; W21]
    let mut lhs = DMat::zeros(2 * n, n);
    let mut rhs = DMat::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n)).copy_from(&z.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n)).copy_from(&(z.view((n, n), (n, n)) + DMat::identity(n, n)));
    rhs.view_mut((0, 0), (n, n)).copy_from(&(-(z.view((0, 0), (n, n)) + DMat::identity(n, n))));
    rhs.view_mut((n, 0), (n, n)).copy_from(&(-z.view((n, 0), (n, n))));
    let qr = lhs.qr();
    let mut p = qr.q().tr_mul(&rhs);
    if !qr.r().solve_upper_triangular_mut(&mut p) {
        return Err(no_solution());
    }
    let mut p = (&p + p.transpose()) * 0.5;
    if n <= NEWTON_MAX_N {
        for _ in 0..2 {
            // Newton-Kleinman: (A - G P)^T X + X (A - G P) = -(Q + P G P)
            let acl = a - &g * &p;
            let rhs = -(q + &p * &g * &p);
            let Some(x) = solve_lyapunov(&acl, &rhs) else { break };
            p = (&x + x.transpose()) * 0.5;
        }
    }
    if p.iter().any(|v| !v.is_finite()) {
        return Err(no_solution());
    }
    Ok(p)
}

/// Solves the Lyapunov equation `A^T X + X A = C` (`n x n`) through its Kronecker form
/// `(I (x) A^T + A^T (x) I) vec X = vec C` (dense LU, `O(n^6)`; for small `n`). `None` when singular.
pub fn solve_lyapunov(a: &DMat, c: &DMat) -> Option<DMat> {
    let n = a.nrows();
    let mut k = DMat::zeros(n * n, n * n);
    // column-major vec: X[(i, j)] is entry i + n j; (A^T X)_{ij} = sum_l A_{li} X_{lj}, (X A)_{ij} = sum_l X_{il} A_{lj}
    for j in 0..n {
        for i in 0..n {
            let row = i + n * j;
            for l in 0..n {
                k[(row, l + n * j)] += a[(l, i)];
                k[(row, i + n * l)] += a[(l, j)];
            }
        }
    }
    let vc = DMat::from_column_slice(n * n, 1, c.as_slice());
    let x = k.lu().solve(&vc)?;
    Some(DMat::from_column_slice(n, n, x.as_slice()))
}

/// The stabilising solution `P` (`n x n`) of the discrete algebraic Riccati equation
///
/// `P = A^T P A - A^T P B (R + B^T P B)^-1 B^T P A + Q`,
///
/// shapes as in [`solve_care`]; `K = (R + B^T P B)^-1 B^T P A` is the LQR gain of `x+ = A x + B u`,
/// cost `sum x^T Q x + u^T R u`, and `A - B K` has its eigenvalues inside the unit circle.
///
/// The doubling iteration from `A_0 = A`, `G_0 = B R^-1 B^T`, `H_0 = Q`:
/// `W = (I + G_k H_k)^-1`, `A_{k+1} = A_k W A_k`, `G_{k+1} = G_k + A_k W G_k A_k^T`,
/// `H_{k+1} = H_k + A_k^T H_k W A_k`, `H_k -> P` quadratically. Errors as in [`solve_care`].
pub fn solve_dare(a: &DMat, b: &DMat, q: &DMat, r: &DMat) -> Result<DMat> {
    check(a, b, q, r)?;
    let n = a.nrows();
    let r_inv =
        r.clone().cholesky().map(|c| c.inverse()).ok_or_else(|| Error::invalid("R", "not positive definite"))?;
    let no_solution =
        || Error::invalid("riccati", "no stabilising solution (is (A, B) stabilisable and (A, Q) detectable?)");
    let (mut ak, mut gk, mut hk) = (a.clone(), b * &r_inv * b.transpose(), q.clone());
    let eye = DMat::identity(n, n);
    for _ in 0..MAX_ITERATIONS {
        let Some(w) = (&eye + &gk * &hk).try_inverse() else { return Err(no_solution()) };
        let wa = &w * &ak;
        let h_next = &hk + ak.transpose() * &hk * &wa;
        let g_next = &gk + &ak * &w * &gk * ak.transpose();
        ak = &ak * &wa;
        let change = (&h_next - &hk).lp_norm(1);
        let size = h_next.lp_norm(1);
        hk = h_next;
        gk = g_next;
        if !change.is_finite() {
            return Err(no_solution());
        }
        if change <= 1e-14 * size {
            return Ok((&hk + hk.transpose()) * 0.5);
        }
    }
    Err(no_solution())
}

/// The continuous LQR gain `K = R^-1 B^T P` (`m x n`) with `P` = [`solve_care`]`(A, B, Q, R)`.
pub fn lqr_gain(a: &DMat, b: &DMat, q: &DMat, r: &DMat) -> Result<(DMat, DMat)> {
    let p = solve_care(a, b, q, r)?;
    let k = r.clone().cholesky().ok_or_else(|| Error::invalid("R", "not positive definite"))?.solve(&b.tr_mul(&p));
    Ok((k, p))
}

/// The discrete LQR gain `K = (R + B^T P B)^-1 B^T P A` (`m x n`) with `P` = [`solve_dare`]`(A, B, Q, R)`.
pub fn dlqr_gain(a: &DMat, b: &DMat, q: &DMat, r: &DMat) -> Result<(DMat, DMat)> {
    let p = solve_dare(a, b, q, r)?;
    let s = r + b.tr_mul(&p) * b;
    let k = s
        .cholesky()
        .ok_or_else(|| Error::invalid("riccati", "R + B^T P B is not positive definite"))?
        .solve(&(b.tr_mul(&p) * a));
    Ok((k, p))
}
