//! Model-based joint-space laws (course notes, "Inverse dynamics" and "Joint space computed torque
//! control"; Siciliano et al., *Robotics*, sec. 8.5.2-8.5.3).
//!
//! - [`ComputedTorque`] (feedback linearisation): `nu = qdd_d + Kd e_dot + Kp e`,
//!   `u = H_hat(q) nu + h_hat(q, qd) + tau_f(qd)`, computed as one RNEA at `(q, qd, nu)`, which is exactly
//!   `H_hat nu + h_hat`, plus the believed friction `tau_f = D qd + F_c tanh(qd / v_s)`
//!   ([`crate::control::add_friction_compensation`]). With the exact model the error obeys
//!   `e_ddot + Kd e_dot + Kp e = 0`.
//! - [`InverseDynamicsFeedForward`]: `u = RNEA_hat(q_d, qd_d, qdd_d) + tau_f(qd_d) + Kp e + Kd e_dot`, the
//!   torque of the reference computed open loop plus PD feedback.

use std::sync::Arc;

use crate::algo;
use crate::control::joint::{Gain, JointController, JointLaw, JointLoop};
use crate::control::{add_friction_compensation, ControlInput, JointReference};
use crate::math::{DMat, Real};
use crate::{Model, Result};

/// Computed-torque control `u = H_hat(q) (qdd_d + Kd e_dot + Kp e) + h_hat(q, qd) + tau_f(qd)` (N m), with
/// the believed friction `tau_f = D qd + F_c tanh(qd / v_s)` (zero for a frictionless model).
///
/// `Kp`, `Kd` are acceleration-level gains (`nq x nq`, 1/s^2 and 1/s): `Kp = omega_n^2`,
/// `Kd = 2 zeta omega_n` place each joint's error poles (see `armkit.control.gains`).
#[derive(Clone, Debug)]
pub struct ComputedTorque {
    kp: Gain,
    kd: Gain,
}

impl ComputedTorque {
    /// Computed-torque control of `model` (the `H_hat`, `h_hat` it cancels) with acceleration gains
    /// `kp`, `kd` (`nq x nq`) towards `reference` (`None`: the neutral configuration).
    /// Errors: `Error::Shape` / `NonFinite` / `Invalid` for bad gains or reference.
    pub fn new(
        model: Arc<Model>,
        kp: DMat,
        kd: DMat,
        reference: Option<JointReference>,
    ) -> Result<JointController<Self>> {
        let nq = model.nq;
        let law = ComputedTorque { kp: Gain::new("kp", kp, nq)?, kd: Gain::new("kd", kd, nq)? };
        Ok(JointController::from_parts(JointLoop::new(model, reference)?, law))
    }
    /// The proportional gain `Kp` (`nq x nq`, 1/s^2).
    pub fn kp(&self) -> &DMat {
        self.kp.matrix()
    }
    /// The derivative gain `Kd` (`nq x nq`, 1/s).
    pub fn kd(&self) -> &DMat {
        self.kd.matrix()
    }
}

impl JointLaw for ComputedTorque {
    const NAME: &'static str = "ComputedTorque";

    fn torque(&mut self, lp: &mut JointLoop, input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()> {
        // nu = qdd_d + Kd e_dot + Kp e
        lp.scratch.copy_from_slice(&lp.qdd_d);
        self.kd.mul_add(&lp.e_dot, &mut lp.scratch);
        self.kp.mul_add(&lp.e, &mut lp.scratch);
        // u = H_hat(q) nu + h_hat(q, qd): one RNEA with qdd = nu
        let u = algo::inverse_dynamics(&lp.model, &mut lp.data, input.q, input.qd, &lp.scratch, &[]);
        tau.copy_from_slice(u.as_slice());
        // + tau_f(qd) = D qd + F_c tanh(qd / v_s)
        add_friction_compensation(&lp.model, input.qd, tau);
        Ok(())
    }
}

/// Inverse-dynamics feed-forward plus PD:
/// `u = H_hat(q_d) qdd_d + h_hat(q_d, qd_d) + tau_f(qd_d) + Kp e + Kd e_dot`, with the believed friction
/// `tau_f = D qd + F_c tanh(qd / v_s)` at the reference velocity (zero for a frictionless model).
///
/// `Kp`, `Kd` are torque-level gains (`nq x nq`, N m/rad and N m s/rad), as for [`crate::control::Pd`].
#[derive(Clone, Debug)]
pub struct InverseDynamicsFeedForward {
    kp: Gain,
    kd: Gain,
}

impl InverseDynamicsFeedForward {
    /// Feed-forward of the believed `model`'s inverse dynamics along `reference` (`None`: the neutral
    /// configuration, i.e. gravity compensation at it) plus PD feedback `kp`, `kd` (`nq x nq`).
    /// Errors as [`ComputedTorque::new`].
    pub fn new(
        model: Arc<Model>,
        kp: DMat,
        kd: DMat,
        reference: Option<JointReference>,
    ) -> Result<JointController<Self>> {
        let nq = model.nq;
        let law = InverseDynamicsFeedForward { kp: Gain::new("kp", kp, nq)?, kd: Gain::new("kd", kd, nq)? };
        Ok(JointController::from_parts(JointLoop::new(model, reference)?, law))
    }
    /// The proportional gain `Kp` (`nq x nq`).
    pub fn kp(&self) -> &DMat {
        self.kp.matrix()
    }
    /// The derivative gain `Kd` (`nq x nq`).
    pub fn kd(&self) -> &DMat {
        self.kd.matrix()
    }
}

impl JointLaw for InverseDynamicsFeedForward {
    const NAME: &'static str = "InverseDynamicsFeedForward";

    fn torque(&mut self, lp: &mut JointLoop, _input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()> {
        // u_ff = RNEA_hat(q_d, qd_d, qdd_d) + tau_f(qd_d), computed open loop from the reference
        let u = algo::inverse_dynamics(&lp.model, &mut lp.data, &lp.q_d, &lp.qd_d, &lp.qdd_d, &[]);
        tau.copy_from_slice(u.as_slice());
        add_friction_compensation(&lp.model, &lp.qd_d, tau);
        // + Kp e + Kd e_dot
        self.kp.mul_add(&lp.e, tau);
        self.kd.mul_add(&lp.e_dot, tau);
        Ok(())
    }
}
