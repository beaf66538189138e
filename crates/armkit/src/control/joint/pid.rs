//! PID control (course notes, "PID control": the integral action supplies `g(q)` at equilibrium,
//! `g(q_d) = Ki int e dt`), with the practical parts of a PID: anti-windup by clamping (conditional
//! integration) or by back-calculation (Astrom & Hagglund, *Advanced PID Control*, 2006, sec. 3.5),
//! an integral limit and a first-order filter on the derivative.
//!
//! `u = Kp e + Ki z + Kd d`, with `e = q_d - q`, `z` the integral of `e` and `d` the (filtered) error
//! rate `e_dot = qd_d - qd`. Time steps are the differences between successive calls' `t`: the first
//! call after construction or [`Controller::reset`] integrates nothing.

use std::sync::Arc;

use crate::control::joint::{check_positive, Gain, JointController, JointLaw, JointLoop};
use crate::control::{ControlInput, JointReference};
use crate::math::{DMat, Real};
use crate::{Error, Model, Result};

/// How the integral is kept from winding up while the torque saturates.
#[derive(Clone, Debug, PartialEq)]
pub enum AntiWindup {
    /// Plain integration.
    None,
    /// Conditional integration: joint `k` stops integrating while `|u_k| > tau_max_k` and `e_k` pushes
    /// `u_k` further out (same sign).
    Clamping,
    /// Back-calculation: `z_dot = e + Kb (sat(u) - u)`, `Kb_k = 1 / (T_t,k Ki_kk)`, with the tracking
    /// time `T_t` (s, per joint; `None`: Astrom's rule `T_t = sqrt(Ti Td) = sqrt(Kd_kk / Ki_kk)`, or
    /// `Ti = Kp_kk / Ki_kk` without derivative action).
    BackCalculation {
        /// The tracking time constant per joint (s, `> 0`), `None` for the default.
        tracking_time: Option<Vec<Real>>,
    },
}

/// The options of a PID beyond its gains.
#[derive(Clone, Debug, PartialEq)]
pub struct PidOptions {
    /// The anti-windup scheme.
    pub anti_windup: AntiWindup,
    /// The torque limits `|u_k| <= tau_max_k` (N m, `nq`, `> 0`). When set, the output is saturated to
    /// them; the anti-windup schemes need them (`None` there: the model's effort limits).
    pub tau_max: Option<Vec<Real>>,
    /// Bounds on the integral, `|z_k| <= limit_k` (rad s, `nq`, `>= 0`); `None`: unbounded.
    pub integral_limit: Option<Vec<Real>>,
    /// The time constant `T_f` (s, `>= 0`) of the derivative filter `T_f d_dot + d = e_dot`
    /// (discretised by backward Euler, `d += dt / (T_f + dt) (e_dot - d)`); 0: no filter.
    pub derivative_filter: Real,
}

impl Default for PidOptions {
    fn default() -> Self {
        PidOptions { anti_windup: AntiWindup::None, tau_max: None, integral_limit: None, derivative_filter: 0.0 }
    }
}

/// The PID law's gains, options and internal state, shared by [`Pid`] and
/// [`crate::control::Decentralized`]: `u = u_ff + Kp e + Ki z + Kd d`.
#[derive(Clone, Debug)]
pub struct PidLaw {
    kp: Gain,
    ki: Gain,
    kd: Gain,
    options: PidOptions,
    /// The resolved torque limits (`nq`, `+inf` when unsaturated).
    tau_max: Vec<Real>,
    /// The back-calculation gains `Kb` (`nq`, 0 when unused).
    kb: Vec<Real>,
    /// The integral `z` (`nq`, rad s).
    z: Vec<Real>,
    /// The filtered error rate `d` (`nq`).
    d: Vec<Real>,
    /// The time of the last call, NaN before the first.
    t_last: Real,
    /// Scratch: the unsaturated torque.
    u: Vec<Real>,
}

impl PidLaw {
    /// The law for `model` (for its `nq` and effort limits). Errors: bad gains (`Error::Shape`,
    /// `NonFinite`, `Invalid`), bad options (`Error::Invalid`, e.g. an anti-windup scheme with no
    /// finite torque limit).
    pub fn new(model: &Model, kp: DMat, ki: DMat, kd: DMat, options: PidOptions) -> Result<Self> {
        let nq = model.nq;
        let (kp, ki, kd) = (Gain::new("kp", kp, nq)?, Gain::new("ki", ki, nq)?, Gain::new("kd", kd, nq)?);
        if !(options.derivative_filter.is_finite() && options.derivative_filter >= 0.0) {
            return Err(Error::invalid("derivative_filter", "the time constant must be finite and >= 0"));
        }
        if let Some(l) = &options.integral_limit {
            check_positive("integral_limit", l, nq, true)?;
        }
        let tau_max = match (&options.tau_max, &options.anti_windup) {
            (Some(t), _) => {
                check_positive("tau_max", t, nq, false)?;
                t.clone()
            }
            (None, AntiWindup::None) => vec![Real::INFINITY; nq],
            (None, _) => {
                let lim = &model.effort_limits;
                if lim.iter().any(|&v| !(v.is_finite() && v > 0.0)) {
                    return Err(Error::invalid(
                        "tau_max",
                        "anti-windup needs torque limits: the model has no finite effort limit on every joint",
                    ));
                }
                lim.clone()
            }
        };
        let mut kb = vec![0.0; nq];
        if let AntiWindup::BackCalculation { tracking_time } = &options.anti_windup {
            if let Some(tt) = tracking_time {
                check_positive("tracking_time", tt, nq, false)?;
            }
            for k in 0..nq {
                let ki_k = ki.matrix()[(k, k)];
                if ki_k <= 0.0 {
                    continue;
                }
                let tt = match tracking_time {
                    Some(tt) => tt[k],
                    None if kd.matrix()[(k, k)] > 0.0 => (kd.matrix()[(k, k)] / ki_k).sqrt(),
                    None => kp.matrix()[(k, k)] / ki_k,
                };
                if tt > 0.0 {
                    kb[k] = 1.0 / (tt * ki_k);
                }
            }
        }
        Ok(PidLaw {
            kp,
            ki,
            kd,
            options,
            tau_max,
            kb,
            z: vec![0.0; nq],
            d: vec![0.0; nq],
            t_last: Real::NAN,
            u: vec![0.0; nq],
        })
    }

    /// `Kp` (`nq x nq`).
    pub fn kp(&self) -> &DMat {
        self.kp.matrix()
    }
    /// `Ki` (`nq x nq`).
    pub fn ki(&self) -> &DMat {
        self.ki.matrix()
    }
    /// `Kd` (`nq x nq`).
    pub fn kd(&self) -> &DMat {
        self.kd.matrix()
    }

    /// The options.
    pub fn options(&self) -> &PidOptions {
        &self.options
    }

    /// The integral `z = int e dt` (`nq`, rad s).
    pub fn integral(&self) -> &[Real] {
        &self.z
    }

    /// Clears the integral, the filter and the time of the last call.
    pub fn reset(&mut self) {
        self.z.fill(0.0);
        self.d.fill(0.0);
        self.t_last = Real::NAN;
    }

    /// One call at time `t` with errors `e`, `e_dot` and feed-forward `u_ff` (all `nq`): writes `tau`
    /// and advances the integral over `dt = t - t_last` (0 on the first call). Allocates nothing.
    /// Errors: `Error::Invalid` when `t` is not finite or goes backwards.
    pub fn step(&mut self, t: Real, e: &[Real], e_dot: &[Real], u_ff: &[Real], tau: &mut [Real]) -> Result<()> {
        if !t.is_finite() {
            return Err(Error::invalid("t", "the time must be finite"));
        }
        let first = self.t_last.is_nan();
        let dt = if first { 0.0 } else { t - self.t_last };
        if dt < 0.0 {
            return Err(Error::invalid(
                "t",
                format!("time went backwards ({t} s after {} s): call reset() to restart", self.t_last),
            ));
        }
        self.t_last = t;
        // d: the error rate, through T_f d_dot + d = e_dot (backward Euler); the first call starts at e_dot
        let tf = self.options.derivative_filter;
        if first || tf == 0.0 {
            self.d.copy_from_slice(e_dot);
        } else {
            let a = dt / (tf + dt);
            for (d, &ed) in self.d.iter_mut().zip(e_dot) {
                *d += a * (ed - *d);
            }
        }
        // u = u_ff + Kp e + Ki z + Kd d with the integral of the previous call
        self.u.copy_from_slice(u_ff);
        self.kp.mul_add(e, &mut self.u);
        self.ki.mul_add(&self.z, &mut self.u);
        self.kd.mul_add(&self.d, &mut self.u);
        if dt > 0.0 {
            let n = self.z.len();
            match self.options.anti_windup {
                AntiWindup::None => {
                    for k in 0..n {
                        self.z[k] += dt * e[k];
                    }
                }
                AntiWindup::Clamping => {
                    // integrate unless saturated with the error pushing further out
                    for k in 0..n {
                        let saturated = self.u[k].abs() > self.tau_max[k];
                        if !(saturated && self.u[k] * e[k] > 0.0) {
                            self.z[k] += dt * e[k];
                        }
                    }
                }
                AntiWindup::BackCalculation { .. } => {
                    // z_dot = e + Kb (sat(u) - u)
                    for k in 0..n {
                        let sat = self.u[k].clamp(-self.tau_max[k], self.tau_max[k]);
                        self.z[k] += dt * (e[k] + self.kb[k] * (sat - self.u[k]));
                    }
                }
            }
            if let Some(lim) = &self.options.integral_limit {
                for (z, &l) in self.z.iter_mut().zip(lim) {
                    *z = z.clamp(-l, l);
                }
            }
            // the output uses the updated integral
            self.u.copy_from_slice(u_ff);
            self.kp.mul_add(e, &mut self.u);
            self.ki.mul_add(&self.z, &mut self.u);
            self.kd.mul_add(&self.d, &mut self.u);
        }
        for k in 0..tau.len() {
            tau[k] = self.u[k].clamp(-self.tau_max[k], self.tau_max[k]);
        }
        Ok(())
    }

    /// The state `[z (nq); d (nq); t_last]` (`t_last` NaN before the first call).
    pub fn state(&self) -> Vec<Real> {
        let mut s = Vec::with_capacity(2 * self.z.len() + 1);
        s.extend_from_slice(&self.z);
        s.extend_from_slice(&self.d);
        s.push(self.t_last);
        s
    }

    /// Restores [`PidLaw::state`] (`Error::Shape` for a wrong length, `Error::NonFinite` for a non-finite
    /// integral or rate, `Error::Invalid` for an infinite `t_last`; NaN `t_last` means "no call yet").
    pub fn set_state(&mut self, state: &[Real]) -> Result<()> {
        let n = self.z.len();
        if state.len() != 2 * n + 1 {
            return Err(Error::length("controller state", 2 * n + 1, state.len()));
        }
        crate::error::check_finite("controller state (integral and rate)", &state[..2 * n])?;
        if state[2 * n].is_infinite() {
            return Err(Error::invalid("controller state", "the time of the last call must be finite (or NaN)"));
        }
        self.z.copy_from_slice(&state[..n]);
        self.d.copy_from_slice(&state[n..2 * n]);
        self.t_last = state[2 * n];
        Ok(())
    }
}

/// PID control `u = Kp e + Ki int e dt + Kd e_dot` (see the module documentation for the options).
#[derive(Clone, Debug)]
pub struct Pid {
    pid: PidLaw,
    zeros: Vec<Real>,
}

impl Pid {
    /// PID control of `model` with gains `kp`, `ki`, `kd` (`nq x nq`) and `options` towards `reference`
    /// (`None`: the neutral configuration). Errors as [`PidLaw::new`].
    pub fn new(
        model: Arc<Model>,
        kp: DMat,
        ki: DMat,
        kd: DMat,
        reference: Option<JointReference>,
        options: PidOptions,
    ) -> Result<JointController<Self>> {
        let pid = PidLaw::new(&model, kp, ki, kd, options)?;
        let zeros = vec![0.0; model.nq];
        Ok(JointController::from_parts(JointLoop::new(model, reference)?, Pid { pid, zeros }))
    }
    /// The PID law (gains, options, integral).
    pub fn pid(&self) -> &PidLaw {
        &self.pid
    }
    /// `Ki` (`nq x nq`).
    pub fn ki(&self) -> &DMat {
        self.pid.ki()
    }
    /// The integral `z = int e dt` (`nq`, rad s).
    pub fn integral(&self) -> &[Real] {
        self.pid.integral()
    }
}

impl JointLaw for Pid {
    const NAME: &'static str = "PID";

    fn torque(&mut self, lp: &mut JointLoop, input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()> {
        // u = Kp e + Ki z + Kd d
        self.pid.step(input.t, &lp.e, &lp.e_dot, &self.zeros, tau)
    }
    fn reset(&mut self) {
        self.pid.reset();
    }
    fn state(&self) -> Vec<Real> {
        self.pid.state()
    }
    fn set_state(&mut self, state: &[Real]) -> Result<()> {
        self.pid.set_state(state)
    }
}
