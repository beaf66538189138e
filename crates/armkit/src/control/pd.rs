//! PD control and PD control with gravity compensation (course notes, "PD control" and "PD + gravity
//! compensation"; Siciliano et al., *Robotics*, sec. 8.5.2).
//!
//! - [`Pd`]: `u = Kp (q_d - q) + Kd (qd_d - qd)`. With a constant reference the robot settles where
//!   `g(q) = Kp (q_d - q)` (a steady-state error, see [`crate::control::pd_equilibrium`]).
//! - [`PdGravity`]: `u = Kp e + Kd e_dot + g_hat(q)`, which settles at `q_d` when `g_hat = g`.

use crate::algo;
use crate::control::joint::{joint_loop_items, pd_shaped_law};
use crate::control::{ControlInput, Controller};
use crate::math::Real;
use crate::Result;

pd_shaped_law! {
    /// PD control `u = Kp (q_d - q) + Kd (qd_d - qd)` (N m; gains `nq x nq`, N m/rad and N m s/rad).
    struct Pd;
    /// PD control of `model` with gains `kp`, `kd` (`nq x nq`, finite, diagonal `>= 0`) towards
    /// `reference` (`None`: the neutral configuration). Errors: `Error::Shape` / `NonFinite` / `Invalid`.
    fn new;
    kp: "The proportional gain `Kp` (`nq x nq`).",
    kd: "The derivative gain `Kd` (`nq x nq`).",
}

impl Controller for Pd {
    joint_loop_items!("PD", stateless);

    fn compute(&mut self, input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()> {
        self.lp.update(input, tau)?;
        // u = Kp e + Kd e_dot
        tau.fill(0.0);
        self.kp.mul_add(&self.lp.e, tau);
        self.kd.mul_add(&self.lp.e_dot, tau);
        Ok(())
    }
}

pd_shaped_law! {
    /// PD control with gravity compensation `u = Kp e + Kd e_dot + g_hat(q)` (`g_hat` from the believed model).
    struct PdGravity;
    /// PD + gravity control of `model` (the `g_hat` it compensates) with gains `kp`, `kd` (`nq x nq`)
    /// towards `reference` (`None`: the neutral configuration). Errors as [`Pd::new`].
    fn new;
    kp: "The proportional gain `Kp` (`nq x nq`).",
    kd: "The derivative gain `Kd` (`nq x nq`).",
}

impl Controller for PdGravity {
    joint_loop_items!("PDGravity", stateless);

    fn compute(&mut self, input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()> {
        self.lp.update(input, tau)?;
        // u = g_hat(q) + Kp e + Kd e_dot
        let g = algo::gravity_torques(&self.lp.model, &mut self.lp.data, input.q);
        tau.copy_from_slice(g.as_slice());
        self.kp.mul_add(&self.lp.e, tau);
        self.kd.mul_add(&self.lp.e_dot, tau);
        Ok(())
    }
}
