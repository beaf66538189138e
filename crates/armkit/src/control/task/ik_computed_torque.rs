//! Second-order inverse kinematics plus joint computed torque ([`IKComputedTorque`]).

use std::sync::Arc;

use crate::control::joint::check_output;
use crate::control::task::{check_gain, Bias, Needs, Projector, TaskConfig, TaskCore, TaskLaw, TaskState, WrenchUse};
use crate::control::{ControlInput, Controller, Diagnostics};
use crate::math::{DMat, DVec, Mat6, Real, Vec6};
use crate::model::Model;
use crate::Result;

/// Inverse kinematics at the acceleration level, then joint-space computed torque:
/// `qdd_d = J^# (a - Jdot qd) + (I - J^# J) qdd_0`, `a = x''_d + K_d e' + K_p e`, `u = H qdd_d + h`.
///
/// With the dynamic projector `H` and `h` are at hand (`h` from the RNEA at `qdd = 0` that also gives
/// `Jdot qd`, `H` from the task inertia); with the kinematic one, `u` is one RNEA. `J^#` is the
/// dynamically consistent inverse `J-bar = H^-1 J^T Lambda` (`projector = Dynamic`, the default) or the
/// pseudo-inverse `J^+ = J^T (J J^T)^-1` (`Kinematic`), both damped near singularities, and
/// `qdd_0 = K_p0 (q_0 - q) - K_d0 qd` the posture acceleration (posture gains in 1/s^2 and 1/s here).
/// With an exact model `J qdd = a - Jdot qd` and the task error obeys `e'' + K_d e' + K_p e = 0`.
#[derive(Clone, Debug)]
pub struct IKComputedTorque {
    /// The shared task machinery.
    pub core: TaskCore,
    kp: Mat6,
    kd: Mat6,
    /// `J^#`, `nq x 6` (first `m` columns).
    pinv: DMat,
    /// `qdd_d`, `nq`.
    qdd: DVec,
}

impl IKComputedTorque {
    /// The law for `model` and `cfg`. Errors: see [`TaskCore::new`]; non-finite gains.
    pub fn new(model: Arc<Model>, cfg: TaskConfig, kp: Mat6, kd: Mat6) -> Result<Self> {
        check_gain("kp", &kp)?;
        check_gain("kd", &kd)?;
        let nq = model.nq;
        Ok(IKComputedTorque {
            core: TaskCore::new(model, cfg)?,
            kp,
            kd,
            pinv: DMat::zeros(nq, 6),
            qdd: DVec::zeros(nq),
        })
    }

    /// The joint acceleration `qdd_d` of the last call (`nq`).
    pub fn acceleration(&self) -> &DVec {
        &self.qdd
    }
}

impl Controller for IKComputedTorque {
    fn name(&self) -> &'static str {
        "IKComputedTorque"
    }
    fn nq(&self) -> usize {
        self.core.model().nq
    }
    fn compute(&mut self, input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()> {
        let (q, qd) = (input.q, input.qd);
        let c = &mut self.core;
        let projector = c.projector();
        let nq = c.model().nq;
        let needs = match projector {
            Projector::Dynamic => Needs { bias: Bias::Full, inertia: true, wrench: WrenchUse::Ignore },
            Projector::Kinematic => Needs { bias: Bias::None, inertia: false, wrench: WrenchUse::Ignore },
        };
        c.evaluate("IKComputedTorque", input, needs)?;
        c.track(&c.reference_at(input.t))?;
        let st = c.state();
        let a = c.accel_command(&(self.kp * st.e + self.kd * st.edot));
        let m = st.m;
        // J^#: J-bar, or J^+ = J_s^T (J_s J_s^T)^-1 (damped)
        match projector {
            Projector::Dynamic => self.pinv.copy_from(&st.jbar),
            Projector::Kinematic => {
                let inv = c.damped_jjt_inverse();
                let st = c.state();
                self.pinv.fill(0.0);
                for col in 0..m {
                    for j in 0..nq {
                        self.pinv[(j, col)] = (0..m).map(|i| st.jac[(st.rows[i], j)] * inv[(i, col)]).sum();
                    }
                }
            }
        }
        // qdd = J^# (a - Jdot qd)_s
        let st = c.state();
        let mut x = Vec6::zeros();
        for i in 0..m {
            x[i] = a[st.rows[i]] - st.jdot_qd[st.rows[i]];
        }
        for j in 0..nq {
            self.qdd[j] = (0..m).map(|i| self.pinv[(j, i)] * x[i]).sum();
        }
        // + (I - J^# J) qdd_0
        if c.posture_raw(q, qd) {
            let (st, qdd0) = (c.state(), c.posture_torque());
            let mut jq0 = Vec6::zeros();
            for i in 0..m {
                jq0[i] = (0..nq).map(|j| st.jac[(st.rows[i], j)] * qdd0[j]).sum();
            }
            for j in 0..nq {
                self.qdd[j] += qdd0[j] - (0..m).map(|i| self.pinv[(j, i)] * jq0[i]).sum::<Real>();
            }
        }
        let c = &mut self.core;
        if projector == Projector::Dynamic {
            // u = H qdd + h (H includes the armature, as inverse_dynamics does)
            let h = c.mass_matrix().as_slice();
            c.start_torque(tau);
            for (j, &a) in self.qdd.iter().enumerate() {
                for (t, hij) in tau.iter_mut().zip(&h[j * nq..(j + 1) * nq]) {
                    *t += hij * a;
                }
            }
        } else {
            c.inverse_dynamics(q, qd, self.qdd.as_slice(), tau);
        }
        check_output(self.name(), tau)
    }
    fn reset(&mut self) {
        self.core.reset();
    }
    fn diagnostics(&self) -> Diagnostics<'_> {
        self.core.diagnostics(true, false)
    }
}

impl TaskLaw for IKComputedTorque {
    fn task(&self) -> &TaskState {
        self.core.state()
    }
}
