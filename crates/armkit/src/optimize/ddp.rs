//! Control-limited differential dynamic programming over the robot's discretised dynamics (issue 18).
//!
//! The problem, for `T` knots of `dt` seconds from the state `x_0 = [q_0; qd_0]`:
//!
//! `min_{u_0..u_{T-1}} sum_t dt l(x_t, u_t) + l_T(x_T)` subject to `x_{t+1} = f(x_t, u_t)` and
//! `u_lo <= u_t <= u_hi`,
//!
//! with `l`, `l_T` the cost terms of [`crate::optimize::costs`] and `f` the semi-implicit (symplectic)
//! Euler step of forward dynamics (`qdd = FD(q, qd, u)`, [`crate::algo::forward_dynamics`]):
//! `qd_{t+1} = qd_t + dt qdd`, `q_{t+1} = q_t + dt qd_{t+1}`. Its Jacobians come from the analytical
//! derivatives ([`crate::algo::forward_dynamics_derivatives`]: `A_q = d qdd / dq`, `A_v = d qdd / dqd`,
//! `B = H^-1`):
//!
//! `f_x = [[I + dt^2 A_q, dt I + dt^2 A_v], [dt A_q, I + dt A_v]]`, `f_u = [dt^2 B; dt B]`
//!
//! (the discretisation of Crocoddyl's `IntegratedActionModelEuler`). Each iteration is a backward
//! Riccati pass on the Gauss-Newton quadratic model
//!
//! `Q_x = l_x + f_x^T V'_x`, `Q_u = l_u + f_u^T V'_x`, `Q_xx = l_xx + f_x^T V'_xx f_x`,
//! `Q_uu = l_uu + f_u^T V'_xx f_u + mu I`, `Q_ux = f_u^T V'_xx f_x`,
//!
//! whose control step `k` solves the box QP `min 1/2 k^T Q_uu k + Q_u^T k`, `u_lo - u <= k <= u_hi - u`
//! ([`crate::optimize::boxqp`], Tassa et al. 2014), with the feedback `K = -Q_uu,ff^-1 Q_ux,f` on the free
//! controls (zero rows for the clamped ones), and
//!
//! `V_x = Q_x + K^T Q_uu k + K^T Q_u + Q_ux^T k`, `V_xx = Q_xx + K^T Q_uu K + K^T Q_ux + Q_ux^T K + mu I`;
//!
//! then a forward line search `u = clamp(u_t + alpha k_t + K_t (x - x_t))` rolled out through `f`,
//! accepted when the cost falls by at least a tenth of the model's prediction
//! `-(alpha sum Q_u^T k + alpha^2 / 2 sum k^T Q_uu k)`. The regularisation `mu` follows Crocoddyl's
//! schedule (x10 on a failed pass or a short step, /10 after a long one, in `[1e-9, 1e9]`). It stops when
//! `sum_t |Q_u,free|^2 < tolerance` (converged), after `max_iterations`, or when `mu` reaches its maximum.
//!
//! Every iterate is dynamically feasible: a warm start (controls, optionally with the states and gains of
//! a previous solution) is first rolled out from `x_0` through its own feedback
//! `u_t = clamp(u_t^ws + K_t^ws (x - x_t^ws))` (closed-loop shooting), so the gaps that Crocoddyl's FDDP
//! (Mastalli et al., ICRA 2020) carries between knots never arise and its gap-closing terms vanish.
//! Everything is allocated in [`Ddp::new`]; iterations allocate nothing.

use std::sync::Arc;

use crate::algo::{forward_dynamics, forward_dynamics_derivatives, gravity_torques};
use crate::data::Data;
use crate::math::{DMat, DVec, Real};
use crate::model::Model;
use crate::optimize::boxqp::BoxQp;
use crate::optimize::costs::{knot_cost, Cost, CostDerivatives};
use crate::{Error, Result};

/// Why [`Ddp::solve`] stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// `sum_t |Q_u,free|^2` fell below the tolerance.
    Converged,
    /// The iteration budget ran out.
    MaxIterations,
    /// No step decreased the cost even at the largest regularisation.
    RegularizationLimit,
}

impl StopReason {
    /// A short name: `"converged"`, `"max_iterations"`, `"regularization_limit"`.
    pub fn as_str(self) -> &'static str {
        match self {
            StopReason::Converged => "converged",
            StopReason::MaxIterations => "max_iterations",
            StopReason::RegularizationLimit => "regularization_limit",
        }
    }
}

/// The optimal-control problem: model, cost terms, `horizon` knots of `dt` seconds, control bounds.
#[derive(Clone, Debug)]
pub struct DdpProblem {
    /// The model whose dynamics are optimised over.
    pub model: Arc<Model>,
    /// The cost terms (running and terminal weights in each).
    pub costs: Vec<Cost>,
    /// Number of control knots `T` (the trajectory has `T + 1` states).
    pub horizon: usize,
    /// Knot spacing (s).
    pub dt: Real,
    /// Control bounds `(lower, upper)` (`nq` each, N m); `None`: unbounded.
    pub limits: Option<(Vec<Real>, Vec<Real>)>,
}

impl DdpProblem {
    /// Checks the problem: `horizon >= 1`, `0 < dt` finite, each cost term valid, bounds of length `nq`
    /// with `lower <= upper` (`lower < 0 < upper` is not required).
    pub fn validate(&self) -> Result<()> {
        if self.horizon == 0 || self.horizon > 1_000_000 {
            return Err(Error::invalid("horizon", "must be between 1 and 1e6 knots"));
        }
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(Error::invalid("dt", "must be finite and > 0"));
        }
        for c in &self.costs {
            c.validate(&self.model)?;
        }
        if let Some((lo, hi)) = &self.limits {
            let nq = self.model.nq;
            if lo.len() != nq || hi.len() != nq {
                return Err(Error::length("torque limits", nq, lo.len().min(hi.len())));
            }
            if lo.iter().chain(hi).any(|v| v.is_nan()) || lo.iter().zip(hi).any(|(l, h)| l > h) {
                return Err(Error::invalid("torque limits", "must satisfy lower <= upper"));
            }
        }
        Ok(())
    }
}

/// Solver settings.
#[derive(Clone, Copy, Debug)]
pub struct DdpOptions {
    /// Iteration budget per [`Ddp::solve`].
    pub max_iterations: usize,
    /// Convergence threshold on `sum_t |Q_u,free|^2`.
    pub tolerance: Real,
}

impl Default for DdpOptions {
    fn default() -> Self {
        DdpOptions { max_iterations: 100, tolerance: 1e-9 }
    }
}

/// `out = beta out + a b` (column-major loops: these matrices are small, and a threaded GEMM only waits).
fn gemm_nn(out: &mut DMat, a: &DMat, b: &DMat, beta: Real) {
    let (m, kk) = a.shape();
    debug_assert_eq!(out.shape(), (m, b.ncols()));
    let (a, bs) = (a.as_slice(), b.as_slice());
    for (j, col) in out.as_mut_slice().chunks_exact_mut(m).enumerate() {
        if beta == 0.0 {
            col.fill(0.0);
        }
        for k in 0..kk {
            // out[:, j] += a[:, k] b[k, j]
            let bkj = bs[k + j * kk];
            if bkj != 0.0 {
                for (o, x) in col.iter_mut().zip(&a[k * m..(k + 1) * m]) {
                    *o += x * bkj;
                }
            }
        }
    }
}

/// `out = beta out + a^T b` (`beta` 0 or 1; column-major dot products).
fn gemm_tn(out: &mut DMat, a: &DMat, b: &DMat, beta: Real) {
    let (kk, m) = a.shape();
    debug_assert_eq!(out.shape(), (m, b.ncols()));
    let (a, bs) = (a.as_slice(), b.as_slice());
    for (j, col) in out.as_mut_slice().chunks_exact_mut(m).enumerate() {
        let bj = &bs[j * kk..(j + 1) * kk];
        for (i, o) in col.iter_mut().enumerate() {
            // out[i, j] = a[:, i] . b[:, j]
            let d: Real = a[i * kk..(i + 1) * kk].iter().zip(bj).map(|(x, y)| x * y).sum();
            *o = beta * *o + d;
        }
    }
}

const REG_MIN: Real = 1e-9;
const REG_MAX: Real = 1e9;
const REG_FACTOR: Real = 10.0;
const ACCEPT: Real = 0.1;
const STEP_DEC: Real = 0.5;
const STEP_INC: Real = 0.01;
const LINE_SEARCH_STEPS: usize = 10;

/// The DDP solver: the problem, its workspace, and the current solution (states `T + 1`, controls and
/// gains `T`).
#[derive(Clone, Debug)]
pub struct Ddp {
    problem: DdpProblem,
    options: DdpOptions,
    data: Data,
    lower: Vec<Real>,
    upper: Vec<Real>,
    xs: Vec<DVec>,
    us: Vec<DVec>,
    xs_try: Vec<DVec>,
    us_try: Vec<DVec>,
    fx: Vec<DMat>,
    fu: Vec<DMat>,
    cd: Vec<CostDerivatives>,
    k: Vec<DVec>,
    gains: Vec<DMat>,
    vx: Vec<DVec>,
    vxx: Vec<DMat>,
    qx: DVec,
    qu: DVec,
    qxx: DMat,
    quu: DMat,
    qux: DMat,
    vxx_fx: DMat,
    vxx_fu: DMat,
    m_ux: DMat,
    lo_du: Vec<Real>,
    hi_du: Vec<Real>,
    col: Vec<Real>,
    quu_k: DVec,
    qp: BoxQp,
    cost: Real,
    history: Vec<Real>,
    iterations: usize,
    reason: StopReason,
    reg: Real,
    stop: Real,
    d1: Real,
    d2: Real,
}

impl Ddp {
    /// The solver for `problem` (checked by [`DdpProblem::validate`]), with every buffer allocated, at the
    /// static initial guess from `x0 = [q0; qd0]` (`2 nq`): `u_t = g(q0)` (clamped), rolled out.
    pub fn new(problem: DdpProblem, options: DdpOptions, x0: &[Real]) -> Result<Self> {
        problem.validate()?;
        let model = problem.model.clone();
        let (nq, t) = (model.nq, problem.horizon);
        let (nx, nu) = (2 * nq, nq);
        crate::error::check_vector("x0", x0, nx)?;
        let (lower, upper) = match &problem.limits {
            Some((lo, hi)) => (lo.clone(), hi.clone()),
            None => (vec![Real::NEG_INFINITY; nu], vec![Real::INFINITY; nu]),
        };
        let mut ddp = Ddp {
            data: Data::new(&model),
            lower,
            upper,
            xs: vec![DVec::zeros(nx); t + 1],
            us: vec![DVec::zeros(nu); t],
            xs_try: vec![DVec::zeros(nx); t + 1],
            us_try: vec![DVec::zeros(nu); t],
            fx: vec![DMat::zeros(nx, nx); t],
            fu: vec![DMat::zeros(nx, nu); t],
            cd: vec![CostDerivatives::new(nq); t + 1],
            k: vec![DVec::zeros(nu); t],
            gains: vec![DMat::zeros(nu, nx); t],
            vx: vec![DVec::zeros(nx); t + 1],
            vxx: vec![DMat::zeros(nx, nx); t + 1],
            qx: DVec::zeros(nx),
            qu: DVec::zeros(nu),
            qxx: DMat::zeros(nx, nx),
            quu: DMat::zeros(nu, nu),
            qux: DMat::zeros(nu, nx),
            vxx_fx: DMat::zeros(nx, nx),
            vxx_fu: DMat::zeros(nx, nu),
            m_ux: DMat::zeros(nu, nx),
            lo_du: vec![0.0; nu],
            hi_du: vec![0.0; nu],
            col: vec![0.0; nu],
            quu_k: DVec::zeros(nu),
            qp: BoxQp::new(nu),
            cost: 0.0,
            history: Vec::with_capacity(options.max_iterations + 1),
            iterations: 0,
            reason: StopReason::MaxIterations,
            reg: REG_MIN,
            stop: Real::INFINITY,
            d1: 0.0,
            d2: 0.0,
            problem,
            options,
        };
        ddp.reset_static(x0)?;
        Ok(ddp)
    }

    /// The problem.
    pub fn problem(&self) -> &DdpProblem {
        &self.problem
    }

    /// The settings.
    pub fn options(&self) -> &DdpOptions {
        &self.options
    }

    /// Replaces the settings (reserves the cost history for the new budget; clears the last history).
    pub fn set_options(&mut self, options: DdpOptions) {
        // (`reserve` counts from the length: clear first, so that a large enough capacity is kept as it is)
        self.history.clear();
        self.history.reserve(options.max_iterations + 1);
        self.options = options;
    }

    /// Sets the initial guess and rolls it out from `x0` (`2 nq`): `u_t = clamp(us[t] + K_t (x_t - xs[t]))`
    /// with `us` (`T x nq`, row-major), and when given, `xs` (`(T + 1) x 2 nq`) and the gains (`T x nq x 2nq`,
    /// row-major per knot); without them the controls are applied open loop.
    ///
    /// Errors: `Error::Shape` for wrong lengths, `Error::NonFinite`, `Error::Invalid` when the rollout
    /// diverges.
    pub fn warm_start(&mut self, x0: &[Real], us: &[Real], xs: Option<&[Real]>, gains: Option<&[Real]>) -> Result<()> {
        let (t, nu) = (self.problem.horizon, self.problem.model.nq);
        let nx = 2 * nu;
        crate::error::check_vector("x0", x0, nx)?;
        crate::error::check_vector("warm-start controls", us, t * nu)?;
        for (i, u) in self.us.iter_mut().enumerate() {
            u.copy_from_slice(&us[i * nu..(i + 1) * nu]);
        }
        if let Some(xs) = xs {
            crate::error::check_vector("warm-start states", xs, (t + 1) * nx)?;
            for (i, x) in self.xs.iter_mut().enumerate() {
                x.copy_from_slice(&xs[i * nx..(i + 1) * nx]);
            }
        }
        if let Some(gains) = gains {
            if xs.is_none() {
                return Err(Error::invalid("warm start", "gains need the states they were computed about"));
            }
            crate::error::check_vector("warm-start gains", gains, t * nu * nx)?;
            for (i, g) in self.gains.iter_mut().enumerate() {
                for r in 0..nu {
                    for c in 0..nx {
                        g[(r, c)] = gains[i * nu * nx + r * nx + c];
                    }
                }
            }
        } else {
            for g in &mut self.gains {
                g.fill(0.0);
            }
        }
        self.rollout_from(x0)
    }

    /// Shifts the current solution `n` knots earlier (the last knot's control, state and gain repeated),
    /// then rolls it out from `x0` through its gains: the warm start of a receding-horizon controller.
    /// Allocation-free.
    pub fn shift_and_rollout(&mut self, n: usize, x0: &[Real]) -> Result<()> {
        let t = self.problem.horizon;
        if n > 0 && n < t {
            self.us.rotate_left(n);
            self.gains.rotate_left(n);
            self.xs.rotate_left(n);
            // the knots past the old horizon repeat the old last control, gain and state
            for i in t - n..t {
                let (head, tail) = self.us.split_at_mut(i);
                tail[0].copy_from(&head[t - n - 1]);
                let (head, tail) = self.gains.split_at_mut(i);
                tail[0].copy_from(&head[t - n - 1]);
            }
            for i in t + 1 - n..=t {
                let (head, tail) = self.xs.split_at_mut(i);
                tail[0].copy_from(&head[t - n]);
            }
        }
        self.rollout_from(x0)
    }

    /// Resets the guess to the static one from `x0` (`2 nq`): `u_t = clamp(g(q0))`, zero gains, rolled out.
    /// Allocation-free.
    pub fn reset_static(&mut self, x0: &[Real]) -> Result<()> {
        let model = self.problem.model.clone();
        let nq = model.nq;
        crate::error::check_vector("x0", x0, 2 * nq)?;
        let g = gravity_torques(&model, &mut self.data, &x0[..nq]);
        for u in &mut self.us {
            for r in 0..nq {
                u[r] = g[r].clamp(self.lower[r], self.upper[r]);
            }
        }
        for k in &mut self.gains {
            k.fill(0.0);
        }
        self.rollout_from(x0)
    }

    /// The control bounds `(lower, upper)` (`nq` each; infinite when unbounded).
    pub fn bounds(&self) -> (&[Real], &[Real]) {
        (&self.lower, &self.upper)
    }

    /// One step of the discrete dynamics: `x_next = f(x, u)` (semi-implicit Euler).
    fn step(model: &Model, data: &mut Data, dt: Real, x: &DVec, u: &DVec, x_next: &mut DVec) {
        let nq = model.nq;
        let (q, qd) = (&x.as_slice()[..nq], &x.as_slice()[nq..]);
        let qdd = forward_dynamics(model, data, q, qd, u.as_slice(), &[]);
        for i in 0..nq {
            // qd+ = qd + dt qdd, q+ = q + dt qd+
            let v = qd[i] + dt * qdd[i];
            x_next[nq + i] = v;
            x_next[i] = q[i] + dt * v;
        }
    }

    /// Rolls out the stored controls and gains from `x0` about the stored states; makes the result the
    /// current solution and its cost.
    fn rollout_from(&mut self, x0: &[Real]) -> Result<()> {
        crate::error::check_finite("x0", x0)?;
        self.xs_try[0].copy_from_slice(x0);
        let cost = self.forward(0.0);
        if !cost.is_finite() {
            return Err(Error::invalid("initial guess", "the rollout diverged (non-finite state or cost)"));
        }
        std::mem::swap(&mut self.xs, &mut self.xs_try);
        std::mem::swap(&mut self.us, &mut self.us_try);
        self.cost = cost;
        Ok(())
    }

    /// The forward rollout into `xs_try`/`us_try` from `xs_try[0]`:
    /// `u = clamp(u_t + alpha k_t + K_t (x - x_t))`, `x+ = f(x, u)`; returns the total cost (NaN or inf on
    /// divergence).
    fn forward(&mut self, alpha: Real) -> Real {
        let p = &self.problem;
        let model = &*p.model;
        let t_max = p.horizon;
        let nu = model.nq;
        let mut cost = 0.0;
        for t in 0..t_max {
            let (x, u) = (&self.xs_try[t], &mut self.us_try[t]);
            for r in 0..nu {
                let mut v = self.us[t][r] + alpha * self.k[t][r];
                for c in 0..2 * nu {
                    v += self.gains[t][(r, c)] * (x[c] - self.xs[t][c]);
                }
                u[r] = v.clamp(self.lower[r], self.upper[r]);
            }
            cost += knot_cost(model, &mut self.data, &p.costs, x.as_slice(), Some(u.as_slice()), p.dt, None);
            let (head, tail) = self.xs_try.split_at_mut(t + 1);
            Self::step(model, &mut self.data, p.dt, &head[t], &self.us_try[t], &mut tail[0]);
            if !cost.is_finite() || tail[0].iter().any(|v| !v.is_finite() || v.abs() > 1e12) {
                return Real::NAN;
            }
        }
        cost + knot_cost(model, &mut self.data, &p.costs, self.xs_try[t_max].as_slice(), None, 1.0, None)
    }

    /// The dynamics Jacobians and cost derivatives along the current solution.
    fn linearize(&mut self) -> bool {
        let p = &self.problem;
        let model = &*p.model;
        let (nq, dt) = (model.nq, p.dt);
        for t in 0..p.horizon {
            let (x, u) = (self.xs[t].as_slice(), self.us[t].as_slice());
            let (aq, av, b) = forward_dynamics_derivatives(model, &mut self.data, &x[..nq], &x[nq..], u, &[]);
            let (fx, fu) = (&mut self.fx[t], &mut self.fu[t]);
            // f_x = [[I + dt^2 A_q, dt I + dt^2 A_v], [dt A_q, I + dt A_v]], f_u = [dt^2 B; dt B]
            for c in 0..nq {
                for r in 0..nq {
                    let (a_q, a_v, bb) = (aq[(r, c)], av[(r, c)], b[(r, c)]);
                    let id = if r == c { 1.0 } else { 0.0 };
                    fx[(r, c)] = id + dt * dt * a_q;
                    fx[(r, nq + c)] = dt * id + dt * dt * a_v;
                    fx[(nq + r, c)] = dt * a_q;
                    fx[(nq + r, nq + c)] = id + dt * a_v;
                    fu[(r, c)] = dt * dt * bb;
                    fu[(nq + r, c)] = dt * bb;
                }
            }
            if fx.iter().chain(fu.iter()).any(|v| !v.is_finite()) {
                return false;
            }
            knot_cost(model, &mut self.data, &p.costs, x, Some(u), dt, Some(&mut self.cd[t]));
        }
        let t = p.horizon;
        knot_cost(model, &mut self.data, &p.costs, self.xs[t].as_slice(), None, 1.0, Some(&mut self.cd[t]));
        true
    }

    /// The backward Riccati pass with regularisation `self.reg`; false when a `Q_uu` is not positive
    /// definite on its free set.
    fn backward(&mut self) -> bool {
        let t_max = self.problem.horizon;
        let nu = self.problem.model.nq;
        let nx = 2 * nu;
        let reg = self.reg;
        self.vx[t_max].copy_from(&self.cd[t_max].lx);
        self.vxx[t_max].copy_from(&self.cd[t_max].lxx);
        for i in 0..nx {
            self.vxx[t_max][(i, i)] += reg;
        }
        self.stop = 0.0;
        self.d1 = 0.0;
        self.d2 = 0.0;
        for t in (0..t_max).rev() {
            let (fx, fu, cd) = (&self.fx[t], &self.fu[t], &self.cd[t]);
            let (vx, vxx) = (&self.vx[t + 1], &self.vxx[t + 1]);
            // Q_x = l_x + f_x^T V'_x, Q_u = l_u + f_u^T V'_x
            self.qx.copy_from(&cd.lx);
            self.qx.gemv_tr(1.0, fx, vx, 1.0);
            self.qu.copy_from(&cd.lu);
            self.qu.gemv_tr(1.0, fu, vx, 1.0);
            // Q_xx = l_xx + f_x^T V'_xx f_x, Q_uu = l_uu + f_u^T V'_xx f_u + mu I, Q_ux = f_u^T V'_xx f_x
            gemm_nn(&mut self.vxx_fx, vxx, fx, 0.0);
            gemm_nn(&mut self.vxx_fu, vxx, fu, 0.0);
            self.qxx.copy_from(&cd.lxx);
            gemm_tn(&mut self.qxx, fx, &self.vxx_fx, 1.0);
            self.quu.copy_from(&cd.luu);
            gemm_tn(&mut self.quu, fu, &self.vxx_fu, 1.0);
            for i in 0..nu {
                self.quu[(i, i)] += reg;
            }
            gemm_tn(&mut self.qux, fu, &self.vxx_fx, 0.0);
            // k = argmin 1/2 k^T Q_uu k + Q_u^T k on u_lo - u <= k <= u_hi - u
            let u = &self.us[t];
            for i in 0..nu {
                self.lo_du[i] = self.lower[i] - u[i];
                self.hi_du[i] = self.upper[i] - u[i];
            }
            if !self.qp.solve(&self.quu, self.qu.as_slice(), &self.lo_du, &self.hi_du, self.k[t].as_slice()) {
                return false;
            }
            self.k[t].copy_from_slice(&self.qp.x);
            // K_f = -Q_uu,ff^-1 Q_ux,f; clamped rows zero
            let nf = self.qp.nfree;
            let gain = &mut self.gains[t];
            gain.fill(0.0);
            for c in 0..nx {
                for (r, &i) in self.qp.free[..nf].iter().enumerate() {
                    self.col[r] = self.qux[(i, c)];
                }
                crate::linalg::solve_lower(&self.qp.chol[..nf * nf], nf, &mut self.col[..nf]);
                crate::linalg::solve_lower_transposed(&self.qp.chol[..nf * nf], nf, &mut self.col[..nf]);
                for (r, &i) in self.qp.free[..nf].iter().enumerate() {
                    gain[(i, c)] = -self.col[r];
                }
            }
            for &i in &self.qp.free[..nf] {
                self.stop += self.qu[i] * self.qu[i];
            }
            let k = &self.k[t];
            // expected change: d1 = sum Q_u^T k, d2 = sum k^T Q_uu k
            self.d1 += self.qu.dot(k);
            self.quu_k.gemv(1.0, &self.quu, k, 0.0);
            self.d2 += k.dot(&self.quu_k);
            // V_x = Q_x + K^T (Q_uu k + Q_u) + Q_ux^T k
            self.qu += &self.quu_k;
            let vx_t = &mut self.vx[t];
            vx_t.copy_from(&self.qx);
            vx_t.gemv_tr(1.0, gain, &self.qu, 1.0);
            vx_t.gemv_tr(1.0, &self.qux, k, 1.0);
            // V_xx = Q_xx + K^T (Q_uu K + Q_ux) + Q_ux^T K + mu I, symmetrised
            self.m_ux.copy_from(&self.qux);
            gemm_nn(&mut self.m_ux, &self.quu, gain, 1.0);
            let vxx_t = &mut self.vxx[t];
            vxx_t.copy_from(&self.qxx);
            gemm_tn(vxx_t, gain, &self.m_ux, 1.0);
            gemm_tn(vxx_t, &self.qux, gain, 1.0);
            for c in 0..nx {
                for r in 0..c {
                    let s = 0.5 * (vxx_t[(r, c)] + vxx_t[(c, r)]);
                    vxx_t[(r, c)] = s;
                    vxx_t[(c, r)] = s;
                }
                vxx_t[(c, c)] += reg;
            }
            if vx_t.iter().any(|v| !v.is_finite()) {
                return false;
            }
        }
        true
    }

    /// Runs up to `options.max_iterations` iterations from the current solution; returns why it stopped.
    /// The solution, cost, cost history, iteration count and stop reason are then read from the solver.
    /// Allocation-free.
    pub fn solve(&mut self) -> StopReason {
        self.history.clear();
        self.history.push(self.cost);
        self.iterations = 0;
        self.reason = StopReason::MaxIterations;
        self.reg = REG_MIN;
        for k in &mut self.k {
            k.fill(0.0);
        }
        let mut linearized = false;
        while self.iterations < self.options.max_iterations {
            if !linearized {
                if !self.linearize() {
                    self.reason = StopReason::RegularizationLimit;
                    return self.reason;
                }
                linearized = true;
            }
            // backward pass, regularising until every Q_uu is positive definite
            while !self.backward() {
                if self.reg >= REG_MAX {
                    self.reason = StopReason::RegularizationLimit;
                    return self.reason;
                }
                self.reg = (self.reg * REG_FACTOR).min(REG_MAX);
            }
            if self.stop < self.options.tolerance {
                self.reason = StopReason::Converged;
                return self.reason;
            }
            self.iterations += 1;
            // line search alpha = 1, 1/2, ..., 2^-9
            let mut accepted = None;
            let mut alpha = 1.0;
            for _ in 0..LINE_SEARCH_STEPS {
                self.xs_try[0].copy_from(&self.xs[0]);
                let cost_try = self.forward(alpha);
                let expected = -(alpha * self.d1 + 0.5 * alpha * alpha * self.d2);
                let actual = self.cost - cost_try;
                if cost_try.is_finite()
                    && (actual > ACCEPT * expected.max(0.0) || self.d1.abs() < 1e-12 && actual >= 0.0)
                {
                    accepted = Some((alpha, cost_try));
                    break;
                }
                alpha *= 0.5;
            }
            match accepted {
                Some((alpha, cost_try)) => {
                    std::mem::swap(&mut self.xs, &mut self.xs_try);
                    std::mem::swap(&mut self.us, &mut self.us_try);
                    self.cost = cost_try;
                    linearized = false;
                    if alpha > STEP_DEC {
                        self.reg = (self.reg / REG_FACTOR).max(REG_MIN);
                    }
                    if alpha <= STEP_INC {
                        self.reg = (self.reg * REG_FACTOR).min(REG_MAX);
                    }
                }
                None => {
                    if self.reg >= REG_MAX {
                        self.history.push(self.cost);
                        self.reason = StopReason::RegularizationLimit;
                        return self.reason;
                    }
                    self.reg = (self.reg * REG_FACTOR).min(REG_MAX);
                }
            }
            if self.history.len() < self.history.capacity() {
                self.history.push(self.cost);
            }
        }
        self.reason
    }

    /// The states `x_t = [q_t; qd_t]` (`T + 1`, each `2 nq`).
    pub fn states(&self) -> &[DVec] {
        &self.xs
    }

    /// The controls `u_t` (`T`, each `nq`, N m).
    pub fn controls(&self) -> &[DVec] {
        &self.us
    }

    /// The Riccati feedback gains `K_t` (`T`, each `nq x 2 nq`) of the last backward pass:
    /// `u = u_t + K_t (x - x_t)` near the solution.
    pub fn gains(&self) -> &[DMat] {
        &self.gains
    }

    /// The total cost of the current solution.
    pub fn cost(&self) -> Real {
        self.cost
    }

    /// The cost before the first iteration and after each one of the last [`Ddp::solve`].
    pub fn cost_history(&self) -> &[Real] {
        &self.history
    }

    /// Iterations (backward + forward passes) of the last [`Ddp::solve`].
    pub fn iterations(&self) -> usize {
        self.iterations
    }

    /// Why the last [`Ddp::solve`] stopped.
    pub fn stop_reason(&self) -> StopReason {
        self.reason
    }

    /// The last stopping criterion `sum_t |Q_u,free|^2`.
    pub fn stop_criterion(&self) -> Real {
        self.stop
    }
}
