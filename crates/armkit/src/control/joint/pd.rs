//! PD control and PD control with gravity compensation (course notes, "PD control" and "PD + gravity
//! compensation"; Siciliano et al., *Robotics*, sec. 8.5.2).
//!
//! - [`Pd`]: `u = Kp (q_d - q) + Kd (qd_d - qd)`. With a constant reference the robot settles where
//!   `g(q) = Kp (q_d - q)` (a steady-state error, see [`crate::control::pd_equilibrium`]).
//! - [`PdGravity`]: `u = Kp e + Kd e_dot + g_hat(q) + tau_f(qd)`, which settles at `q_d` when `g_hat = g`
//!   (`tau_f` the believed friction, [`crate::control::add_friction_compensation`]).

use std::sync::Arc;

use crate::algo;
use crate::control::joint::{Gain, JointController, JointLaw, JointLoop};
use crate::control::{add_friction_compensation, ControlInput, JointReference};
use crate::math::{DMat, Real};
use crate::{Model, Result};

/// PD control `u = Kp (q_d - q) + Kd (qd_d - qd)` (N m; gains `nq x nq`, N m/rad and N m s/rad).
#[derive(Clone, Debug)]
pub struct Pd {
    kp: Gain,
    kd: Gain,
}

impl Pd {
    /// PD control of `model` with gains `kp`, `kd` (`nq x nq`, finite, diagonal `>= 0`) towards
    /// `reference` (`None`: the neutral configuration). Errors: `Error::Shape` / `NonFinite` / `Invalid`.
    pub fn new(
        model: Arc<Model>,
        kp: DMat,
        kd: DMat,
        reference: Option<JointReference>,
    ) -> Result<JointController<Self>> {
        let nq = model.nq;
        let law = Pd { kp: Gain::new("kp", kp, nq)?, kd: Gain::new("kd", kd, nq)? };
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

impl JointLaw for Pd {
    const NAME: &'static str = "PD";

    fn torque(&mut self, lp: &mut JointLoop, _input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()> {
        // u = Kp e + Kd e_dot
        tau.fill(0.0);
        self.kp.mul_add(&lp.e, tau);
        self.kd.mul_add(&lp.e_dot, tau);
        Ok(())
    }
}

/// PD control with gravity compensation `u = Kp e + Kd e_dot + g_hat(q) + tau_f(qd)` (`g_hat` and the
/// friction `tau_f = D qd + F_c tanh(qd / v_s)` from the believed model, see
/// [`crate::control::add_friction_compensation`]).
#[derive(Clone, Debug)]
pub struct PdGravity {
    kp: Gain,
    kd: Gain,
}

impl PdGravity {
    /// PD + gravity control of `model` (the `g_hat` it compensates) with gains `kp`, `kd` (`nq x nq`)
    /// towards `reference` (`None`: the neutral configuration). Errors as [`Pd::new`].
    pub fn new(
        model: Arc<Model>,
        kp: DMat,
        kd: DMat,
        reference: Option<JointReference>,
    ) -> Result<JointController<Self>> {
        let nq = model.nq;
        let law = PdGravity { kp: Gain::new("kp", kp, nq)?, kd: Gain::new("kd", kd, nq)? };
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

impl JointLaw for PdGravity {
    const NAME: &'static str = "PDGravity";

    fn torque(&mut self, lp: &mut JointLoop, input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()> {
        // u = g_hat(q) + tau_f(qd) + Kp e + Kd e_dot
        let g = algo::gravity_torques(&lp.model, &mut lp.data, input.q);
        tau.copy_from_slice(g.as_slice());
        add_friction_compensation(&lp.model, input.qd, tau);
        self.kp.mul_add(&lp.e, tau);
        self.kd.mul_add(&lp.e_dot, tau);
        Ok(())
    }
}
