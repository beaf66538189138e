//! Physically consistent parameters by the log-Cholesky parametrisation of each body's pseudo-inertia
//! (Rucker and Wensing, "Smooth parameterization of rigid-body inertia", IEEE RA-L 7(2), 2022):
//!
//! `J = U U^T`, `U = e^alpha [[e^d1, s12, s13, t1], [0, e^d2, s23, t2], [0, 0, e^d3, t3], [0, 0, 0, 1]]`,
//!
//! so every `theta = (alpha, d1, d2, d3, s12, s23, s13, t1, t2, t3)` gives a positive definite
//! `J = [[S, h], [h^T, m]]` (mass `m = e^(2 alpha) > 0`, first moment `h`, second moment `S`,
//! `I_o = tr(S) 1 - S`), and every physical body with `J > 0` has one `theta`. The constrained convex
//! problem (semidefinite constraints on `J`) becomes an unconstrained nonlinear least squares, solved here
//! by Levenberg-Marquardt with analytic derivatives. Chosen over an SDP solver crate (clarabel): the
//! problem is small (10 parameters per body), a few milliseconds in the core without a new dependency,
//! and the solution is interior (strictly physical), which is what a simulator or a controller needs.

use crate::math::{DMat, DVec, Mat4, Real};
use crate::spatial::Inertia;

/// The ten parameters (`m, h, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz`) of a pseudo-inertia `J` (linear).
fn params_of_pseudo(j: &Mat4) -> [Real; 10] {
    let s = j.fixed_view::<3, 3>(0, 0);
    let tr = s.trace();
    // I_o = tr(S) 1 - S
    let i = |a: usize, b: usize| if a == b { tr - s[(a, a)] } else { -s[(a, b)] };
    [j[(3, 3)], j[(0, 3)], j[(1, 3)], j[(2, 3)], i(0, 0), i(0, 1), i(1, 1), i(0, 2), i(1, 2), i(2, 2)]
}

/// `U(theta)` (see the module docs).
fn u_of(theta: &[Real]) -> Mat4 {
    let e = theta[0].exp();
    Mat4::new(
        theta[1].exp(),
        theta[4],
        theta[6],
        theta[7],
        0.0,
        theta[2].exp(),
        theta[5],
        theta[8],
        0.0,
        0.0,
        theta[3].exp(),
        theta[9],
        0.0,
        0.0,
        0.0,
        1.0,
    ) * e
}

/// The ten inertial parameters of `theta` and their Jacobian `d pi / d theta` (10 x 10, column-major
/// into `jac`).
pub fn params_of_theta(theta: &[Real], jac: &mut [Real]) -> [Real; 10] {
    let u = u_of(theta);
    let p = params_of_pseudo(&(u * u.transpose()));
    let e = theta[0].exp();
    for k in 0..10 {
        // dU/dtheta_k: U itself for alpha, e^alpha e^d on a diagonal entry, e^alpha on an off-diagonal one
        let mut du = Mat4::zeros();
        match k {
            0 => du = u,
            1..=3 => du[(k - 1, k - 1)] = e * theta[k].exp(),
            4 => du[(0, 1)] = e,
            5 => du[(1, 2)] = e,
            6 => du[(0, 2)] = e,
            _ => du[(k - 7, 3)] = e,
        }
        let dj = du * u.transpose() + u * du.transpose();
        jac[10 * k..10 * k + 10].copy_from_slice(&params_of_pseudo(&dj));
    }
    p
}

/// A `theta` of a body near `inertia`: the log-Cholesky factor of its pseudo-inertia, first made positive
/// definite (eigenvalues raised to at least `1e-6` of the largest, and a mass of at least `1e-6` kg).
pub fn theta_of(inertia: &Inertia) -> [Real; 10] {
    let mut j = inertia.pseudo_inertia();
    if j.iter().any(|v| !v.is_finite()) {
        j = Mat4::identity();
    }
    // a pseudo-inertia the bounded solver cannot decompose is replaced like a non-finite one
    let eig = crate::checked::symmetric_eigen("pseudo-inertia", j).unwrap_or_else(|_| nalgebra::SymmetricEigen {
        eigenvectors: Mat4::identity(),
        eigenvalues: nalgebra::Vector4::repeat(1.0),
    });
    let floor = (1e-6 * eig.eigenvalues.max()).max(1e-9);
    let vals = eig.eigenvalues.map(|v| v.max(floor));
    j = eig.eigenvectors * Mat4::from_diagonal(&vals) * eig.eigenvectors.transpose();
    j[(3, 3)] = j[(3, 3)].max(1e-6);
    // J = U U^T with U upper triangular: the reversed lower Cholesky factor of the reversed J
    let rev = |m: &Mat4| Mat4::from_fn(|a, b| m[(3 - a, 3 - b)]);
    let l = match rev(&j).cholesky() {
        Some(c) => c.l(),
        None => Mat4::identity(),
    };
    let u = rev(&l);
    let alpha = u[(3, 3)].ln();
    let e = u[(3, 3)];
    [
        alpha,
        (u[(0, 0)] / e).ln(),
        (u[(1, 1)] / e).ln(),
        (u[(2, 2)] / e).ln(),
        u[(0, 1)] / e,
        u[(1, 2)] / e,
        u[(0, 2)] / e,
        u[(0, 3)] / e,
        u[(1, 3)] / e,
        u[(2, 3)] / e,
    ]
}

/// The problem `min_p |C p - z|^2 + |N (p - p0)|^2` over parameters `p = [pi (10 nb); phi (nf)]`, with each
/// body's `pi` physically consistent (log-Cholesky) and `phi` (friction, armature) free.
pub struct ConsistentProblem<'a> {
    /// Number of bodies.
    pub bodies: usize,
    /// The data term's matrix `C` (`r x np`).
    pub c: &'a DMat,
    /// Its target `z` (`r`).
    pub z: &'a [Real],
    /// The regularisation `N` (`s x np`).
    pub n: &'a DMat,
    /// The prior `p0` (`np`; its inertial part is used as the starting point).
    pub p0: &'a [Real],
}

/// The solution of [`solve`]: the parameters and the number of iterations.
#[derive(Clone, Debug)]
pub struct ConsistentSolution {
    /// The parameters `p`, each body physical.
    pub p: Vec<Real>,
    /// Levenberg-Marquardt iterations taken.
    pub iterations: usize,
    /// The final cost `|C p - z|^2 + |N (p - p0)|^2`.
    pub cost: Real,
}

/// Solves a [`ConsistentProblem`] by Levenberg-Marquardt on `x = [theta (10 nb); phi]` from the prior,
/// at most `max_iterations` steps (a step is kept only when it lowers the cost; the damping `mu` is divided
/// by 3 on success and multiplied by 4 on failure; stops when the relative decrease is below 1e-12 or
/// `mu` exceeds 1e12).
pub fn solve(prob: &ConsistentProblem<'_>, max_iterations: usize) -> ConsistentSolution {
    let nb = prob.bodies;
    let np = prob.c.ncols();
    let ni = 10 * nb;
    let mut x = vec![0.0; np];
    for b in 0..nb {
        let inertia = crate::algo::regressor::parameters_to_inertia(&prob.p0[10 * b..10 * b + 10]);
        x[10 * b..10 * b + 10].copy_from_slice(&theta_of(&inertia));
    }
    x[ni..].copy_from_slice(&prob.p0[ni..]);
    let mut dp = DMat::zeros(np, np);
    let mut jac10 = [0.0; 100];
    let eval = |x: &[Real], dp: Option<&mut DMat>, jac10: &mut [Real; 100]| -> Vec<Real> {
        let mut p = x.to_vec();
        let mut dp = dp;
        for b in 0..nb {
            let pb = params_of_theta(&x[10 * b..10 * b + 10], jac10);
            p[10 * b..10 * b + 10].copy_from_slice(&pb);
            if let Some(d) = dp.as_deref_mut() {
                for c in 0..10 {
                    for r in 0..10 {
                        d[(10 * b + r, 10 * b + c)] = jac10[10 * c + r];
                    }
                }
            }
        }
        if let Some(d) = dp {
            for k in ni..np {
                d[(k, k)] = 1.0;
            }
        }
        p
    };
    let residual = |p: &[Real]| -> DVec {
        let pv = DVec::from_column_slice(p);
        let p0 = DVec::from_column_slice(prob.p0);
        let rd = prob.c * &pv - DVec::from_column_slice(prob.z);
        let rr = prob.n * (pv - p0);
        let mut r = DVec::zeros(rd.len() + rr.len());
        r.rows_mut(0, rd.len()).copy_from(&rd);
        r.rows_mut(rd.len(), rr.len()).copy_from(&rr);
        r
    };
    let mut stacked = DMat::zeros(prob.c.nrows() + prob.n.nrows(), np);
    stacked.rows_mut(0, prob.c.nrows()).copy_from(prob.c);
    stacked.rows_mut(prob.c.nrows(), prob.n.nrows()).copy_from(prob.n);
    let mut r = residual(&eval(&x, Some(&mut dp), &mut jac10));
    let mut cost = r.norm_squared();
    let mut mu = 1e-3;
    let mut iterations = 0;
    let mut j = DMat::zeros(stacked.nrows(), np);
    j.columns_mut(ni, np - ni).copy_from(&stacked.columns(ni, np - ni));
    while iterations < max_iterations {
        iterations += 1;
        // J = [C; N] dp/dx, dp/dx block diagonal (10 x 10 per body, identity for phi);
        // (J^T J + mu diag(J^T J)) dx = -J^T r
        for b in 0..nb {
            let (s, blk) = (stacked.columns(10 * b, 10), dp.view((10 * b, 10 * b), (10, 10)));
            j.columns_mut(10 * b, 10).gemm(1.0, &s, &blk, 0.0);
        }
        let jtj = j.transpose() * &j;
        let g = j.transpose() * &r;
        let mut improved = false;
        while mu < 1e12 {
            let mut a = jtj.clone();
            for k in 0..np {
                a[(k, k)] += mu * jtj[(k, k)].max(1e-12);
            }
            let Some(ch) = a.cholesky() else {
                mu *= 4.0;
                continue;
            };
            let dx = ch.solve(&(-&g));
            let xn: Vec<Real> = x.iter().zip(dx.iter()).map(|(a, b)| a + b).collect();
            let pn = eval(&xn, None, &mut jac10);
            let rn = residual(&pn);
            let cn = rn.norm_squared();
            if cn.is_finite() && cn < cost {
                let decrease = (cost - cn) / cost.max(Real::MIN_POSITIVE);
                x = xn;
                r = rn;
                cost = cn;
                mu = (mu / 3.0).max(1e-12);
                improved = decrease > 1e-12;
                break;
            }
            mu *= 4.0;
        }
        if !improved {
            break;
        }
        eval(&x, Some(&mut dp), &mut jac10);
    }
    ConsistentSolution { p: eval(&x, None, &mut jac10), iterations, cost }
}
