//! Model-predictive control by DDP (issue 18): a receding-horizon controller that re-solves the
//! control-limited optimal-control problem of [`crate::optimize::Ddp`] from the measured state every
//! `1 / rate` seconds, warm-started from its previous solution shifted by the elapsed knots (and rolled out
//! through that solution's feedback gains), and between solves applies the plan with its Riccati feedback:
//!
//! `tau = clamp(u_i + K_i ([q; qd] - x_i))`, `i = floor((t - t_solve) / dt)`,
//!
//! (`u_i`, `x_i`, `K_i` the plan's control, state and gain at knot `i`, clamped to the torque limits).
//! The first solve (and the first after [`Controller::reset`]) starts from the gravity torque at the measured
//! configuration and runs `first_iterations`; later ones run `iterations` (1: the real-time iteration
//! scheme). The wall-clock time of each solve is recorded in [`MpcStats`] (shared by every clone) so that
//! it can be compared with the real-time budget `1 / rate`.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Instant;

use crate::control::{ControlInput, Controller, Diagnostics};
use crate::math::Real;
use crate::optimize::{Ddp, DdpOptions, DdpProblem};
use crate::{Error, Result};

/// Solve-time statistics of an [`Mpc`] (lock-free; shared by the controller's clones).
#[derive(Debug, Default)]
pub struct MpcStats {
    solves: AtomicU64,
    total_ns: AtomicU64,
    max_ns: AtomicU64,
    last_ns: AtomicU64,
    iterations: AtomicU64,
}

impl MpcStats {
    fn record(&self, ns: u64, iterations: u64) {
        self.solves.fetch_add(1, Ordering::Relaxed);
        self.total_ns.fetch_add(ns, Ordering::Relaxed);
        self.max_ns.fetch_max(ns, Ordering::Relaxed);
        self.last_ns.store(ns, Ordering::Relaxed);
        self.iterations.fetch_add(iterations, Ordering::Relaxed);
    }

    /// `(solves, mean s, max s, last s, total DDP iterations)` since construction or [`MpcStats::clear`].
    pub fn read(&self) -> (u64, Real, Real, Real, u64) {
        let n = self.solves.load(Ordering::Relaxed);
        let total = self.total_ns.load(Ordering::Relaxed) as Real * 1e-9;
        let mean = if n > 0 { total / n as Real } else { 0.0 };
        (
            n,
            mean,
            self.max_ns.load(Ordering::Relaxed) as Real * 1e-9,
            self.last_ns.load(Ordering::Relaxed) as Real * 1e-9,
            self.iterations.load(Ordering::Relaxed),
        )
    }

    /// Zeroes the statistics.
    pub fn clear(&self) {
        for a in [&self.solves, &self.total_ns, &self.max_ns, &self.last_ns, &self.iterations] {
            a.store(0, Ordering::Relaxed);
        }
    }
}

/// The DDP receding-horizon controller (see the module docs).
#[derive(Clone, Debug)]
pub struct Mpc {
    ddp: Ddp,
    period: Real,
    iterations: usize,
    first_iterations: usize,
    t_solve: Option<Real>,
    x: Vec<Real>,
    reference: Vec<Real>,
    error: Vec<Real>,
    stats: Arc<MpcStats>,
}

impl Mpc {
    /// The controller for `problem` (its horizon, knot spacing `dt`, costs and torque limits), re-solving
    /// every `1 / rate` seconds with `iterations` DDP iterations (`first_iterations` for the first solve).
    ///
    /// Errors: those of [`DdpProblem::validate`]; `Error::Invalid` for a rate that is not finite and > 0,
    /// or zero iterations.
    pub fn new(problem: DdpProblem, rate: Real, iterations: usize, first_iterations: usize) -> Result<Self> {
        if !(rate.is_finite() && rate > 0.0) {
            return Err(Error::invalid("rate", "must be finite and > 0 (Hz)"));
        }
        if iterations == 0 || first_iterations == 0 || iterations.max(first_iterations) > 100_000 {
            return Err(Error::invalid("iterations", "must be between 1 and 100000"));
        }
        let nq = problem.model.nq;
        let x0 = [problem.model.neutral(), vec![0.0; nq]].concat();
        // no early stop: every update takes its iterations (the criterion is tiny near a plan at rest)
        let options = DdpOptions { max_iterations: first_iterations.max(iterations), tolerance: 0.0 };
        let ddp = Ddp::new(problem, options, &x0)?;
        Ok(Mpc {
            ddp,
            period: 1.0 / rate,
            iterations,
            first_iterations,
            t_solve: None,
            x: vec![0.0; 2 * nq],
            reference: vec![0.0; nq],
            error: vec![0.0; nq],
            stats: Arc::new(MpcStats::default()),
        })
    }

    /// The solve-time statistics (shared with every clone of this controller).
    pub fn stats(&self) -> Arc<MpcStats> {
        self.stats.clone()
    }

    /// The current plan (the last solution).
    pub fn plan(&self) -> &Ddp {
        &self.ddp
    }

    /// The re-solve period `1 / rate` (s).
    pub fn period(&self) -> Real {
        self.period
    }

    /// Re-solves from the state in `self.x` at time `t`.
    fn resolve(&mut self, t: Real) -> Result<()> {
        let start = Instant::now();
        let dt = self.ddp.problem().dt;
        let iterations = match self.t_solve {
            None => {
                self.ddp.reset_static(&self.x)?;
                self.first_iterations
            }
            Some(t0) => {
                // shift by the knots elapsed since the last solve
                let n = ((t - t0) / dt + 1e-9).floor().max(0.0) as usize;
                self.ddp.shift_and_rollout(n, &self.x)?;
                self.iterations
            }
        };
        let options = DdpOptions { max_iterations: iterations, ..*self.ddp.options() };
        self.ddp.set_options(options);
        self.ddp.solve();
        self.t_solve = Some(t);
        self.stats.record(start.elapsed().as_nanos() as u64, self.ddp.iterations() as u64);
        Ok(())
    }
}

impl Controller for Mpc {
    fn name(&self) -> &'static str {
        "MPC"
    }

    fn nq(&self) -> usize {
        self.ddp.problem().model.nq
    }

    fn compute(&mut self, input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()> {
        let nq = self.nq();
        self.x[..nq].copy_from_slice(input.q);
        self.x[nq..].copy_from_slice(input.qd);
        let due = match self.t_solve {
            None => true,
            Some(t0) => input.t - t0 >= self.period * (1.0 - 1e-9) || input.t < t0,
        };
        if due {
            self.resolve(input.t)?;
        }
        let t0 = self.t_solve.unwrap_or(input.t);
        let p = self.ddp.problem();
        let i = (((input.t - t0) / p.dt + 1e-9).floor().max(0.0) as usize).min(p.horizon - 1);
        let (u, xi, k) = (&self.ddp.controls()[i], &self.ddp.states()[i], &self.ddp.gains()[i]);
        let (lo, hi) = self.ddp.bounds();
        // tau = clamp(u_i + K_i (x - x_i))
        for r in 0..nq {
            let mut v = u[r];
            for c in 0..2 * nq {
                v += k[(r, c)] * (self.x[c] - xi[c]);
            }
            tau[r] = v.clamp(lo[r], hi[r]);
        }
        for j in 0..nq {
            self.reference[j] = xi[j];
            self.error[j] = xi[j] - input.q[j];
        }
        if tau.iter().any(|v| !v.is_finite()) {
            return Err(Error::invalid("MPC", "non-finite torque from the plan"));
        }
        Ok(())
    }

    fn reset(&mut self) {
        self.t_solve = None;
        self.reference.fill(0.0);
        self.error.fill(0.0);
    }

    fn diagnostics(&self) -> Diagnostics<'_> {
        Diagnostics { reference: &self.reference, error: &self.error, ..Diagnostics::default() }
    }
}
