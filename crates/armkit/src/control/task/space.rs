//! Task-space motion control of one frame: [`TaskSpacePD`] (Jacobian-transpose PD plus gravity) and
//! [`OperationalSpace`] (Cartesian computed torque with the task inertia), both with the null-space posture
//! task of [`crate::control::task::Posture`] for redundant arms.
//!
//! Notation (world reference, rows `[linear; angular]`): `J` the frame Jacobian, `H` the mass matrix,
//! `h = C qd + g`, `Lambda = (J H^-1 J^T)^-1`, `J-bar = H^-1 J^T Lambda`, `e = [p_d - p; e_O]` the pose
//! error in the chosen orientation representation and `e'` its rate (see [`crate::control::orientation`]).

use std::sync::Arc;

use crate::control::joint::check_output;
use crate::control::task::{check_gain, Bias, Needs, Projector, TaskConfig, TaskCore, TaskLaw, TaskState, WrenchUse};
use crate::control::{ControlInput, Controller, Diagnostics};
use crate::math::{Mat6, Real};
use crate::model::Model;
use crate::Result;

/// Jacobian-transpose PD plus gravity, `u = J_s^T W (K_p e + K_d e')_s + g(q) + N^T tau_0` (the
/// "Cartesian impedance" of industrial controllers, without task inertia).
///
/// `W` is the identity for the world-axes orientation errors and `diag(I, T^-T)` for the Euler angles
/// (analytic Jacobian). The closed loop is a spring-damper on the tool, but its motion is shaped by the
/// configuration-dependent `Lambda`: a step is not followed along a straight line.
/// Gains `6 x 6` (N/m, N m/rad; N s/m, N m s/rad). The diagnostics' reference is the pose
/// `[x, y, z, qw, qx, qy, qz]`, the error the 6-D pose error.
#[derive(Clone, Debug)]
pub struct TaskSpacePD {
    /// The shared task machinery.
    pub core: TaskCore,
    kp: Mat6,
    kd: Mat6,
}

impl TaskSpacePD {
    /// The law for `model` and `cfg`. Errors: see [`TaskCore::new`]; non-finite gains.
    pub fn new(model: Arc<Model>, cfg: TaskConfig, kp: Mat6, kd: Mat6) -> Result<Self> {
        check_gain("kp", &kp)?;
        check_gain("kd", &kd)?;
        Ok(TaskSpacePD { core: TaskCore::new(model, cfg)?, kp, kd })
    }
    /// Stiffness `K_p`, 6x6.
    pub fn kp(&self) -> &Mat6 {
        &self.kp
    }
    /// Damping `K_d`, 6x6.
    pub fn kd(&self) -> &Mat6 {
        &self.kd
    }
}

impl Controller for TaskSpacePD {
    fn name(&self) -> &'static str {
        "TaskSpacePD"
    }
    fn nq(&self) -> usize {
        self.core.model().nq
    }
    fn compute(&mut self, input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()> {
        let c = &mut self.core;
        // the dynamic posture projector needs Lambda and J-bar
        let inertia = c.config().posture.as_ref().is_some_and(|p| p.projector == Projector::Dynamic);
        c.evaluate("TaskSpacePD", input, Needs { bias: Bias::Gravity, inertia, wrench: WrenchUse::Ignore })?;
        c.track(&c.reference_at(input.t))?;
        // u = g + J^T W (Kp e + Kd e') + N^T tau_0
        let st = c.state();
        let f = c.wrench_to_world(&(self.kp * st.e + self.kd * st.edot));
        c.start_torque(tau);
        c.add_jt(&f, tau);
        c.add_posture(input.q, input.qd, tau);
        check_output(self.name(), tau)
    }
    fn reset(&mut self) {
        self.core.reset();
    }
    fn diagnostics(&self) -> Diagnostics<'_> {
        self.core.diagnostics(self.core.config().posture.is_some(), false)
    }
}

impl TaskLaw for TaskSpacePD {
    fn task(&self) -> &TaskState {
        self.core.state()
    }
}

/// Operational-space control (Cartesian computed torque, Khatib 1987),
/// `u = J_s^T Lambda_s (a - Jdot qd)_s + h + N^T tau_0`, `a = x''_d + K_d e' + K_p e`.
///
/// `a` is mapped to world axes (see [`TaskCore::accel_command`]). This is the notes'
/// `u = J^T [Lambda (x''_d + K_d e' + K_p e) + mu]` with the Cartesian bias `mu = J-bar^T h - Lambda Jdot qd`,
/// plus the part of `h` in the null space (compensated exactly, so the redundancy does not drift under
/// gravity). With an exact model the task obeys `e'' + K_d e' + K_p e = 0`, decoupled: a step is followed
/// along a straight line. Near singularities `Lambda` is damped (see [`crate::control::Damping`]; the
/// damping applied is reported). Gains `6 x 6` in 1/s^2 and 1/s.
#[derive(Clone, Debug)]
pub struct OperationalSpace {
    /// The shared task machinery.
    pub core: TaskCore,
    kp: Mat6,
    kd: Mat6,
}

impl OperationalSpace {
    /// The law for `model` and `cfg`. Errors: see [`TaskCore::new`]; non-finite gains.
    pub fn new(model: Arc<Model>, cfg: TaskConfig, kp: Mat6, kd: Mat6) -> Result<Self> {
        check_gain("kp", &kp)?;
        check_gain("kd", &kd)?;
        Ok(OperationalSpace { core: TaskCore::new(model, cfg)?, kp, kd })
    }
    /// `K_p`, 6x6 (1/s^2).
    pub fn kp(&self) -> &Mat6 {
        &self.kp
    }
    /// `K_d`, 6x6 (1/s).
    pub fn kd(&self) -> &Mat6 {
        &self.kd
    }
}

impl Controller for OperationalSpace {
    fn name(&self) -> &'static str {
        "OperationalSpace"
    }
    fn nq(&self) -> usize {
        self.core.model().nq
    }
    fn compute(&mut self, input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()> {
        let c = &mut self.core;
        c.evaluate("OperationalSpace", input, Needs { bias: Bias::Full, inertia: true, wrench: WrenchUse::Ignore })?;
        c.track(&c.reference_at(input.t))?;
        // u = h + J^T Lambda (a - Jdot qd) + N^T tau_0, a = x''_d + Kd e' + Kp e
        let st = c.state();
        let a = c.accel_command(&(self.kp * st.e + self.kd * st.edot));
        c.start_torque(tau);
        c.add_jt_lambda(&a, tau);
        c.add_posture(input.q, input.qd, tau);
        check_output(self.name(), tau)
    }
    fn reset(&mut self) {
        self.core.reset();
    }
    fn diagnostics(&self) -> Diagnostics<'_> {
        self.core.diagnostics(true, false)
    }
}

impl TaskLaw for OperationalSpace {
    fn task(&self) -> &TaskState {
        self.core.state()
    }
}
