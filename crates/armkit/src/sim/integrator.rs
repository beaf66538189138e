//! The time integrators of the simulator, over the state `(q, qd)` with the control held during a step.
//!
//! | name                  | order | evaluations/step | use it for                                              |
//! |-----------------------|-------|------------------|---------------------------------------------------------|
//! | `semi_implicit_euler` | 1     | 1                | the default: cheap, symplectic, implicit in the damping |
//! | `euler`               | 1     | 1                | comparisons only (explicit Euler gains energy)          |
//! | `rk4`                 | 4     | 4                | accurate smooth free motion (energy error ~ dt^4)       |
//! | `rk45`                | 5(4)  | 7 per sub-step   | the accuracy reference: Dormand-Prince with error control|
//!
//! Semi-implicit (symplectic) Euler: `qd' = qd + dt qdd(q, qd)`, `q' = q + dt qd'`, with the viscous joint
//! damping `D` treated implicitly, as MuJoCo's Euler integrator does: the simulator's right-hand side then
//! solves `(H + A + dt D) qdd = tau - h - D qd + J^T F` (A the armature, in `H`; O(n) by
//! `algo::forward_dynamics_with_diagonal`), which is `qd' = qd + dt qdd(q, qd')` to first order in the
//! damping: stable for any `D >= 0` at any `dt`. Every other force (gravity, Coriolis, friction, limits,
//! contacts) is explicit in all integrators. Euler, RK4 and RK45 treat the damping explicitly: they are
//! unstable when `dt D / H_kk` is above about 2 (Euler) or 2.79 (RK4), e.g. a stock URDF's wrist with
//! D = 2 N m s and 1.4e-4 kg m^2 at dt = 1 ms (ratio 14), so RK4 is the wrong choice for stiff damping (a
//! divergence then says so); RK45 copes by shrinking its sub-steps, at a cost. Euler:
//! `q' = q + dt qd`, `qd' = qd + dt qdd(q, qd)`. RK4: the classical four-stage Runge-Kutta. RK45: the
//! Dormand-Prince pair (J. R. Dormand, P. J. Prince, "A family of embedded Runge-Kutta formulae", J.
//! Comput. Appl. Math. 6, 1980) with adaptive sub-steps inside each `dt`, the error norm
//! `sqrt(mean((e_i / (atol + rtol max(|y_i|, |y'_i|)))^2)) <= 1`, and the last accepted sub-step carried
//! over to the next step.

use super::contact;
use super::data::{Forces, SimData};
use super::model::SimModel;
use super::passive;
use crate::algo;
use crate::data::Data;
use crate::math::Real;
use crate::{Error, Result};

/// Stage 6, integrate: `qdd = FD(q, qd, tau + tau_p, F)` at the start state from stages 1-2's forces,
/// then the integrator's step to `(q_next, qd_next)`; every later Runge-Kutta stage re-evaluates the
/// passive torques, contacts and disturbances at its own state with `tau` held.
///
/// Precondition (as MuJoCo's RK4 reuses the `mj_forward` of the step's start): `forces` were evaluated
/// by stages 1-2 at the step's state `(t, q, qd)`, which [`super::step`] guarantees by calling the
/// stages in order. Writes `qdd`, `q_next`, `qd_next`, and overwrites `forces` and `kin` (with a
/// one-evaluation integrator `kin` then holds the start state's kinematics).
pub fn integrate(model: &SimModel, data: &mut SimData) -> Result<()> {
    let dt = model.options().dt;
    // k1 = f(t, q, qd) from the forces at the start state
    dynamics(model, &mut data.kin, &data.forces, &data.q, &data.qd, &data.tau, &mut data.tau_total, &mut data.qdd);
    let mut rhs = Rhs { model, kin: &mut data.kin, forces: &mut data.forces, tau_total: &mut data.tau_total };
    data.stepper.step(
        &mut rhs,
        data.t,
        dt,
        &data.q,
        &data.qd,
        &data.tau,
        &data.qdd,
        &mut data.q_next,
        &mut data.qd_next,
    )
}

/// `qdd = FD(q, qd, tau + tau_p, wrenches)`: ABA with the implicit-damping diagonal `dt D` on its joint
/// diagonal when the model has one, `(H + A + dt D) qdd = tau + tau_p - h + J^T F`.
#[allow(clippy::too_many_arguments)]
fn dynamics(
    model: &SimModel,
    kin: &mut Data,
    forces: &Forces,
    q: &[Real],
    qd: &[Real],
    tau: &[Real],
    tau_total: &mut [Real],
    qdd: &mut [Real],
) {
    let robot = model.robot();
    let tau_all = if model.passive_free() {
        tau
    } else {
        for k in 0..tau.len() {
            tau_total[k] = tau[k] + forces.tau_passive[k];
        }
        &tau_total[..]
    };
    let implicit = model.implicit_diagonal();
    let a = if implicit.is_empty() {
        algo::forward_dynamics(robot, kin, q, qd, tau_all, &forces.wrenches)
    } else {
        algo::forward_dynamics_with_diagonal(robot, kin, q, qd, tau_all, &forces.wrenches, implicit)
    };
    qdd.copy_from_slice(a.as_slice());
}

/// The right-hand side of an integrator stage: stages 1-2 and the dynamics at the stage's state.
struct Rhs<'a> {
    model: &'a SimModel,
    kin: &'a mut Data,
    forces: &'a mut Forces,
    tau_total: &'a mut [Real],
}

impl Acceleration for Rhs<'_> {
    /// `qdd = FD(q, qd, tau + tau_p(q, qd), contacts(q, qd) + disturbances(t))`.
    fn accel(&mut self, t: Real, q: &[Real], qd: &[Real], tau: &[Real], qdd: &mut [Real]) -> Result<()> {
        passive::passive_at(self.model, self.kin, q, qd, self.forces);
        contact::environment_at(self.model, self.kin, t, q, qd, self.forces)?;
        dynamics(self.model, self.kin, self.forces, q, qd, tau, self.tau_total, qdd);
        Ok(())
    }
}

/// Which integrator a simulation uses (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Symplectic Euler, order 1 (the default).
    #[default]
    SemiImplicitEuler,
    /// Explicit Euler, order 1.
    Euler,
    /// Classical Runge-Kutta, order 4.
    Rk4,
    /// Dormand-Prince 5(4) with error control.
    Rk45,
}

impl std::str::FromStr for Integrator {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "semi_implicit_euler" => Ok(Integrator::SemiImplicitEuler),
            "euler" => Ok(Integrator::Euler),
            "rk4" => Ok(Integrator::Rk4),
            "rk45" => Ok(Integrator::Rk45),
            _ => Err(Error::invalid(
                "integrator",
                format!("'{s}': expected 'semi_implicit_euler', 'euler', 'rk4' or 'rk45'"),
            )),
        }
    }
}

impl Integrator {
    /// The name as the Python API spells it.
    pub fn name(&self) -> &'static str {
        match self {
            Integrator::SemiImplicitEuler => "semi_implicit_euler",
            Integrator::Euler => "euler",
            Integrator::Rk4 => "rk4",
            Integrator::Rk45 => "rk45",
        }
    }
}

/// The right-hand side the integrators call: the joint accelerations at a stage state.
pub trait Acceleration {
    /// Writes `qdd` (`nq`) at time `t` and state `(q, qd)` under the held torques `tau`.
    fn accel(&mut self, t: Real, q: &[Real], qd: &[Real], tau: &[Real], qdd: &mut [Real]) -> Result<()>;
}

// Dormand-Prince 5(4) tableau.
const DP_C: [Real; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const DP_A: [[Real; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
];
/// The 5th-order weights minus the embedded 4th-order ones.
const DP_E: [Real; 7] =
    [71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0];

/// The most RK45 sub-steps in one `dt` before the simulation gives up (it never hangs).
pub const RK45_MAX_SUBSTEPS: usize = 100_000;

/// The integrator and its stage buffers (sized once; a step allocates nothing).
#[derive(Clone, Debug)]
pub struct Stepper {
    /// The method.
    pub method: Integrator,
    /// RK45's relative tolerance.
    pub rtol: Real,
    /// RK45's absolute tolerance (rad, rad/s, m, m/s).
    pub atol: Real,
    /// RK45's last accepted sub-step (s), 0 before the first.
    pub h_last: Real,
    /// RK45 sub-steps taken since the stepper was made (accepted and rejected), for diagnostics.
    pub substeps: u64,
    kq: [Vec<Real>; 7],
    kv: [Vec<Real>; 7],
    yq: Vec<Real>,
    yv: Vec<Real>,
    cq: Vec<Real>,
    cv: Vec<Real>,
}

impl Stepper {
    /// Buffers for `nq` coordinates.
    pub fn new(method: Integrator, nq: usize, rtol: Real, atol: Real) -> Self {
        let z = || vec![0.0; nq];
        Stepper {
            method,
            rtol,
            atol,
            h_last: 0.0,
            substeps: 0,
            kq: std::array::from_fn(|_| z()),
            kv: std::array::from_fn(|_| z()),
            yq: z(),
            yv: z(),
            cq: z(),
            cv: z(),
        }
    }

    /// One step of `dt` from `(t, q, qd)` under the held `tau`, given `qdd0 = f(t, q, qd)` (the caller's
    /// evaluation at the start state): writes the new state into `q_out`, `qd_out`; `sys` evaluates the
    /// later stages.
    #[allow(clippy::too_many_arguments)]
    pub fn step<A: Acceleration>(
        &mut self,
        sys: &mut A,
        t: Real,
        dt: Real,
        q: &[Real],
        qd: &[Real],
        tau: &[Real],
        qdd0: &[Real],
        q_out: &mut [Real],
        qd_out: &mut [Real],
    ) -> Result<()> {
        let n = q.len();
        match self.method {
            Integrator::SemiImplicitEuler => {
                // qd' = qd + dt qdd, q' = q + dt qd'
                for k in 0..n {
                    qd_out[k] = qd[k] + dt * qdd0[k];
                    q_out[k] = q[k] + dt * qd_out[k];
                }
            }
            Integrator::Euler => {
                // q' = q + dt qd, qd' = qd + dt qdd
                for k in 0..n {
                    q_out[k] = q[k] + dt * qd[k];
                    qd_out[k] = qd[k] + dt * qdd0[k];
                }
            }
            Integrator::Rk4 => self.rk4(sys, t, dt, q, qd, tau, qdd0, q_out, qd_out)?,
            Integrator::Rk45 => self.rk45(sys, t, dt, q, qd, tau, qdd0, q_out, qd_out)?,
        }
        Ok(())
    }

    #[allow(clippy::too_many_arguments)]
    fn rk4<A: Acceleration>(
        &mut self,
        sys: &mut A,
        t: Real,
        h: Real,
        q: &[Real],
        qd: &[Real],
        tau: &[Real],
        qdd0: &[Real],
        q_out: &mut [Real],
        qd_out: &mut [Real],
    ) -> Result<()> {
        let n = q.len();
        // k1 = f(t, y) = (qd, qdd0)
        self.kq[0].copy_from_slice(qd);
        self.kv[0].copy_from_slice(qdd0);
        // k2 = f(t + h/2, y + h/2 k1), k3 = f(t + h/2, y + h/2 k2), k4 = f(t + h, y + h k3)
        for (i, c) in [(1, 0.5), (2, 0.5), (3, 1.0)] {
            for k in 0..n {
                self.yq[k] = q[k] + c * h * self.kq[i - 1][k];
                self.yv[k] = qd[k] + c * h * self.kv[i - 1][k];
            }
            self.kq[i].copy_from_slice(&self.yv);
            sys.accel(t + c * h, &self.yq, &self.yv, tau, &mut self.kv[i])?;
        }
        // y' = y + h/6 (k1 + 2 k2 + 2 k3 + k4)
        for k in 0..n {
            q_out[k] = q[k] + h / 6.0 * (qd[k] + 2.0 * self.kq[1][k] + 2.0 * self.kq[2][k] + self.kq[3][k]);
            qd_out[k] = qd[k] + h / 6.0 * (qdd0[k] + 2.0 * self.kv[1][k] + 2.0 * self.kv[2][k] + self.kv[3][k]);
        }
        Ok(())
    }

    #[allow(clippy::too_many_arguments)]
    fn rk45<A: Acceleration>(
        &mut self,
        sys: &mut A,
        t0: Real,
        dt: Real,
        q: &[Real],
        qd: &[Real],
        tau: &[Real],
        qdd0: &[Real],
        q_out: &mut [Real],
        qd_out: &mut [Real],
    ) -> Result<()> {
        let n = q.len();
        // the current sub-step's start state lives in (cq, cv); k1 = f(t0, y) = (qd, qdd0)
        self.cq.copy_from_slice(q);
        self.cv.copy_from_slice(qd);
        self.kq[0].copy_from_slice(qd);
        self.kv[0].copy_from_slice(qdd0);
        let mut h = if self.h_last > 0.0 { self.h_last.min(dt) } else { dt };
        let mut elapsed = 0.0;
        let mut count = 0usize;
        while dt - elapsed > 1e-12 * dt {
            count += 1;
            if count > RK45_MAX_SUBSTEPS || h < 1e-12 * dt {
                return Err(Error::invalid(
                    "rk45",
                    format!("no acceptable sub-step (h = {h:e} s after {count} tries): the tolerances cannot be met"),
                ));
            }
            let last = h >= dt - elapsed;
            let hh = if last { dt - elapsed } else { h };
            let t = t0 + elapsed;
            // stages 2..7: y_i = y + h sum_j a_ij k_j
            for s in 1..7 {
                for k in 0..n {
                    let mut dq = 0.0;
                    let mut dv = 0.0;
                    for j in 0..s {
                        dq += DP_A[s][j] * self.kq[j][k];
                        dv += DP_A[s][j] * self.kv[j][k];
                    }
                    self.yq[k] = self.cq[k] + hh * dq;
                    self.yv[k] = self.cv[k] + hh * dv;
                }
                self.kq[s].copy_from_slice(&self.yv);
                sys.accel(t + DP_C[s] * hh, &self.yq, &self.yv, tau, &mut self.kv[s])?;
            }
            // (yq, yv) now holds the 5th-order solution (stage 7 is evaluated at it: FSAL)
            let mut err2 = 0.0;
            for k in 0..n {
                let mut eq = 0.0;
                let mut ev = 0.0;
                for j in 0..7 {
                    eq += DP_E[j] * self.kq[j][k];
                    ev += DP_E[j] * self.kv[j][k];
                }
                let sq = self.atol + self.rtol * self.cq[k].abs().max(self.yq[k].abs());
                let sv = self.atol + self.rtol * self.cv[k].abs().max(self.yv[k].abs());
                err2 += (hh * eq / sq).powi(2) + (hh * ev / sv).powi(2);
            }
            let err = (err2 / (2 * n).max(1) as Real).sqrt();
            self.substeps += 1;
            if !err.is_finite() {
                h = hh * 0.2;
                continue;
            }
            let factor = if err == 0.0 { 5.0 } else { (0.9 * err.powf(-0.2)).clamp(0.2, 5.0) };
            if err <= 1.0 {
                elapsed += hh;
                self.cq.copy_from_slice(&self.yq);
                self.cv.copy_from_slice(&self.yv);
                let (k0, rest) = self.kv.split_at_mut(1);
                k0[0].copy_from_slice(&rest[5]);
                let (k0, rest) = self.kq.split_at_mut(1);
                k0[0].copy_from_slice(&rest[5]);
                h = hh * factor;
                // the next step starts from the proposal (a last sub-step cut short proposes too little)
                if !last || self.h_last == 0.0 {
                    self.h_last = h;
                }
                if last {
                    break;
                }
            } else {
                h = hh * factor.min(1.0);
            }
        }
        q_out.copy_from_slice(&self.cq);
        qd_out.copy_from_slice(&self.cv);
        Ok(())
    }
}
