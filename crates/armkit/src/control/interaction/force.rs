//! Explicit force control: [`ForceMotion`], behind the Python classes `DirectForce` (force PI along one
//! direction, motion held in the others) and `HybridForceMotion` (a selection matrix in a task frame),
//! on top of operational-space motion control:
//! `u = J^T [Lambda (a - Jdot qd) + [S_f f_c; 0]] + h + N^T tau_0`, `f_c = f_d + k_p,f e_f + k_i,f int e_f`.

use std::sync::Arc;

use crate::control::joint::check_output;
use crate::control::task::{check_gain, Bias, Needs, TaskConfig, TaskCore, TaskExtras, TaskLaw, TaskState, WrenchUse};
use crate::control::{ControlInput, Controller, Diagnostics};
use crate::math::{Mat3, Mat6, Real, Vec3, Vec6};
use crate::model::Model;
use crate::{Error, Result};

/// Force/motion control with explicit force feedback (Raibert and Craig 1981; Khatib 1987).
///
/// `S_f` (3x3, world axes) projects onto the force-controlled directions, `Omega = I - S_f` onto the
/// motion ones; the angular axes are always motion-controlled. With `f = -F_ext,lin` the force the tool
/// applies to the environment (F/T sensor, world axes), `f_d` the desired force and `e_f = S_f (f_d - f)`:
///
/// `f_c = f_d + k_p,f e_f + k_i,f int e_f dt` (integral clamped to `|k_i,f int e_f| <= integral_limit`),
/// `a = [Omega a_m,lin - S_f k_v v_lin; a_m,ang]`, `a_m = x''_d + K_d e' + K_p e` (motion error with its
/// force-direction part removed),
/// `u = J^T [Lambda (a - Jdot qd) + [S_f f_c; 0]] + h + N^T tau_0`.
///
/// Decoupling (`decouple`, on by default): the force command and the contact accelerate the tool by
/// `Lambda^-1 ([S_f f_c; 0] + F_ext)`, which has components along the motion directions (the off-diagonal
/// terms of `Lambda^-1`); the law adds `- Lambda [Omega; I] Lambda^-1 ([S_f f_c; 0] + F_ext)` to cancel them
/// (zero at rest in contact, where `S_f f_c = -F_ext`), so that the approach does not push the tool
/// sideways.
///
/// "If f < f_d, push more": along the force directions the tool is driven by `f_c` against the damping
/// `Lambda k_v v`; at rest in contact `f = f_c`, so the integral gives `f = f_d` for any environment
/// stiffness, and after a loss of contact `f_c` drives the tool back (approach speed `~ f_c /
/// (Lambda k_v)`). The diagnostics' error is the 6-D motion error (zero along `S_f`); the force error is a diagnostic.
#[derive(Clone, Debug)]
pub struct ForceMotion {
    /// `"DirectForce"` or `"HybridForceMotion"`.
    pub name: &'static str,
    /// The shared task machinery.
    pub core: TaskCore,
    /// Motion `K_p` (1/s^2).
    pub kp: Mat6,
    /// Motion `K_d` (1/s).
    pub kd: Mat6,
    /// `S_f`, world axes.
    pub selection: Mat3,
    /// `f_d`, world axes (N), in the range of `S_f`.
    pub force: Vec3,
    /// `k_p,f` (dimensionless).
    pub force_kp: Real,
    /// `k_i,f` (1/s).
    pub force_ki: Real,
    /// `k_v` (1/s), the damping along the force directions.
    pub force_damping: Real,
    /// The bound on `|k_i,f int e_f|` (N).
    pub integral_limit: Real,
    /// `int e_f dt` (N s).
    pub integral: Vec3,
    /// The last measured `f` (world axes, N).
    pub measured: Vec3,
    /// The last `e_f` (N).
    pub force_error: Vec3,
    /// Time of the last call (NaN before the first).
    pub t_prev: Real,
    /// Whether the force loop is decoupled from the motion directions (see the type's docs; default on).
    pub decouple: bool,
}

impl ForceMotion {
    /// The law. `selection` must be a symmetric projector (`S^2 = S`). Errors: see [`TaskCore::new`];
    /// non-finite or negative gains; a bad selection.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        name: &'static str,
        model: Arc<Model>,
        cfg: TaskConfig,
        kp: Mat6,
        kd: Mat6,
        selection: Mat3,
        force: Vec3,
        gains: [Real; 4],
    ) -> Result<Self> {
        check_gain("kp", &kp)?;
        check_gain("kd", &kd)?;
        crate::error::check_finite("force", force.as_slice())?;
        crate::error::check_finite("selection", selection.as_slice())?;
        crate::error::check_finite("force gains", &gains)?;
        if (selection * selection - selection).abs().max() > 1e-9
            || (selection - selection.transpose()).abs().max() > 1e-9
        {
            return Err(Error::invalid("selection", "not a symmetric projector"));
        }
        if gains.iter().any(|&g| g < 0.0) {
            return Err(Error::invalid(
                "force gains",
                "force_kp, force_ki, force_damping and integral_limit must be >= 0",
            ));
        }
        if !cfg.mask[..3].iter().all(|&b| b) {
            return Err(Error::invalid("mask", "force control needs the three linear axes"));
        }
        Ok(ForceMotion {
            name,
            core: TaskCore::new(model, cfg)?,
            kp,
            kd,
            selection,
            force: selection * force,
            force_kp: gains[0],
            force_ki: gains[1],
            force_damping: gains[2],
            integral_limit: gains[3],
            integral: Vec3::zeros(),
            measured: Vec3::zeros(),
            force_error: Vec3::zeros(),
            t_prev: Real::NAN,
            decouple: true,
        })
    }

    /// `S_f = d d^T` and `f_d = f d` for a force `f` (N) along the unit direction `d` (world axes).
    pub fn direction(d: &Vec3, f: Real) -> Result<(Mat3, Vec3)> {
        let n = d.norm();
        if !(n > 1e-12) || !n.is_finite() {
            return Err(Error::invalid("direction", "must be a nonzero finite vector"));
        }
        let u = d / n;
        Ok((u * u.transpose(), u * f))
    }

    /// `S_f = R diag(s) R^T` and `f_d = R (s .* f)` for the task frame `world_from_task` rotation `R`, the
    /// force-controlled axes `s` of the task frame and the force `f` in task axes.
    pub fn task_frame(rot: &Mat3, axes: [bool; 3], f: &Vec3) -> (Mat3, Vec3) {
        let s = Vec3::new(axes[0] as u8 as Real, axes[1] as u8 as Real, axes[2] as u8 as Real);
        let sel = rot * Mat3::from_diagonal(&s) * rot.transpose();
        (sel, rot * f.component_mul(&s))
    }
}

impl Controller for ForceMotion {
    fn name(&self) -> &'static str {
        self.name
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
        c.evaluate(self.name, input, Needs { bias: Bias::Full, inertia: true, wrench: WrenchUse::Required })?;
        c.track(&c.reference_at(input.t))?;
        // the motion error without its force-direction part
        let omega = Mat3::identity() - self.selection;
        c.project_linear_error(&omega);
        let st = c.state();
        let mut a = c.accel_command(&(self.kp * st.e + self.kd * st.edot));
        // a_lin = Omega a_m,lin - S_f k_v v_lin
        let v = Vec3::new(st.twist[0], st.twist[1], st.twist[2]);
        let al = omega * Vec3::new(a[0], a[1], a[2]) - self.selection * v * self.force_damping;
        a[0] = al.x;
        a[1] = al.y;
        a[2] = al.z;
        // force PI: e_f = S_f (f_d - f)
        let wrench = st.wrench_ext;
        self.measured = -Vec3::new(wrench[0], wrench[1], wrench[2]);
        self.force_error = self.selection * (self.force - self.measured);
        if self.t_prev.is_finite() && input.t > self.t_prev {
            self.integral += self.force_error * (input.t - self.t_prev);
            let mag = self.force_ki * self.integral.norm();
            if mag > self.integral_limit {
                self.integral *= self.integral_limit / mag;
            }
        }
        if !(self.t_prev >= input.t) {
            self.t_prev = input.t;
        }
        // f_c = S_f (f_d + k_p,f e_f + k_i,f int e_f)
        let fc = self.selection * (self.force + self.force_error * self.force_kp + self.integral * self.force_ki);
        c.start_torque(tau);
        c.add_jt_lambda(&a, tau);
        let w_f = Vec6::new(fc.x, fc.y, fc.z, 0.0, 0.0, 0.0);
        c.add_jt(&w_f, tau);
        if self.decouple {
            // the force command and the measured wrench accelerate the tool by Lambda^-1 (S f_c + F_ext);
            // cancel the part of that acceleration along the motion directions: F -= Lambda (I - S) A (.)
            let st = c.state();
            let w = w_f + wrench;
            let mut ws = Vec6::zeros();
            for i in 0..st.m {
                ws[i] = w[st.rows[i]];
            }
            let xs = st.a * ws;
            let mut x = Vec6::zeros();
            for i in 0..st.m {
                x[st.rows[i]] = xs[i];
            }
            let xl = omega * Vec3::new(x[0], x[1], x[2]);
            let y = Vec6::new(xl.x, xl.y, xl.z, x[3], x[4], x[5]);
            c.add_jt_lambda_raw(&(-y), tau);
        }
        c.add_posture(input.q, input.qd, tau);
        check_output(self.name, tau)
    }

    fn reset(&mut self) {
        self.core.reset();
        self.integral = Vec3::zeros();
        self.measured = Vec3::zeros();
        self.force_error = Vec3::zeros();
        self.t_prev = Real::NAN;
    }

    fn state(&self) -> Vec<Real> {
        let mut s = self.core.filter_state().to_vec();
        s.extend_from_slice(self.integral.as_slice());
        s.push(self.t_prev);
        s
    }

    fn set_state(&mut self, state: &[Real]) -> Result<()> {
        let n = TaskCore::STATE_LEN;
        if state.len() != n + 4 {
            return Err(Error::length("controller state", n + 4, state.len()));
        }
        crate::error::check_finite("controller state (force integral)", &state[n..n + 3])?;
        if state[n + 3].is_infinite() {
            return Err(Error::invalid("controller state", "the time of the last call must be finite (or NaN)"));
        }
        self.core.set_filter_state(&state[..n])?;
        self.integral.copy_from_slice(&state[n..n + 3]);
        self.t_prev = state[n + 3];
        Ok(())
    }
}

impl TaskLaw for ForceMotion {
    fn task(&self) -> &TaskState {
        self.core.state()
    }
    fn extras(&self) -> TaskExtras<'_> {
        TaskExtras { force: Some(&self.measured), force_error: Some(&self.force_error), offset: None }
    }
}
