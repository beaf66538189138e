//! Model-based joint-space laws (course notes, "Inverse dynamics" and "Joint space computed torque
//! control"; Siciliano et al., *Robotics*, sec. 8.5.2-8.5.3).
//!
//! - [`ComputedTorque`] (feedback linearisation): `nu = qdd_d + Kd e_dot + Kp e`,
//!   `u = H_hat(q) nu + h_hat(q, qd)`, computed as one RNEA at `(q, qd, nu)`, which is exactly
//!   `H_hat nu + h_hat`. With the exact model the error obeys `e_ddot + Kd e_dot + Kp e = 0`.
//! - [`InverseDynamicsFeedForward`]: `u = RNEA_hat(q_d, qd_d, qdd_d) + Kp e + Kd e_dot`, the torque of
//!   the reference computed open loop plus PD feedback.

use crate::algo;
use crate::control::joint::{joint_loop_items, pd_shaped_law};
use crate::control::{ControlInput, Controller};
use crate::math::Real;
use crate::Result;

pd_shaped_law! {
    /// Computed-torque control `u = H_hat(q) (qdd_d + Kd e_dot + Kp e) + h_hat(q, qd)` (N m).
    ///
    /// `Kp`, `Kd` are acceleration-level gains (`nq x nq`, 1/s^2 and 1/s): `Kp = omega_n^2`,
    /// `Kd = 2 zeta omega_n` place each joint's error poles (see `armkit.control.gains`).
    struct ComputedTorque;
    /// Computed-torque control of `model` (the `H_hat`, `h_hat` it cancels) with acceleration gains
    /// `kp`, `kd` (`nq x nq`) towards `reference` (`None`: the neutral configuration).
    /// Errors: `Error::Shape` / `NonFinite` / `Invalid` for bad gains or reference.
    fn new;
    kp: "The proportional gain `Kp` (`nq x nq`, 1/s^2).",
    kd: "The derivative gain `Kd` (`nq x nq`, 1/s).",
}

impl Controller for ComputedTorque {
    joint_loop_items!("ComputedTorque", stateless);

    fn compute(&mut self, input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()> {
        self.lp.update(input, tau)?;
        // nu = qdd_d + Kd e_dot + Kp e
        let lp = &mut self.lp;
        lp.scratch.copy_from_slice(&lp.qdd_d);
        self.kd.mul_add(&lp.e_dot, &mut lp.scratch);
        self.kp.mul_add(&lp.e, &mut lp.scratch);
        // u = H_hat(q) nu + h_hat(q, qd): one RNEA with qdd = nu
        let u = algo::inverse_dynamics(&lp.model, &mut lp.data, input.q, input.qd, &lp.scratch, &[]);
        tau.copy_from_slice(u.as_slice());
        Ok(())
    }
}

pd_shaped_law! {
    /// Inverse-dynamics feed-forward plus PD: `u = H_hat(q_d) qdd_d + h_hat(q_d, qd_d) + Kp e + Kd e_dot`.
    ///
    /// `Kp`, `Kd` are torque-level gains (`nq x nq`, N m/rad and N m s/rad), as for [`crate::control::Pd`].
    struct InverseDynamicsFeedForward;
    /// Feed-forward of the believed `model`'s inverse dynamics along `reference` (`None`: the neutral
    /// configuration, i.e. gravity compensation at it) plus PD feedback `kp`, `kd` (`nq x nq`).
    /// Errors as [`ComputedTorque::new`].
    fn new;
    kp: "The proportional gain `Kp` (`nq x nq`).",
    kd: "The derivative gain `Kd` (`nq x nq`).",
}

impl Controller for InverseDynamicsFeedForward {
    joint_loop_items!("InverseDynamicsFeedForward", stateless);

    fn compute(&mut self, input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()> {
        self.lp.update(input, tau)?;
        // u_ff = RNEA_hat(q_d, qd_d, qdd_d), computed open loop from the reference
        let lp = &mut self.lp;
        let u = algo::inverse_dynamics(&lp.model, &mut lp.data, &lp.q_d, &lp.qd_d, &lp.qdd_d, &[]);
        tau.copy_from_slice(u.as_slice());
        // + Kp e + Kd e_dot
        self.kp.mul_add(&lp.e, tau);
        self.kd.mul_add(&lp.e_dot, tau);
        Ok(())
    }
}
