//! Cartesian impedance control ([`Impedance`]): the tool behaves as a mass-spring-damper
//! `M_d e'' + D e' + K e = -F_ext` around its reference (Hogan 1985; Siciliano et al. 2009, sec. 9.3).

use std::sync::Arc;

use crate::control::joint::check_output;
use crate::control::task::{check_gain, Bias, Needs, TaskConfig, TaskCore, TaskLaw, TaskState, WrenchUse};
use crate::control::{ControlInput, Controller, Diagnostics};
use crate::math::{Mat6, Real, Vec6};
use crate::model::Model;
use crate::{Error, Result};

/// Impedance control, the tool as `M_d e'' + D e' + K e = -F_ext`, with or without force feedback.
///
/// With `e = x_d - x` (pose error, see [`crate::control::orientation`]) and `F_ext` the wrench the
/// environment exerts on the tool (world axes, at the frame's origin; from the F/T sensor):
///
/// - **with a desired inertia** `M_d` (apparent-inertia shaping, needs the sensor): the target is
///   `M_d (x'' - x''_d) = K e + D e' + F_ext`, realised by
///   `u = J^T [Lambda (a - Jdot qd) - F_ext] + h + N^T tau_0`, `a = x''_d + M_d^-1 (K e + D e' + F_ext)`;
/// - **without** (`inertia = None`, `M_d = Lambda(q)`, no force measurement needed):
///   `u = J^T [Lambda (x''_d - Jdot qd) + W (K e + D e')] + h + N^T tau_0`.
///
/// In both, at rest against an environment `F_ext = -K e`: with a spring environment of stiffness `k_e`
/// the contact force is `k k_e / (k + k_e)` times the reference's penetration. `K`, `D` are 6x6 (N/m,
/// N m/rad; N s/m, N m s/rad), `M_d` 6x6 (kg, kg m^2), symmetric positive definite.
#[derive(Clone, Debug)]
pub struct Impedance {
    /// The shared task machinery.
    pub core: TaskCore,
    /// Stiffness `K`.
    pub stiffness: Mat6,
    /// Damping `D`.
    pub damping: Mat6,
    /// The desired inertia `M_d` (None: `Lambda`).
    pub inertia: Option<Mat6>,
    /// `M_d^-1` (zero without `M_d`).
    pub inertia_inv: Mat6,
}

impl Impedance {
    /// The law for `model` and `cfg`. Errors: see [`TaskCore::new`]; non-finite gains; an inertia that is
    /// not symmetric positive definite.
    pub fn new(
        model: Arc<Model>,
        cfg: TaskConfig,
        stiffness: Mat6,
        damping: Mat6,
        inertia: Option<Mat6>,
    ) -> Result<Self> {
        check_gain("stiffness", &stiffness)?;
        check_gain("damping", &damping)?;
        let inertia_inv = match &inertia {
            Some(m) => {
                check_gain("inertia", m)?;
                let sym = (m - m.transpose()).abs().max() <= 1e-9 * m.abs().max();
                match m.cholesky() {
                    Some(ch) if sym => ch.inverse(),
                    _ => return Err(Error::invalid("inertia", "must be symmetric positive definite")),
                }
            }
            None => Mat6::zeros(),
        };
        Ok(Impedance { core: TaskCore::new(model, cfg)?, stiffness, damping, inertia, inertia_inv })
    }
}

impl Controller for Impedance {
    fn name(&self) -> &'static str {
        "Impedance"
    }
    fn nq(&self) -> usize {
        self.core.model().nq
    }
    fn needs_ft_sensor(&self) -> bool {
        self.inertia.is_some()
    }
    fn diagnostics(&self) -> Diagnostics<'_> {
        self.core.diagnostics(true, true)
    }

    fn compute(&mut self, input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()> {
        let c = &mut self.core;
        let wrench = if self.inertia.is_some() { WrenchUse::Required } else { WrenchUse::Optional };
        let needs = Needs { bias: Bias::Full, inertia: true, wrench };
        c.evaluate("Impedance", input, needs).map_err(|e| match e {
            Error::Invalid { what, .. } if what == "Impedance" && self.inertia.is_some() => Error::invalid(
                "Impedance",
                "a desired inertia needs a force/torque sensor reading (mount one, or use inertia=None)",
            ),
            e => e,
        })?;
        c.track(&c.reference_at(input.t))?;
        let st = c.state();
        c.start_torque(tau);
        let spring = self.stiffness * st.e + self.damping * st.edot;
        if self.inertia.is_some() {
            // u = h + J^T [Lambda (a - Jdot qd) - F_ext], a = x''_d + M_d^-1 (K e + D e' + F_ext)
            let fe = c.wrench_to_error_space(&st.wrench_ext);
            let a = c.accel_command(&(self.inertia_inv * (spring + fe)));
            c.add_jt_lambda(&a, tau);
            c.add_jt(&(-st.wrench_ext), tau);
        } else {
            // u = h + J^T [Lambda (x''_d - Jdot qd) + W (K e + D e')]
            let a = c.accel_command(&Vec6::zeros());
            c.add_jt_lambda(&a, tau);
            c.add_jt(&c.wrench_to_world(&spring), tau);
        }
        c.add_posture(input.q, input.qd, tau);
        check_output("Impedance", tau)
    }

    fn reset(&mut self) {
        self.core.reset();
    }

    fn state(&self) -> Vec<Real> {
        self.core.filter_state().to_vec()
    }

    fn set_state(&mut self, state: &[Real]) -> Result<()> {
        self.core.set_filter_state(state)
    }
}

impl TaskLaw for Impedance {
    fn task(&self) -> &TaskState {
        self.core.state()
    }
}
