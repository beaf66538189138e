//! Independent joint control (course notes, "Decentralized control"; Siciliano et al., *Robotics*,
//! sec. 8.3-8.4): each joint is a single-input system of constant inertia `J_k = H_kk(q_nominal)`
//! (armature included) driven by its own PD/PID, the coupling torques of the other joints acting on it
//! as disturbances. The gains are designed per joint from `J_k` (see
//! [`crate::control::gains::second_order_gains`]), with optional feed-forward of the reference's
//! acceleration `J_k qdd_d,k` and velocity `F_k qd_d,k` (`F_k` the joint's viscous damping):
//!
//! `u_k = [J_k qdd_d,k] + [F_k qd_d,k] + Kp_k e_k + Ki_k int e_k dt + Kd_k e_dot_k`.

use std::sync::Arc;

use crate::control::joint::gains::{reflected_inertia, second_order_gains};
use crate::control::joint::pid::{PidLaw, PidOptions};
use crate::control::joint::{check_positive, JointController, JointLaw, JointLoop};
use crate::control::{ControlInput, JointReference};
use crate::math::{DMat, DVec, Real};
use crate::{Error, Model, Result};

/// Per-joint gains of [`Decentralized`] (each `nq`, `>= 0`).
#[derive(Clone, Debug, PartialEq)]
pub struct JointGains {
    /// `Kp_k` (N m/rad).
    pub kp: Vec<Real>,
    /// `Kd_k` (N m s/rad).
    pub kd: Vec<Real>,
    /// `Ki_k` (N m/(rad s)); zeros for PD.
    pub ki: Vec<Real>,
}

impl JointGains {
    /// Gains placing each joint's poles at `omega_n` (rad/s) with damping `zeta` for the inertias
    /// `inertia` (all `nq`): `Kp = J omega_n^2`, `Kd = 2 J zeta omega_n`, `Ki = 0`.
    pub fn design(inertia: &[Real], omega_n: &[Real], zeta: &[Real]) -> Result<Self> {
        let nq = inertia.len();
        check_positive("omega_n", omega_n, nq, false)?;
        check_positive("zeta", zeta, nq, true)?;
        let (kp, kd) = (0..nq).map(|k| second_order_gains(omega_n[k], zeta[k], inertia[k])).unzip();
        Ok(JointGains { kp, kd, ki: vec![0.0; nq] })
    }
}

/// Independent joint PD/PID control with per-joint gains and feed-forward (module documentation).
#[derive(Clone, Debug)]
pub struct Decentralized {
    pid: PidLaw,
    inertia: Vec<Real>,
    damping: Vec<Real>,
    velocity_ff: bool,
    acceleration_ff: bool,
    ff: Vec<Real>,
}

impl Decentralized {
    /// Independent joint control of `model`: per-joint `gains`, the reflected inertias taken at
    /// `q_nominal` (`None`: the reference at `t = 0`), feed-forward of the reference velocity and/or
    /// acceleration, PID `options` (anti-windup, limits, filter). Errors: bad gains, options or
    /// configuration (`Error::Shape`, `NonFinite`, `Invalid`).
    pub fn new(
        model: Arc<Model>,
        gains: JointGains,
        reference: Option<JointReference>,
        q_nominal: Option<&[Real]>,
        velocity_ff: bool,
        acceleration_ff: bool,
        options: PidOptions,
    ) -> Result<JointController<Self>> {
        let nq = model.nq;
        check_positive("kp", &gains.kp, nq, true)?;
        check_positive("kd", &gains.kd, nq, true)?;
        check_positive("ki", &gains.ki, nq, true)?;
        let lp = JointLoop::new(model, reference)?;
        let inertia = match q_nominal {
            Some(q) => reflected_inertia(&lp.model, q)?,
            None => reflected_inertia(&lp.model, &lp.q_d)?,
        };
        let diag = |v: &[Real]| DMat::from_diagonal(&DVec::from_column_slice(v));
        let pid = PidLaw::new(&lp.model, diag(&gains.kp), diag(&gains.ki), diag(&gains.kd), options)?;
        if lp.model.damping.len() != nq {
            return Err(Error::length("model damping", nq, lp.model.damping.len()));
        }
        let damping = lp.model.damping.clone();
        let law = Decentralized { pid, inertia, damping, velocity_ff, acceleration_ff, ff: vec![0.0; nq] };
        Ok(JointController::from_parts(lp, law))
    }

    /// The reflected inertias `J_k = H_kk(q_nominal)` (`nq`).
    pub fn inertia(&self) -> &[Real] {
        &self.inertia
    }
    /// The PID law (gains as diagonal matrices, options, integral).
    pub fn pid(&self) -> &PidLaw {
        &self.pid
    }
    /// `Ki` (`nq x nq`, diagonal).
    pub fn ki(&self) -> &DMat {
        self.pid.ki()
    }
}

impl JointLaw for Decentralized {
    const NAME: &'static str = "Decentralized";

    fn torque(&mut self, lp: &mut JointLoop, input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()> {
        // u_ff,k = J_k qdd_d,k + F_k qd_d,k (each optional)
        for k in 0..self.ff.len() {
            let mut u = 0.0;
            if self.acceleration_ff {
                u += self.inertia[k] * lp.qdd_d[k];
            }
            if self.velocity_ff {
                u += self.damping[k] * lp.qd_d[k];
            }
            self.ff[k] = u;
        }
        // u = u_ff + Kp e + Ki z + Kd d
        self.pid.step(input.t, &lp.e, &lp.e_dot, &self.ff, tau)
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
