//! Admittance control ([`Admittance`]) for position-controlled robots: the measured wrench drives a
//! compliant reference, which an inner motion loop tracks.

use std::sync::Arc;

use crate::control::joint::check_output;
use crate::control::task::{check_gain, Bias, Needs, TaskConfig, TaskCore, TaskExtras, TaskLaw, TaskState, WrenchUse};
use crate::control::{ControlInput, Controller, Diagnostics};
use crate::math::{Mat3, Mat6, Real, Vec3, Vec6};
use crate::model::Model;
use crate::spatial::rotation::exp_so3;
use crate::spatial::Se3;
use crate::trajectory::CartesianSample;
use crate::{Error, Result};

/// Admittance control, `M dx'' + D dx' + K dx = F_ext` driving the reference of an inner motion loop.
///
/// The compliant offset `dx = [dp; dtheta]` (world axes; the rotation part a rotation
/// vector, `R_c = exp(dtheta) R_d`) obeys
///
/// `M dx'' + D dx' + K dx = F_ext`
///
/// (`F_ext` the wrench the environment exerts on the tool, world axes, at the frame's origin, from the F/T
/// sensor; integrated semi-implicitly between control instants, `dt` = the time between calls), and the
/// compliant reference `x_c = x_d (+) dx` feeds an inner Cartesian computed-torque loop
/// `u = J^T [Lambda (a - Jdot qd) - F_ext] + h + N^T tau_0`, `a = x''_c + K_d e_c' + K_p e_c`. The
/// `- J^T F_ext` term (on by default, `compensate`) makes the inner loop an ideal position controller that
/// the contact does not deflect, so at rest `x = x_c` and `dx = K^-1 F_ext`. `K`, `D`, `M`: 6x6 SPD for `M`.
#[derive(Clone, Debug)]
pub struct Admittance {
    /// The shared task machinery.
    pub core: TaskCore,
    /// `K` of the admittance.
    pub stiffness: Mat6,
    /// `D` of the admittance.
    pub damping: Mat6,
    /// `M^-1` of the admittance.
    pub inertia_inv: Mat6,
    /// Inner loop `K_p` (1/s^2).
    pub kp: Mat6,
    /// Inner loop `K_d` (1/s).
    pub kd: Mat6,
    /// Whether the inner loop cancels the measured wrench.
    pub compensate: bool,
    /// The compliant offset `dx`.
    pub dx: Vec6,
    /// `dx'`.
    pub dxd: Vec6,
    /// `dx''` of the last call.
    pub dxdd: Vec6,
    /// Time of the last call (NaN before the first).
    pub t_prev: Real,
}

impl Admittance {
    /// The law. Errors: see [`TaskCore::new`]; non-finite gains; an inertia that is not SPD.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        model: Arc<Model>,
        cfg: TaskConfig,
        stiffness: Mat6,
        damping: Mat6,
        inertia: Mat6,
        kp: Mat6,
        kd: Mat6,
        compensate: bool,
    ) -> Result<Self> {
        for (w, k) in
            [("stiffness", &stiffness), ("damping", &damping), ("inertia", &inertia), ("kp", &kp), ("kd", &kd)]
        {
            check_gain(w, k)?;
        }
        let sym = (inertia - inertia.transpose()).abs().max() <= 1e-9 * inertia.abs().max();
        let inertia_inv = match inertia.cholesky() {
            Some(ch) if sym => ch.inverse(),
            _ => return Err(Error::invalid("inertia", "must be symmetric positive definite")),
        };
        Ok(Admittance {
            core: TaskCore::new(model, cfg)?,
            stiffness,
            damping,
            inertia_inv,
            kp,
            kd,
            compensate,
            dx: Vec6::zeros(),
            dxd: Vec6::zeros(),
            dxdd: Vec6::zeros(),
            t_prev: Real::NAN,
        })
    }
}

impl Controller for Admittance {
    fn name(&self) -> &'static str {
        "Admittance"
    }
    fn nq(&self) -> usize {
        self.core.model().nq
    }
    fn needs_ft_sensor(&self) -> bool {
        true
    }
    fn diagnostics(&self) -> Diagnostics<'_> {
        self.core.diagnostics(true, true)
    }

    fn compute(&mut self, input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()> {
        let c = &mut self.core;
        c.evaluate("Admittance", input, Needs { bias: Bias::Full, inertia: true, wrench: WrenchUse::Required })?;
        let mut f = c.state().wrench_ext;
        for r in 0..6 {
            if !c.config().mask[r] {
                f[r] = 0.0;
            }
        }
        // M dx'' = F - D dx' - K dx, semi-implicit Euler over the time since the last call
        self.dxdd = self.inertia_inv * (f - self.damping * self.dxd - self.stiffness * self.dx);
        if self.t_prev.is_finite() && input.t > self.t_prev {
            let dt = input.t - self.t_prev;
            self.dxd += self.dxdd * dt;
            self.dx += self.dxd * dt;
        }
        if !(self.t_prev >= input.t) {
            self.t_prev = input.t;
        }
        let s = displaced_sample(&c.reference_at(input.t), &self.dx, &self.dxd, &self.dxdd);
        c.track(&s)?;
        // u = h + J^T [Lambda (a - Jdot qd) - F_ext], a = x''_c + Kd e_c' + Kp e_c
        let st = c.state();
        let a = c.accel_command(&(self.kp * st.e + self.kd * st.edot));
        c.start_torque(tau);
        c.add_jt_lambda(&a, tau);
        if self.compensate {
            c.add_jt(&(-st.wrench_ext), tau);
        }
        c.add_posture(input.q, input.qd, tau);
        check_output("Admittance", tau)
    }

    fn reset(&mut self) {
        self.core.reset();
        self.dx = Vec6::zeros();
        self.dxd = Vec6::zeros();
        self.dxdd = Vec6::zeros();
        self.t_prev = Real::NAN;
    }

    fn state(&self) -> Vec<Real> {
        let mut s = self.core.filter_state().to_vec();
        s.extend_from_slice(self.dx.as_slice());
        s.extend_from_slice(self.dxd.as_slice());
        s.push(self.t_prev);
        s
    }

    fn set_state(&mut self, state: &[Real]) -> Result<()> {
        let n = TaskCore::STATE_LEN;
        if state.len() != n + 13 {
            return Err(Error::length("controller state", n + 13, state.len()));
        }
        crate::error::check_finite("controller state (compliant offset and rate)", &state[n..n + 12])?;
        if state[n + 12].is_infinite() {
            return Err(Error::invalid("controller state", "the time of the last call must be finite (or NaN)"));
        }
        self.core.set_filter_state(&state[..n])?;
        self.dx.copy_from_slice(&state[n..n + 6]);
        self.dxd.copy_from_slice(&state[n + 6..n + 12]);
        self.t_prev = state[n + 12];
        Ok(())
    }
}

impl TaskLaw for Admittance {
    fn task(&self) -> &TaskState {
        self.core.state()
    }
    fn extras(&self) -> TaskExtras<'_> {
        TaskExtras { offset: Some(&self.dx), ..TaskExtras::default() }
    }
}

/// A sample displaced by a compliant offset: position `p_d + dx_lin`, rotation `exp(dx_ang) R_d` (world
/// axes), twist and acceleration plus `dx'` and `dx''`.
pub fn displaced_sample(s: &CartesianSample, dx: &Vec6, dxd: &Vec6, dxdd: &Vec6) -> CartesianSample {
    let rot: Mat3 = exp_so3(&Vec3::new(dx[3], dx[4], dx[5])) * s.pose.rot;
    let trans = s.pose.trans + Vec3::new(dx[0], dx[1], dx[2]);
    CartesianSample { pose: Se3::new(rot, trans), twist: s.twist + dxd, acc: s.acc + dxdd }
}
