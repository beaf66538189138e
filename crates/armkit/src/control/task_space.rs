//! Task-space motion control of one frame: [`TaskSpacePD`] (Jacobian-transpose PD plus gravity) and
//! [`OperationalSpace`] (Cartesian computed torque with the task inertia), both with the null-space posture
//! task of [`crate::control::task_common::Posture`] for redundant arms.
//!
//! Notation (world reference, rows `[linear; angular]`): `J` the frame Jacobian, `H` the mass matrix,
//! `h = C qd + g`, `Lambda = (J H^-1 J^T)^-1`, `J-bar = H^-1 J^T Lambda`, `e = [p_d - p; e_O]` the pose
//! error in the chosen orientation representation and `e'` its rate (see [`crate::control::orientation`]).

use std::sync::Arc;

use crate::control::task_common::{check_gain, TaskConfig, TaskCore};
use crate::control::{ControlInput, Controller};
use crate::math::{Mat6, Real};
use crate::model::Model;
use crate::Result;

/// The boilerplate of the task-space [`Controller`] implementations (their core is `self.core`).
macro_rules! task_controller_common {
    ($name:literal) => {
        fn name(&self) -> &'static str {
            $name
        }
        fn nq(&self) -> usize {
            self.core.model.nq
        }
        fn reference(&self) -> &[Real] {
            &self.core.reference_buf
        }
        fn error(&self) -> &[Real] {
            self.core.e.as_slice()
        }
        fn box_clone(&self) -> Box<dyn Controller> {
            Box::new(self.clone())
        }
        fn as_any(&self) -> &dyn std::any::Any {
            self
        }
    };
}
pub(crate) use task_controller_common;

/// Jacobian-transpose PD plus gravity (the "Cartesian impedance" of industrial controllers, without task
/// inertia):
///
/// `u = J_s^T W (K_p e + K_d e')_s + g(q) + N^T tau_0`,
///
/// `W` the identity for the world-axes orientation errors and `diag(I, T^-T)` for the Euler angles
/// (analytic Jacobian). The closed loop is a spring-damper on the tool, but its motion is shaped by the
/// configuration-dependent `Lambda`: a step is not followed along a straight line.
/// Gains `6 x 6` (N/m, N m/rad; N s/m, N m s/rad). `reference()` is the pose `[x, y, z, qw, qx, qy, qz]`,
/// `error()` the 6-D pose error.
#[derive(Clone, Debug)]
pub struct TaskSpacePD {
    /// The shared task machinery.
    pub core: TaskCore,
    /// Stiffness `K_p`, 6x6.
    pub kp: Mat6,
    /// Damping `K_d`, 6x6.
    pub kd: Mat6,
}

impl TaskSpacePD {
    /// The law for `model` and `cfg`. Errors: see [`TaskCore::new`]; non-finite gains.
    pub fn new(model: Arc<Model>, cfg: TaskConfig, kp: Mat6, kd: Mat6) -> Result<Self> {
        check_gain("kp", &kp)?;
        check_gain("kd", &kd)?;
        Ok(TaskSpacePD { core: TaskCore::new(model, cfg)?, kp, kd })
    }
}

impl Controller for TaskSpacePD {
    task_controller_common!("TaskSpacePD");

    fn compute(&mut self, input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()> {
        let c = &mut self.core;
        c.bias(input.q, input.qd, false);
        c.kinematics(input.q, input.qd, false);
        let s = c.cfg.reference.eval(input.t);
        c.errors(&s)?;
        let f = c.wrench_to_world(&(self.kp * c.e + self.kd * c.edot));
        tau.copy_from_slice(c.h.as_slice());
        c.add_jt(&f, tau);
        if c.cfg.posture.as_ref().is_some_and(|p| p.projector == crate::control::task_common::Projector::Dynamic) {
            c.task_inertia();
        }
        c.add_posture(input.q, input.qd, tau);
        Ok(())
    }

    fn reset(&mut self) {
        self.core.reset();
    }
}

/// Operational-space control (Cartesian computed torque, Khatib 1987):
///
/// `u = J_s^T Lambda_s (a - Jdot qd)_s + h + N^T tau_0`, `a = x''_d + K_d e' + K_p e` (mapped to world
/// axes, see [`TaskCore::accel_command`]),
///
/// which is the notes' `u = J^T [Lambda (x''_d + K_d e' + K_p e) + mu]` with the Cartesian bias
/// `mu = J-bar^T h - Lambda Jdot qd`, plus the part of `h` in the null space (compensated exactly, so the
/// redundancy does not drift under gravity). With an exact model the task obeys `e'' + K_d e' + K_p e = 0`,
/// decoupled: a step is followed along a straight line. Near singularities `Lambda` is damped (see
/// [`crate::control::task_common::Damping`]; the damping applied is reported).
/// Gains `6 x 6` in 1/s^2 and 1/s.
#[derive(Clone, Debug)]
pub struct OperationalSpace {
    /// The shared task machinery.
    pub core: TaskCore,
    /// `K_p`, 6x6 (1/s^2).
    pub kp: Mat6,
    /// `K_d`, 6x6 (1/s).
    pub kd: Mat6,
}

impl OperationalSpace {
    /// The law for `model` and `cfg`. Errors: see [`TaskCore::new`]; non-finite gains.
    pub fn new(model: Arc<Model>, cfg: TaskConfig, kp: Mat6, kd: Mat6) -> Result<Self> {
        check_gain("kp", &kp)?;
        check_gain("kd", &kd)?;
        Ok(OperationalSpace { core: TaskCore::new(model, cfg)?, kp, kd })
    }
}

impl Controller for OperationalSpace {
    task_controller_common!("OperationalSpace");

    fn compute(&mut self, input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()> {
        let c = &mut self.core;
        c.bias(input.q, input.qd, true);
        c.kinematics_after_bias(input.qd);
        let s = c.cfg.reference.eval(input.t);
        c.errors(&s)?;
        c.task_inertia();
        let a = c.accel_command(&(self.kp * c.e + self.kd * c.edot));
        tau.copy_from_slice(c.h.as_slice());
        c.add_jt_lambda(&a, tau);
        c.add_posture(input.q, input.qd, tau);
        Ok(())
    }

    fn reset(&mut self) {
        self.core.reset();
    }
}
