//! Second-order inverse kinematics plus joint computed torque ([`IKComputedTorque`]).

use std::sync::Arc;

use crate::algo::rnea::inverse_dynamics;
use crate::control::task_common::{check_gain, damped_inverse, Projector, TaskConfig, TaskCore};
use crate::control::task_space::task_controller_common;
use crate::control::{ControlInput, Controller};
use crate::math::{DMat, DVec, Mat6, Real, Vec6};
use crate::model::Model;
use crate::Result;

/// Inverse kinematics at the acceleration level, then joint-space computed torque:
///
/// `qdd_d = J^# (a - Jdot qd) + (I - J^# J) qdd_0`, `a = x''_d + K_d e' + K_p e`,
/// `u = H qdd_d + h` (with the dynamic projector `H` and `h` are at hand: `h` from the RNEA at
/// `qdd = 0` that also gives `Jdot qd`, `H` from the task inertia; with the kinematic one, one RNEA),
///
/// with `J^#` the dynamically consistent inverse `J-bar = H^-1 J^T Lambda` (`projector = Dynamic`, the
/// default) or the pseudo-inverse `J^+ = J^T (J J^T)^-1` (`Kinematic`), both damped near singularities, and
/// `qdd_0 = K_p0 (q_0 - q) - K_d0 qd` the posture acceleration (posture gains in 1/s^2 and 1/s here).
/// With an exact model `J qdd = a - Jdot qd` and the task error obeys `e'' + K_d e' + K_p e = 0`.
#[derive(Clone, Debug)]
pub struct IKComputedTorque {
    /// The shared task machinery.
    pub core: TaskCore,
    /// `K_p`, 6x6 (1/s^2).
    pub kp: Mat6,
    /// `K_d`, 6x6 (1/s).
    pub kd: Mat6,
    /// `J^#`, `nq x 6` (first `m` columns).
    pub pinv: DMat,
    /// `qdd_d`, `nq`.
    pub qdd: DVec,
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

    fn projector(&self) -> Projector {
        self.core.cfg.posture.as_ref().map(|p| p.projector).unwrap_or(Projector::Dynamic)
    }
}

impl Controller for IKComputedTorque {
    task_controller_common!("IKComputedTorque");

    fn compute(&mut self, input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()> {
        let (q, qd) = (input.q, input.qd);
        let projector = self.projector();
        let c = &mut self.core;
        let nq = c.model.nq;
        if projector == Projector::Dynamic {
            c.bias(q, qd, true);
            c.kinematics_after_bias(qd);
        } else {
            c.kinematics(q, qd, true);
        }
        let s = c.cfg.reference.eval(input.t);
        c.errors(&s)?;
        let a = c.accel_command(&(self.kp * c.e + self.kd * c.edot));
        let m = c.m;
        // J^#
        match projector {
            Projector::Dynamic => {
                c.task_inertia();
                self.pinv.copy_from(&c.jbar);
            }
            Projector::Kinematic => {
                let mut jjt = Mat6::zeros();
                for i in 0..m {
                    for k in 0..m {
                        jjt[(i, k)] = (0..nq).map(|j| c.jac[(c.rows[i], j)] * c.jac[(c.rows[k], j)]).sum();
                    }
                }
                let (inv, d, s_min) = damped_inverse(&jjt, m, &c.cfg.damping);
                c.damping_applied = d;
                c.sigma_min = s_min;
                self.pinv.fill(0.0);
                for col in 0..m {
                    for j in 0..nq {
                        self.pinv[(j, col)] = (0..m).map(|i| c.jac[(c.rows[i], j)] * inv[(i, col)]).sum();
                    }
                }
            }
        }
        // qdd = J^# (a - Jdot qd)_s
        let mut x = Vec6::zeros();
        for i in 0..m {
            x[i] = a[c.rows[i]] - c.jdot_qd[c.rows[i]];
        }
        for j in 0..nq {
            self.qdd[j] = (0..m).map(|i| self.pinv[(j, i)] * x[i]).sum();
        }
        // + (I - J^# J) qdd_0
        if c.posture_raw(q, qd) {
            let mut jq0 = Vec6::zeros();
            for i in 0..m {
                jq0[i] = (0..nq).map(|j| c.jac[(c.rows[i], j)] * c.tau0[j]).sum();
            }
            for j in 0..nq {
                self.qdd[j] += c.tau0[j] - (0..m).map(|i| self.pinv[(j, i)] * jq0[i]).sum::<Real>();
            }
        }
        if projector == Projector::Dynamic {
            // u = H qdd + h (H includes the armature, as inverse_dynamics does)
            let h = c.data.mass_matrix.as_slice();
            tau.copy_from_slice(c.h.as_slice());
            for (j, &a) in self.qdd.iter().enumerate() {
                for (t, hij) in tau.iter_mut().zip(&h[j * nq..(j + 1) * nq]) {
                    *t += hij * a;
                }
            }
        } else {
            let t = inverse_dynamics(&c.model, &mut c.data, q, qd, self.qdd.as_slice(), &[]);
            tau.copy_from_slice(t.as_slice());
        }
        Ok(())
    }

    fn reset(&mut self) {
        self.core.reset();
    }
}
