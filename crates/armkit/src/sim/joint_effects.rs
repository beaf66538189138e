//! Joint effects, the passive torques of the joints themselves: viscous and regularised Coulomb
//! friction, one-sided spring-dampers at the position limits, torque saturation at the effort limits and
//! the counting of velocity-limit violations.

use crate::algo;
use crate::data::Data;
use crate::math::Real;
use crate::model::Model;

/// The parameters of the joint effects, one entry per coordinate where a vector.
#[derive(Clone, Debug, PartialEq)]
pub struct JointEffects {
    /// Viscous friction `D_k` (N m s/rad or N s/m), `nq`; from the URDF's `<dynamics damping>` by default.
    pub damping: Vec<Real>,
    /// Coulomb friction `F_k` (N m or N), `nq`; from the URDF's `<dynamics friction>` by default.
    pub friction: Vec<Real>,
    /// The velocity scale `v_s` of the regularised Coulomb law (rad/s or m/s), > 0: the friction torque is
    /// `-F tanh(qd / v_s)`, within 1 % of `-F sign(qd)` for `|qd| > 2.65 v_s`. Its slope at rest,
    /// `F / v_s`, acts as a viscous term, so keep `dt F / (v_s H_kk)` below 1 with explicit integrators.
    pub friction_velocity: Real,
    /// Whether the position limits push back (joints with finite `lower`, `upper`).
    pub limits: bool,
    /// The time constant `tau_c` of the limit spring-damper (s), > 0 (see [`JointEffects::limit_torque`]).
    pub limit_time_constant: Real,
    /// Its damping ratio `zeta` (1 = critically damped), >= 0.
    pub limit_damping_ratio: Real,
    /// Whether commanded torques are clipped at the effort limits (`model.effort_limits`, when finite
    /// and > 0).
    pub saturate: bool,
}

impl JointEffects {
    /// The effects of `model` as its URDF describes them: its damping and friction, limits on, saturation
    /// on, `v_s = 0.01`, `tau_c = 0.02 s`, `zeta = 1` (MuJoCo's default `solref = [0.02, 1]`).
    pub fn from_model(model: &Model) -> Self {
        JointEffects {
            damping: model.damping.clone(),
            friction: model.friction.clone(),
            friction_velocity: 0.01,
            limits: true,
            limit_time_constant: 0.02,
            limit_damping_ratio: 1.0,
            saturate: true,
        }
    }

    /// Checks lengths and ranges (an `Error::Shape` or `Error::Invalid` naming the field).
    pub fn validate(&self, nq: usize) -> crate::Result<()> {
        crate::error::check_vector("damping", &self.damping, nq)?;
        crate::error::check_vector("friction", &self.friction, nq)?;
        if self.damping.iter().any(|&d| d < 0.0) {
            return Err(crate::Error::invalid("damping", "must be >= 0"));
        }
        if self.friction.iter().any(|&d| d < 0.0) {
            return Err(crate::Error::invalid("friction", "must be >= 0"));
        }
        if !(self.friction_velocity.is_finite() && self.friction_velocity > 0.0) {
            return Err(crate::Error::invalid("friction_velocity", format!("{} is not > 0", self.friction_velocity)));
        }
        if !(self.limit_time_constant.is_finite() && self.limit_time_constant > 0.0) {
            return Err(crate::Error::invalid(
                "limit_time_constant",
                format!("{} is not > 0", self.limit_time_constant),
            ));
        }
        if !(self.limit_damping_ratio.is_finite() && self.limit_damping_ratio >= 0.0) {
            return Err(crate::Error::invalid(
                "limit_damping_ratio",
                format!("{} is not >= 0", self.limit_damping_ratio),
            ));
        }
        Ok(())
    }

    /// The friction torque of coordinate `k`: `-D_k qd - F_k tanh(qd / v_s)`.
    #[inline]
    pub fn friction_torque(&self, k: usize, qd: Real) -> Real {
        let f = self.friction[k];
        let coulomb = if f == 0.0 { 0.0 } else { f * (qd / self.friction_velocity).tanh() };
        -self.damping[k] * qd - coulomb
    }

    /// The limit torque of a coordinate at `q`, `qd` with bounds `[lo, hi]` and diagonal inertia `h_kk`:
    /// beyond a bound by the penetration `d > 0`,
    ///
    /// `tau = h_kk (w^2 d - 2 zeta w qd_in)` clipped at 0 (it pushes back, never pulls), `w = 1 / tau_c`,
    ///
    /// with `qd_in` the velocity into the bound, so each joint is a critically damped oscillator of period
    /// `2 pi tau_c` whatever its inertia (the idea of MuJoCo's `solref`); stable with every integrator
    /// while `dt w` is well below 1 (dt = 1 ms and `tau_c` = 20 ms give 0.05). 0 within the bounds.
    #[inline]
    pub fn limit_torque(&self, q: Real, qd: Real, lo: Real, hi: Real, h_kk: Real) -> Real {
        let w = 1.0 / self.limit_time_constant;
        let z = self.limit_damping_ratio;
        if q < lo {
            (h_kk * (w * w * (lo - q) - 2.0 * z * w * qd)).max(0.0)
        } else if q > hi {
            (h_kk * (w * w * (hi - q) - 2.0 * z * w * qd)).min(0.0)
        } else {
            0.0
        }
    }
}

/// Writes the passive joint torques at `(q, qd)` into `tau` (`nq`): friction, plus the limit torques
/// when `effects.limits` (the mass-matrix diagonal `H_kk(q)` is computed, by CRBA into `data`, only when a
/// coordinate is out of its bounds). Marks the coordinates beyond a bound in `at_limit` and returns
/// whether any is.
pub fn passive_torques(
    model: &Model,
    data: &mut Data,
    effects: &JointEffects,
    q: &[Real],
    qd: &[Real],
    tau: &mut [Real],
    at_limit: &mut [bool],
) -> bool {
    for k in 0..model.nq {
        tau[k] = effects.friction_torque(k, qd[k]);
    }
    at_limit.fill(false);
    if !effects.limits {
        return false;
    }
    let mut any = false;
    for k in 0..model.nq {
        if q[k] < model.lower[k] || q[k] > model.upper[k] {
            at_limit[k] = true;
            any = true;
        }
    }
    if any {
        let h = algo::mass_matrix(model, data, q);
        for k in 0..model.nq {
            if at_limit[k] {
                tau[k] += effects.limit_torque(q[k], qd[k], model.lower[k], model.upper[k], h[(k, k)]);
            }
        }
    }
    any
}

/// Clips the commanded torques at the effort limits: `tau_k = clamp(tau_cmd_k, -e_k, e_k)` for every
/// coordinate with a finite effort limit `e_k > 0` (others pass through), when `saturate`. Increments
/// `counts[k]` for each coordinate clipped.
pub fn saturate(model: &Model, saturate: bool, tau_cmd: &[Real], tau: &mut [Real], counts: &mut [u64]) {
    for k in 0..tau_cmd.len() {
        let e = model.effort_limits[k];
        let t = tau_cmd[k];
        tau[k] = if saturate && e.is_finite() && e > 0.0 && t.abs() > e {
            counts[k] += 1;
            t.clamp(-e, e)
        } else {
            t
        };
    }
}

/// Increments `counts[k]` for each coordinate whose speed exceeds its velocity limit (when finite, > 0).
pub fn count_velocity_violations(model: &Model, qd: &[Real], counts: &mut [u64]) {
    for k in 0..qd.len() {
        let v = model.velocity_limits[k];
        if v.is_finite() && v > 0.0 && qd[k].abs() > v {
            counts[k] += 1;
        }
    }
}
