//! The box-constrained quadratic program of control-limited DDP:
//! `min_x 1/2 x^T H x + g^T x` subject to `lower <= x <= upper`, by the projected Newton method of
//! Tassa, Mansard and Todorov, "Control-limited differential dynamic programming", ICRA 2014 (Algorithm 3):
//! at each iterate the *clamped* set holds the coordinates at a bound whose gradient pushes outwards; the
//! Newton step on the free coordinates `dx_f = -H_ff^-1 grad_f` is followed by a projected Armijo line search.
//! The Cholesky factor of `H_ff` at the solution is kept: DDP's feedback gain on the free controls is
//! `K_f = -H_ff^-1 Q_ux,f` (the clamped rows are zero).

use crate::linalg::{cholesky, solve_lower, solve_lower_transposed};
use crate::math::{DMat, Real};

/// Workspace and result of [`BoxQp::solve`] for `n` variables (allocated once).
#[derive(Clone, Debug)]
pub struct BoxQp {
    n: usize,
    /// The solution (`n`).
    pub x: Vec<Real>,
    grad: Vec<Real>,
    dx: Vec<Real>,
    trial: Vec<Real>,
    /// Free-coordinate indices at the solution: the first `nfree` entries.
    pub free: Vec<usize>,
    /// Number of free coordinates at the solution.
    pub nfree: usize,
    /// The Cholesky factor `L` of `H_ff` (`nfree x nfree`, column-major with stride `nfree`, lower triangle).
    pub chol: Vec<Real>,
    rhs: Vec<Real>,
}

const MAX_ITERATIONS: usize = 100;
const MIN_GRAD: Real = 1e-8;
const ARMIJO: Real = 0.1;
const STEP_DECREASE: Real = 0.6;
const MIN_STEP: Real = 1e-22;

impl BoxQp {
    /// A workspace for `n` variables.
    pub fn new(n: usize) -> Self {
        BoxQp {
            n,
            x: vec![0.0; n],
            grad: vec![0.0; n],
            dx: vec![0.0; n],
            trial: vec![0.0; n],
            free: vec![0; n],
            nfree: 0,
            chol: vec![0.0; n * n],
            rhs: vec![0.0; n],
        }
    }

    /// `1/2 x^T H x + g^T x`.
    fn value(h: &DMat, g: &[Real], x: &[Real]) -> Real {
        let n = x.len();
        let mut v = 0.0;
        for j in 0..n {
            let mut hx = 0.0;
            for i in 0..n {
                hx += h[(i, j)] * x[i];
            }
            v += x[j] * (0.5 * hx + g[j]);
        }
        v
    }

    /// Factors `H_ff` for the free set of `self.x` (given the gradient in `self.grad`); false when it is not
    /// positive definite.
    fn factor_free(&mut self, h: &DMat, lower: &[Real], upper: &[Real]) -> bool {
        let mut nf = 0;
        for i in 0..self.n {
            // clamped: at a bound with the gradient pushing outwards
            let clamped =
                (self.x[i] <= lower[i] && self.grad[i] > 0.0) || (self.x[i] >= upper[i] && self.grad[i] < 0.0);
            if !clamped {
                self.free[nf] = i;
                nf += 1;
            }
        }
        self.nfree = nf;
        for (c, &j) in self.free[..nf].iter().enumerate() {
            for (r, &i) in self.free[..nf].iter().enumerate() {
                self.chol[r + c * nf] = h[(i, j)];
            }
        }
        cholesky(&mut self.chol[..nf * nf], nf)
    }

    fn gradient(&mut self, h: &DMat, g: &[Real]) {
        for i in 0..self.n {
            let mut s = g[i];
            for j in 0..self.n {
                s += h[(i, j)] * self.x[j];
            }
            self.grad[i] = s;
        }
    }

    /// Solves the QP from the start `x0` (clamped into the box). `h` is `n x n` symmetric, `g`, `lower`,
    /// `upper`, `x0` have `n` entries (`lower <= upper`, infinite bounds allowed). Returns false when the
    /// free block of `H` is not positive definite (the caller regularises and retries). Allocation-free.
    pub fn solve(&mut self, h: &DMat, g: &[Real], lower: &[Real], upper: &[Real], x0: &[Real]) -> bool {
        let n = self.n;
        for i in 0..n {
            self.x[i] = x0[i].clamp(lower[i], upper[i]);
        }
        let mut value = Self::value(h, g, &self.x);
        for _ in 0..MAX_ITERATIONS {
            self.gradient(h, g);
            if !self.factor_free(h, lower, upper) {
                return false;
            }
            let nf = self.nfree;
            if nf == 0 {
                break;
            }
            // Newton step on the free set: dx_f = -H_ff^-1 grad_f, dx_c = 0
            let mut gnorm = 0.0;
            for (r, &i) in self.free[..nf].iter().enumerate() {
                self.rhs[r] = self.grad[i];
                gnorm += self.grad[i] * self.grad[i];
            }
            if gnorm.sqrt() < MIN_GRAD {
                break;
            }
            solve_lower(&self.chol[..nf * nf], nf, &mut self.rhs[..nf]);
            solve_lower_transposed(&self.chol[..nf * nf], nf, &mut self.rhs[..nf]);
            self.dx.fill(0.0);
            let mut sdotg = 0.0;
            for (r, &i) in self.free[..nf].iter().enumerate() {
                self.dx[i] = -self.rhs[r];
                sdotg += self.dx[i] * self.grad[i];
            }
            // projected Armijo search: accept when (f(proj(x + s dx)) - f(x)) / (s dx.g) > ARMIJO
            let mut step = 1.0;
            let mut accepted = false;
            while step >= MIN_STEP {
                for i in 0..n {
                    self.trial[i] = (self.x[i] + step * self.dx[i]).clamp(lower[i], upper[i]);
                }
                let v = Self::value(h, g, &self.trial);
                if (v - value) / (step * sdotg) > ARMIJO {
                    value = v;
                    accepted = true;
                    break;
                }
                step *= STEP_DECREASE;
            }
            if !accepted {
                break;
            }
            std::mem::swap(&mut self.x, &mut self.trial);
        }
        // the free set and factor at the final point
        self.gradient(h, g);
        self.factor_free(h, lower, upper)
    }
}
