//! The null-space posture task of a redundant arm: `tau_0 = K_p (q_0 - q) - K_d qd`, applied through
//! the dynamically consistent projector `N^T = I - J^T J-bar^T` or the kinematic one
//! `N^T = I - J^T J^+T`: `tau += N^T tau_0`.

use crate::control::task::{damped_inverse, TaskCore};
use crate::math::{DMat, DVec, Mat6, Real, Vec6};
use crate::{Error, Result};

/// Which null-space projector a posture task goes through.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Projector {
    /// Dynamically consistent: `N^T = I - J^T J-bar^T`, `J-bar = H^-1 J^T Lambda` (Khatib 1987). A torque
    /// through it produces no task acceleration: `J H^-1 N^T tau_0 = 0`.
    Dynamic,
    /// Kinematic: `N^T = I - J^T J^+T`, `J^+ = J^T (J J^T)^-1`. Removes the torque's task-space *force*
    /// component only; it still accelerates the task (`J H^-1 N^T tau_0 != 0` in general).
    Kinematic,
}

impl std::str::FromStr for Projector {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "dynamic" => Ok(Projector::Dynamic),
            "kinematic" => Ok(Projector::Kinematic),
            _ => Err(Error::invalid("projector", format!("'{s}': expected 'dynamic' or 'kinematic'"))),
        }
    }
}

/// A joint-space posture task for the redundancy: `tau_0 = K_p (q_0 - q) - K_d qd` (N m), projected into
/// the null space of the task (for `IKComputedTorque` the same law is a joint acceleration `qdd_0`, 1/s^2).
#[derive(Clone, Debug)]
pub struct Posture {
    /// The preferred configuration `q_0`, `nq`.
    pub q0: DVec,
    /// Stiffness `nq x nq` (N m/rad).
    pub kp: DMat,
    /// Damping `nq x nq` (N m s/rad).
    pub kd: DMat,
    /// The projector.
    pub projector: Projector,
}

impl Posture {
    /// Checks the sizes (`nq`, `nq x nq`) and that every entry is finite.
    pub fn check(&self, nq: usize) -> Result<()> {
        if self.q0.len() != nq {
            return Err(Error::length("posture", nq, self.q0.len()));
        }
        if self.kp.shape() != (nq, nq) || self.kd.shape() != (nq, nq) {
            return Err(Error::invalid("posture_gain", format!("expected {nq} x {nq} gains")));
        }
        crate::error::check_finite("posture", self.q0.as_slice())?;
        crate::error::check_finite("posture_gain", self.kp.as_slice())?;
        crate::error::check_finite("posture_damping", self.kd.as_slice())
    }
}

impl TaskCore {
    /// The posture's projector (`Dynamic` without a posture task).
    pub fn projector(&self) -> Projector {
        self.cfg.posture.as_ref().map(|p| p.projector).unwrap_or(Projector::Dynamic)
    }

    /// The posture law `tau_0 = K_p (q_0 - q) - K_d qd` (or an acceleration, for `IKComputedTorque`) into
    /// [`TaskCore::posture_torque`]; false without a posture task.
    pub fn posture_raw(&mut self, q: &[Real], qd: &[Real]) -> bool {
        let Some(p) = self.cfg.posture.as_ref() else { return false };
        let nq = q.len();
        let (kp, kd) = (p.kp.as_slice(), p.kd.as_slice());
        let tau0 = self.tau0.as_mut_slice();
        tau0.fill(0.0);
        // column-major gains: tau_0 += K_p[:, j] (q_0 - q)_j - K_d[:, j] qd_j
        for j in 0..nq {
            let (ej, vj) = (p.q0[j] - q[j], qd[j]);
            let (cp, cd) = (&kp[j * nq..(j + 1) * nq], &kd[j * nq..(j + 1) * nq]);
            for ((t, a), b) in tau0.iter_mut().zip(cp).zip(cd) {
                *t += a * ej - b * vj;
            }
        }
        true
    }

    /// The posture law's output of the last [`TaskCore::posture_raw`] (`nq`).
    pub fn posture_torque(&self) -> &DVec {
        &self.tau0
    }

    /// `tau += N^T tau_0`, the posture torque through its projector (the dynamic one needs `Lambda`).
    /// Nothing without a posture task.
    pub fn add_posture(&mut self, q: &[Real], qd: &[Real], tau: &mut [Real]) {
        if !self.posture_raw(q, qd) {
            return;
        }
        let projector = self.projector();
        let st = &self.st;
        let nq = q.len();
        // y = J-bar_s^T tau_0 (dynamic) or (J_s J_s^T)^-1 J_s tau_0 (kinematic), m entries
        let mut y = Vec6::zeros();
        match projector {
            Projector::Dynamic => {
                for i in 0..st.m {
                    y[i] = st.jbar.column(i).dot(&self.tau0);
                }
            }
            Projector::Kinematic => {
                let mut jjt = Mat6::zeros();
                let mut jt0 = Vec6::zeros();
                for i in 0..st.m {
                    let ri = st.rows[i];
                    for c in 0..st.m {
                        let rc = st.rows[c];
                        jjt[(i, c)] = (0..nq).map(|k| st.jac[(ri, k)] * st.jac[(rc, k)]).sum();
                    }
                    jt0[i] = (0..nq).map(|k| st.jac[(ri, k)] * self.tau0[k]).sum();
                }
                let (inv, _, _) = damped_inverse(&jjt, st.m, &self.cfg.damping);
                y = inv * jt0;
            }
        }
        // tau += tau_0 - J_s^T y
        for (k, t) in tau.iter_mut().enumerate() {
            let mut s = self.tau0[k];
            for i in 0..st.m {
                s -= st.jac[(st.rows[i], k)] * y[i];
            }
            *t += s;
        }
    }
}
