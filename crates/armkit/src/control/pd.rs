//! PD control and PD control with gravity compensation (course notes, "PD control" and "PD + gravity
//! compensation"; Siciliano et al., *Robotics*, sec. 8.5.2).
//!
//! - [`Pd`]: `u = Kp (q_d - q) + Kd (qd_d - qd)`. With a constant reference the robot settles where
//!   `g(q) = Kp (q_d - q)` (a steady-state error, see [`crate::control::pd_equilibrium`]).
//! - [`PdGravity`]: `u = Kp e + Kd e_dot + g_hat(q)`, which settles at `q_d` when `g_hat = g`.

use std::sync::Arc;

use crate::algo;
use crate::control::joint::{Gain, JointLoop};
use crate::control::{ControlInput, Controller, JointReference};
use crate::math::{DMat, Real};
use crate::{Model, Result};

/// The common trait items of a joint-space law holding its [`JointLoop`] in `self.lp`.
macro_rules! joint_loop_items {
    ($name:literal) => {
        fn name(&self) -> &'static str {
            $name
        }
        fn nq(&self) -> usize {
            self.lp.nq()
        }
        fn reference(&self) -> &[Real] {
            &self.lp.q_d
        }
        fn error(&self) -> &[Real] {
            &self.lp.e
        }
        fn box_clone(&self) -> Box<dyn Controller> {
            Box::new(self.clone())
        }
        fn as_any(&self) -> &dyn std::any::Any {
            self
        }
    };
}
pub(crate) use joint_loop_items;

/// PD control `u = Kp (q_d - q) + Kd (qd_d - qd)` (N m; gains `nq x nq`, N m/rad and N m s/rad).
#[derive(Clone, Debug)]
pub struct Pd {
    lp: JointLoop,
    kp: Gain,
    kd: Gain,
}

impl Pd {
    /// PD control of `model` with gains `kp`, `kd` (`nq x nq`, finite, diagonal `>= 0`) towards
    /// `reference` (`None`: the neutral configuration). Errors: `Error::Shape` / `NonFinite` / `Invalid`.
    pub fn new(model: Arc<Model>, kp: DMat, kd: DMat, reference: Option<JointReference>) -> Result<Self> {
        let nq = model.nq;
        let (kp, kd) = (Gain::new("kp", kp, nq)?, Gain::new("kd", kd, nq)?);
        Ok(Pd { lp: JointLoop::new(model, reference)?, kp, kd })
    }
    /// The proportional gain `Kp` (`nq x nq`).
    pub fn kp(&self) -> &DMat {
        self.kp.matrix()
    }
    /// The derivative gain `Kd` (`nq x nq`).
    pub fn kd(&self) -> &DMat {
        self.kd.matrix()
    }
    /// The model the controller believes.
    pub fn model(&self) -> &Arc<Model> {
        &self.lp.model
    }
}

impl Controller for Pd {
    joint_loop_items!("PD");

    fn compute(&mut self, input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()> {
        self.lp.update(input, tau)?;
        // u = Kp e + Kd e_dot
        tau.fill(0.0);
        self.kp.mul_add(&self.lp.e, tau);
        self.kd.mul_add(&self.lp.e_dot, tau);
        Ok(())
    }

    fn reset(&mut self) {}
}

/// PD control with gravity compensation `u = Kp e + Kd e_dot + g_hat(q)` (`g_hat` from the believed model).
#[derive(Clone, Debug)]
pub struct PdGravity {
    lp: JointLoop,
    kp: Gain,
    kd: Gain,
}

impl PdGravity {
    /// PD + gravity control of `model` (the `g_hat` it compensates) with gains `kp`, `kd` (`nq x nq`)
    /// towards `reference` (`None`: the neutral configuration). Errors as [`Pd::new`].
    pub fn new(model: Arc<Model>, kp: DMat, kd: DMat, reference: Option<JointReference>) -> Result<Self> {
        let nq = model.nq;
        let (kp, kd) = (Gain::new("kp", kp, nq)?, Gain::new("kd", kd, nq)?);
        Ok(PdGravity { lp: JointLoop::new(model, reference)?, kp, kd })
    }
    /// The proportional gain `Kp` (`nq x nq`).
    pub fn kp(&self) -> &DMat {
        self.kp.matrix()
    }
    /// The derivative gain `Kd` (`nq x nq`).
    pub fn kd(&self) -> &DMat {
        self.kd.matrix()
    }
    /// The model the controller believes.
    pub fn model(&self) -> &Arc<Model> {
        &self.lp.model
    }
}

impl Controller for PdGravity {
    joint_loop_items!("PDGravity");

    fn compute(&mut self, input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()> {
        self.lp.update(input, tau)?;
        // u = g_hat(q) + Kp e + Kd e_dot
        let g = algo::gravity_torques(&self.lp.model, &mut self.lp.data, input.q);
        tau.copy_from_slice(g.as_slice());
        self.kp.mul_add(&self.lp.e, tau);
        self.kd.mul_add(&self.lp.e_dot, tau);
        Ok(())
    }

    fn reset(&mut self) {}
}
