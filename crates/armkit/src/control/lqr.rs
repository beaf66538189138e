//! The linear-quadratic regulator about a joint-space equilibrium (issue 18): `u = u_eq - K (x - x_ref)`.
//!
//! The robot's dynamics `x_dot = f(x) + g(x) u`, `x = [q; qd]`, are linearised exactly (the analytical
//! derivatives of [`crate::algo::forward_dynamics_derivatives`], through [`crate::control::state_space`])
//! about the equilibrium `(q_ref, 0, u_eq = g(q_ref))`; `K` solves the continuous Riccati equation
//! ([`crate::optimize::solve_care`]), or with a sampling period `dt` the discrete one
//! ([`crate::optimize::solve_dare`]) of the zero-order-hold discretisation
//! `A_d = exp(A dt)`, `B_d = int_0^dt exp(A s) ds B` (from `exp([[A, B], [0, 0]] dt)`).

use std::sync::Arc;

use crate::algo;
use crate::control::{state_space, ControlInput, Controller, Diagnostics};
use crate::math::{DMat, Real};
use crate::optimize::{dlqr_gain, lqr_gain};
use crate::{Data, Error, Model, Result};

/// LQR about the equilibrium `(q_ref, 0)`: `u = g(q_ref) - K [q - q_ref; qd]` (N m).
#[derive(Clone, Debug)]
pub struct Lqr {
    model: Arc<Model>,
    q_ref: Vec<Real>,
    u_eq: Vec<Real>,
    k: DMat,
    p: DMat,
    a: DMat,
    b: DMat,
    dt: Option<Real>,
    poles: Vec<(Real, Real)>,
    error: Vec<Real>,
}

/// The zero-order-hold discretisation `(A_d, B_d)` of `(A, B)` over `dt`: the blocks of
/// `exp([[A, B], [0, 0]] dt) = [[A_d, B_d], [0, I]]`.
///
/// Errors: `Error::Invalid` ("dt") when `||[A B]||_inf dt` (the largest absolute row sum times `dt`) is above
/// 700 or not finite: `exp` of such a matrix overflows `f64` (and with an infinite norm its scaling and
/// squaring would never end).
pub fn zero_order_hold(a: &DMat, b: &DMat, dt: Real) -> Result<(DMat, DMat)> {
    let (n, m) = b.shape();
    let row_sum = |i: usize| a.row(i).iter().chain(b.row(i).iter()).map(|x| x.abs()).sum::<Real>();
    let norm = (0..n).map(row_sum).fold(0.0, Real::max) * dt;
    if !(norm.is_finite() && norm <= 700.0) {
        return Err(Error::invalid(
            "dt",
            format!("{dt} s is too long for a zero-order hold of these dynamics (||[A B]|| dt = {norm:e} > 700)"),
        ));
    }
    let mut z = DMat::zeros(n + m, n + m);
    z.view_mut((0, 0), (n, n)).copy_from(&(a * dt));
    z.view_mut((0, n), (n, m)).copy_from(&(b * dt));
    let e = z.exp();
    Ok((e.view((0, 0), (n, n)).into_owned(), e.view((0, n), (n, m)).into_owned()))
}

impl Lqr {
    /// The LQR of `model` about `q_ref` (`nq`) with state weight `q_weight` (`2nq x 2nq`, symmetric
    /// positive semidefinite, on `x - x_ref = [q - q_ref; qd]`) and control weight `r_weight` (`nq x nq`,
    /// symmetric positive definite, on `u - u_eq`); continuous when `dt` is `None`, else the discrete
    /// design for a controller sampled every `dt` seconds (zero-order hold).
    ///
    /// Errors: `Error::Shape` / `NonFinite` for bad inputs, `Error::Invalid` for weights that are not
    /// symmetric / definite, a bad `dt`, or no stabilising solution.
    pub fn new(
        model: Arc<Model>,
        q_ref: Vec<Real>,
        q_weight: &DMat,
        r_weight: &DMat,
        dt: Option<Real>,
    ) -> Result<Self> {
        let nq = model.nq;
        crate::error::check_vector("reference", &q_ref, nq)?;
        if q_weight.shape() != (2 * nq, 2 * nq) {
            return Err(Error::invalid("Q", format!("expected shape ({0}, {0}), got {1:?}", 2 * nq, q_weight.shape())));
        }
        if r_weight.shape() != (nq, nq) {
            return Err(Error::invalid("R", format!("expected shape ({nq}, {nq}), got {:?}", r_weight.shape())));
        }
        if let Some(dt) = dt {
            if !(dt.is_finite() && dt > 0.0) {
                return Err(Error::invalid("dt", "must be finite and > 0"));
            }
        }
        let mut data = Data::new(&model);
        let u_eq = algo::gravity_torques(&model, &mut data, &q_ref).as_slice().to_vec();
        let (a, b) = state_space(&model, &q_ref, &vec![0.0; nq], &u_eq)?;
        let (k, p, acl) = match dt {
            None => {
                let (k, p) = lqr_gain(&a, &b, q_weight, r_weight)?;
                let acl = &a - &b * &k;
                (k, p, acl)
            }
            Some(dt) => {
                let (ad, bd) = zero_order_hold(&a, &b, dt)?;
                let (k, p) = dlqr_gain(&ad, &bd, q_weight, r_weight)?;
                let acl = &ad - &bd * &k;
                (k, p, acl)
            }
        };
        let eigenvalues = crate::checked::complex_eigenvalues("closed-loop matrix", acl)?;
        let mut poles: Vec<(Real, Real)> = eigenvalues.iter().map(|c| (c.re, c.im)).collect();
        poles.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)));
        Ok(Lqr { model, q_ref, u_eq, k, p, a, b, dt, poles, error: vec![0.0; nq] })
    }

    /// The gain `K` (`nq x 2nq`, N m/rad and N m s/rad).
    pub fn gain(&self) -> &DMat {
        &self.k
    }

    /// The Riccati solution `P` (`2nq x 2nq`): the cost-to-go is `x^T P x`.
    pub fn riccati(&self) -> &DMat {
        &self.p
    }

    /// The linearisation `(A, B)` the gain was designed on (continuous, `2nq x 2nq` and `2nq x nq`).
    pub fn linearization(&self) -> (&DMat, &DMat) {
        (&self.a, &self.b)
    }

    /// The equilibrium torque `u_eq = g(q_ref)` (`nq`).
    pub fn equilibrium_torque(&self) -> &[Real] {
        &self.u_eq
    }

    /// The sampling period of a discrete design (`None`: continuous).
    pub fn dt(&self) -> Option<Real> {
        self.dt
    }

    /// The closed-loop poles of the design, sorted by real then imaginary part: the eigenvalues of
    /// `A - B K` (1/s) for a continuous design, of `A_d - B_d K` (the z-plane, inside the unit circle)
    /// for a discrete one.
    pub fn closed_loop_poles(&self) -> &[(Real, Real)] {
        &self.poles
    }

    /// The believed model.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }
}

impl Controller for Lqr {
    fn name(&self) -> &'static str {
        "LQR"
    }

    fn nq(&self) -> usize {
        self.model.nq
    }

    fn compute(&mut self, input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()> {
        let nq = self.model.nq;
        // u = u_eq - K_q (q - q_ref) - K_qd qd
        tau.copy_from_slice(&self.u_eq);
        for j in 0..nq {
            let (dq, dqd) = (input.q[j] - self.q_ref[j], input.qd[j]);
            self.error[j] = -dq;
            for (i, t) in tau.iter_mut().enumerate() {
                *t -= self.k[(i, j)] * dq + self.k[(i, nq + j)] * dqd;
            }
        }
        crate::control::joint::check_output(self.name(), tau)
    }

    fn reset(&mut self) {
        self.error.fill(0.0);
    }

    fn diagnostics(&self) -> Diagnostics<'_> {
        Diagnostics { reference: &self.q_ref, error: &self.error, ..Diagnostics::default() }
    }
}
