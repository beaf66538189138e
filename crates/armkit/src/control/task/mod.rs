//! Task-space control of one frame: the frame quantities every task-space and interaction law needs,
//! evaluated by [`TaskCore`] into a [`TaskState`] (pose, twist, Jacobian `J` (world reference: origin
//! velocity and angular velocity in world axes), `Jdot qd`, the bias torque `h = C qd + g + tau_f(qd)`
//! (with the believed joint friction `tau_f = D qd + F_c tanh(qd / v_s)`,
//! [`crate::control::add_friction_compensation`]), the pose
//! error in the chosen [`OrientationError`], the damped task inertia `Lambda` with `J-bar`, the
//! force/torque reading in world axes), the null-space posture ([`posture`]), the task inertia
//! ([`inertia`]), the orientation errors ([`orientation`]) and the motion laws [`TaskSpacePD`],
//! [`OperationalSpace`] ([`space`]) and [`IKComputedTorque`]. All buffers are sized at construction:
//! nothing allocates per step.
//!
//! A law calls, in this order: [`TaskCore::evaluate`] (the quantities its [`Needs`] ask for, computed in
//! the one order that is right: `h` by RNEA, then the kinematics (reusing the RNEA pass for `Jdot qd`),
//! then the wrench, then `Lambda`), [`TaskCore::track`] (the error towards a reference sample), then the
//! torque builders (`add_jt`, `add_jt_lambda`, `add_posture`).
//!
//! Conventions: 6-vectors are `[linear; angular]`; the pose error is `e = [p_d - p; e_O]` and its rate
//! `e' = [v_d - v; e_O']` (see [`orientation`]); a *mask* keeps a subset of the six world axes (rows of
//! `J`); the unselected rows are left free (they are not regulated).

pub mod ik_computed_torque;
pub mod inertia;
pub mod orientation;
pub mod posture;
pub mod space;

use std::sync::Arc;

pub use ik_computed_torque::IKComputedTorque;
pub use inertia::{damped_inverse, Damping};
pub use posture::{Posture, Projector};
pub use space::{OperationalSpace, TaskSpacePD};

use crate::algo::jacobian::{frame_acceleration, frame_jacobian, frame_jacobian_after_fk, motion_to_vec, Reference};
use crate::algo::kinematics::frame_placement;
use crate::algo::rnea::{gravity_torques, nonlinear_effects};
use crate::control::task::orientation::{orientation_error_and_rate, OrientationError, OrientationMaps};
use crate::control::{add_friction_compensation, ControlInput, Controller, Diagnostics, PoseReference};
use crate::data::Data;
use crate::math::{DMat, DVec, Mat3, Mat6, Mat6X, Real, Vec3, Vec6};
use crate::model::Model;
use crate::spatial::Se3;
use crate::trajectory::CartesianSample;
use crate::{Error, Result};

/// A first-order low-pass filter on the force/torque reading and a known sensor offset.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceFilter {
    /// Cut-off frequency (Hz); 0 = no filter. `y += a (x - y)`, `a = dt / (dt + 1/(2 pi f_c))`.
    pub cutoff: Real,
    /// A known sensor offset, subtracted from the reading (sensor frame, `[f; n]`).
    pub bias: Vec6,
}

impl Default for ForceFilter {
    fn default() -> Self {
        ForceFilter { cutoff: 0.0, bias: Vec6::zeros() }
    }
}

/// The common settings of a task-space controller.
#[derive(Clone, Debug)]
pub struct TaskConfig {
    /// The controlled frame (an index into `model.frames`).
    pub frame: usize,
    /// The reference pose or trajectory of that frame.
    pub reference: PoseReference,
    /// The orientation-error representation.
    pub orientation: OrientationError,
    /// Which world axes `[x, y, z, rx, ry, rz]` are regulated (all six, or e.g. the position only).
    pub mask: [bool; 6],
    /// Damping of the task inertia / pseudo-inverse near singularities.
    pub damping: Damping,
    /// The Euler-angle errors report a representation singularity below this `|det T|`.
    pub euler_tolerance: Real,
    /// The optional posture task.
    pub posture: Option<Posture>,
    /// The force/torque reading's filter.
    pub filter: ForceFilter,
}

impl TaskConfig {
    /// The default settings for `frame` and `reference`: quaternion error, all six axes, default damping,
    /// Euler tolerance 0.02, no posture, no filter.
    pub fn new(frame: usize, reference: PoseReference) -> Self {
        TaskConfig {
            frame,
            reference,
            orientation: OrientationError::Quaternion,
            mask: [true; 6],
            damping: Damping::default(),
            euler_tolerance: 0.02,
            posture: None,
            filter: ForceFilter::default(),
        }
    }
}

/// Which bias torque a law needs from [`TaskCore::evaluate`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bias {
    /// None: `h = 0` (the kinematics then computes `Jdot qd` by its own forward pass).
    None,
    /// `h = g(q) + tau_f(qd)` (no `Jdot qd`: the laws that ask for it do not use it).
    Gravity,
    /// `h = C(q, qd) qd + g(q) + tau_f(qd)`, and `Jdot qd` from the same RNEA pass.
    Full,
}

/// Whether a law reads the force/torque sensor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WrenchUse {
    /// It does not read it.
    Ignore,
    /// It reads it when there is one.
    Optional,
    /// It needs it: a call without a reading is an error.
    Required,
}

/// What a law asks [`TaskCore::evaluate`] for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Needs {
    /// The bias torque (and with it `Jdot qd`).
    pub bias: Bias,
    /// The task inertia `Lambda`, `A = Lambda^-1` and `J-bar`.
    pub inertia: bool,
    /// The force/torque reading.
    pub wrench: WrenchUse,
}

/// The frame quantities of the last evaluation (read-only outside [`TaskCore`]).
#[derive(Clone, Debug)]
pub struct TaskState {
    /// `world_from_frame` of the controlled frame.
    pub pose: Se3,
    /// Its twist `[v; w]`, world axes (`J qd`).
    pub twist: Vec6,
    /// The reference sample the error was taken to (for `Admittance`: the compliant reference).
    pub sample: CartesianSample,
    /// The pose error `[p_d - p; e_O]` (unselected axes zero).
    pub e: Vec6,
    /// Its rate (unselected axes zero).
    pub edot: Vec6,
    /// The orientation maps of the last error.
    pub maps: OrientationMaps,
    /// The frame Jacobian, world reference, `6 x nq`.
    pub jac: Mat6X,
    /// `Jdot qd` (world reference: the origin's classical acceleration and the angular acceleration at
    /// `qdd = 0`); zero with [`Bias::Gravity`].
    pub jdot_qd: Vec6,
    /// `h = C(q, qd) qd + g(q) + tau_f(qd)`, `g(q) + tau_f(qd)` or zero (see [`Bias`]), `nq`; `tau_f` the
    /// believed joint friction ([`crate::control::add_friction_compensation`]).
    pub h: DVec,
    /// `Lambda` (top-left `m x m`, `m` = [`TaskState::m`]).
    pub lambda: Mat6,
    /// `A = J_s H^-1 J_s^T` (top-left `m x m`), the undamped inverse of `Lambda`.
    pub a: Mat6,
    /// `J-bar = H^-1 J_s^T Lambda`, `nq x 6` (first `m` columns).
    pub jbar: DMat,
    /// The damping applied to the last inverse (0 away from singularities).
    pub damping_applied: Real,
    /// The smallest eigenvalue of the last inverted `A` (or its lower bound on the fast path).
    pub sigma_min: Real,
    /// The external wrench on the frame (world axes, moment about the frame's origin), filtered.
    pub wrench_ext: Vec6,
    /// `[x, y, z, qw, qx, qy, qz]` of the last reference.
    pub reference: [Real; 7],
    /// The selected rows (first `m` entries).
    pub rows: [usize; 6],
    /// The number of selected rows.
    pub m: usize,
    /// The controlled frame (an index into `model.frames`).
    pub frame: usize,
}

/// The extra diagnostics of a force law: `force` the measured force the tool applies (world, N),
/// `force_error` its error `S_f (f_d - f)`; of `Admittance`: `offset`, the compliant offset `dx`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TaskExtras<'a> {
    /// The measured force the tool applies to the environment (world axes, N).
    pub force: Option<&'a Vec3>,
    /// The force error `S_f (f_d - f)` (N).
    pub force_error: Option<&'a Vec3>,
    /// The compliant offset `dx = [dp; dtheta]` of an admittance loop.
    pub offset: Option<&'a Vec6>,
}

/// A task-space or interaction law: a [`Controller`] whose frame quantities can be read.
pub trait TaskLaw: Controller {
    /// The frame quantities of the last call.
    fn task(&self) -> &TaskState;
    /// The law's own diagnostics beyond [`TaskState`] (none by default).
    fn extras(&self) -> TaskExtras<'_> {
        TaskExtras::default()
    }
}

dyn_clone::clone_trait_object!(TaskLaw);

/// The shared machinery of a task-space controller: its model, scratch, settings and the
/// [`TaskState`] of the last evaluation (see the module docs for the call order).
#[derive(Clone, Debug)]
pub struct TaskCore {
    model: Arc<Model>,
    data: Data,
    cfg: TaskConfig,
    st: TaskState,
    /// The filter's state: time of the last reading (NaN before the first).
    filter_t: Real,
    /// Scratch `nq` (the posture torque).
    tau0: DVec,
    /// Scratch `nq`.
    tmp: DVec,
}

impl TaskCore {
    /// A core for `model` and `cfg`. Errors: a frame index out of range, a posture of the wrong size or
    /// non-finite, an empty mask, a partial angular mask with an Euler-angle error, a non-finite constant
    /// reference, negative or non-finite damping, tolerance or filter settings.
    pub fn new(model: Arc<Model>, cfg: TaskConfig) -> Result<Self> {
        let nq = model.nq;
        if cfg.frame >= model.frames.len() {
            return Err(Error::invalid(
                "frame",
                format!("index {} out of range ({} frames)", cfg.frame, model.frames.len()),
            ));
        }
        if let Some(p) = &cfg.posture {
            p.check(nq)?;
        }
        let ang = cfg.mask[3..].iter().filter(|&&b| b).count();
        if cfg.orientation.is_euler() && ang != 0 && ang != 3 {
            return Err(Error::invalid("mask", "an Euler-angle error needs all three angular axes or none"));
        }
        if let PoseReference::Constant(p) = &cfg.reference {
            crate::error::check_finite("reference", p.trans.as_slice())?;
            crate::error::check_finite("reference", p.rot.as_slice())?;
        }
        let mut rows = [0; 6];
        let mut m = 0;
        for (r, &on) in cfg.mask.iter().enumerate() {
            if on {
                rows[m] = r;
                m += 1;
            }
        }
        if m == 0 {
            return Err(Error::invalid("mask", "no axis selected"));
        }
        let finite_nonneg = |x: Real| x.is_finite() && x >= 0.0;
        if !finite_nonneg(cfg.euler_tolerance)
            || !finite_nonneg(cfg.damping.max)
            || !finite_nonneg(cfg.damping.threshold)
        {
            return Err(Error::invalid("damping", "damping, threshold and tolerance must be finite and >= 0"));
        }
        if !finite_nonneg(cfg.filter.cutoff) {
            return Err(Error::invalid("force_filter", "the cut-off frequency must be finite and >= 0"));
        }
        crate::error::check_finite("force_bias", cfg.filter.bias.as_slice())?;
        let data = Data::new(&model);
        let sample = cfg.reference.eval(0.0);
        let mut st = TaskState {
            pose: Se3::identity(),
            twist: Vec6::zeros(),
            sample,
            e: Vec6::zeros(),
            edot: Vec6::zeros(),
            maps: OrientationMaps::default(),
            jac: Mat6X::zeros(nq),
            jdot_qd: Vec6::zeros(),
            h: DVec::zeros(nq),
            lambda: Mat6::zeros(),
            a: Mat6::zeros(),
            jbar: DMat::zeros(nq, 6),
            damping_applied: 0.0,
            sigma_min: Real::INFINITY,
            wrench_ext: Vec6::zeros(),
            reference: [0.0; 7],
            rows,
            m,
            frame: cfg.frame,
        };
        st.reference = pose_vector(&sample.pose);
        Ok(TaskCore { data, st, filter_t: Real::NAN, tau0: DVec::zeros(nq), tmp: DVec::zeros(nq), model, cfg })
    }

    /// The model the controller believes.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// The settings.
    pub fn config(&self) -> &TaskConfig {
        &self.cfg
    }

    /// The frame quantities of the last evaluation.
    pub fn state(&self) -> &TaskState {
        &self.st
    }

    /// The reference sample at time `t`.
    pub fn reference_at(&self, t: Real) -> CartesianSample {
        self.cfg.reference.eval(t)
    }

    /// The [`Diagnostics`] of a task law: the reference pose, the 6-D error, the damping and `sigma_min` of
    /// the last inverse (when the law computed one) and the wrench (when `with_wrench`).
    pub fn diagnostics(&self, with_inverse: bool, with_wrench: bool) -> Diagnostics<'_> {
        Diagnostics {
            reference: &self.st.reference,
            error: self.st.e.as_slice(),
            lambda_damping: with_inverse.then_some(self.st.damping_applied),
            sigma_min: with_inverse.then_some(self.st.sigma_min),
            wrench: with_wrench.then_some(self.st.wrench_ext),
        }
    }

    /// Length of [`TaskCore::filter_state`].
    pub const STATE_LEN: usize = 7;

    /// The force filter's state `[t_last, wrench_ext (6)]` (`t_last` NaN before the first reading).
    pub fn filter_state(&self) -> [Real; 7] {
        let w = &self.st.wrench_ext;
        [self.filter_t, w[0], w[1], w[2], w[3], w[4], w[5]]
    }

    /// Restores [`TaskCore::filter_state`] (`Error::Shape` for a wrong length, `Error::NonFinite` for a
    /// non-finite wrench, `Error::Invalid` for an infinite time).
    pub fn set_filter_state(&mut self, state: &[Real]) -> Result<()> {
        if state.len() != Self::STATE_LEN {
            return Err(Error::length("controller state", Self::STATE_LEN, state.len()));
        }
        crate::error::check_finite("controller state (filtered wrench)", &state[1..7])?;
        if state[0].is_infinite() {
            return Err(Error::invalid("controller state", "the time of the last reading must be finite (or NaN)"));
        }
        self.filter_t = state[0];
        self.st.wrench_ext.copy_from_slice(&state[1..7]);
        Ok(())
    }

    /// Clears the filter state.
    pub fn reset(&mut self) {
        self.filter_t = Real::NAN;
        self.st.wrench_ext = Vec6::zeros();
    }

    /// Evaluates what `needs` asks for at `input` in the right order: `h` (RNEA), the pose, twist, `J` and
    /// `Jdot qd` of the controlled frame (reusing the RNEA pass with [`Bias::Full`]), the wrench, then
    /// `Lambda`. Returns whether a force/torque reading was used. Errors: a required reading missing
    /// (naming `law`), a sensor frame out of range, a non-finite reading; `Error::Invalid` for a
    /// singular mass matrix when `Lambda` was asked for.
    pub fn evaluate(&mut self, law: &str, input: &ControlInput<'_>, needs: Needs) -> Result<bool> {
        let (q, qd) = (input.q, input.qd);
        let nq = self.model.nq;
        if q.len() != nq {
            return Err(Error::length("q", nq, q.len()));
        }
        if qd.len() != nq {
            return Err(Error::length("qd", nq, qd.len()));
        }
        match needs.bias {
            Bias::Full => {
                // h = C qd + g + tau_f(qd)
                let h = nonlinear_effects(&self.model, &mut self.data, q, qd);
                self.st.h.copy_from(h);
                add_friction_compensation(&self.model, qd, self.st.h.as_mut_slice());
                self.kinematics_after_bias(qd);
            }
            Bias::Gravity => {
                // h = g + tau_f(qd)
                let h = gravity_torques(&self.model, &mut self.data, q);
                self.st.h.copy_from(h);
                add_friction_compensation(&self.model, qd, self.st.h.as_mut_slice());
                self.kinematics(q, qd, false);
            }
            Bias::None => {
                self.st.h.fill(0.0);
                self.kinematics(q, qd, true);
            }
        }
        let has_ft = match needs.wrench {
            WrenchUse::Ignore => false,
            WrenchUse::Optional => self.read_wrench(input)?,
            WrenchUse::Required => {
                if !self.read_wrench(input)? {
                    return Err(Error::invalid(law, "needs a force/torque sensor reading (mount one)"));
                }
                true
            }
        };
        if needs.inertia && !self.task_inertia() {
            return Err(Error::invalid(law, "the mass matrix of the believed model is not positive definite"));
        }
        Ok(has_ft)
    }

    /// Pose, twist, `J` and (when `with_jdot`) `Jdot qd` of the controlled frame from scratch; leaves the
    /// placements of `q` in `data`. `Jdot qd` is the frame's world acceleration at `qdd = 0`, from one
    /// forward velocity/acceleration pass ([`frame_acceleration`]), not from a `6 x nq` `Jdot`.
    fn kinematics(&mut self, q: &[Real], qd: &[Real], with_jdot: bool) {
        let (model, data) = (&*self.model, &mut self.data);
        let frame = self.cfg.frame;
        if with_jdot {
            self.tmp.fill(0.0);
            let a = frame_acceleration(model, data, q, qd, self.tmp.as_slice(), frame, Reference::World);
            self.st.jdot_qd = motion_to_vec(&a);
            self.st.pose = frame_jacobian_after_fk(model, data, frame, Reference::World);
        } else {
            self.st.pose = frame_jacobian(model, data, q, frame, Reference::World);
            self.st.jdot_qd = Vec6::zeros();
        }
        self.finish_kinematics(qd);
    }

    /// The kinematics with `Jdot qd`, reusing the RNEA pass of `h` (same `q` and `qd`): RNEA leaves the
    /// placements, the body twists `v_i` and the body accelerations `a_i` at `qdd = 0` with the base
    /// accelerating at `-g`. With `v_f`, `a_f` the frame's (fixed on its body) in its own axes and `R` its
    /// orientation, the world acceleration of its origin at `qdd = 0` is
    /// `Jdot qd = [R (a_f,lin + w_f x v_f,lin) + g; R a_f,ang]` (the `+ g` removes the base's `-g`, which
    /// every body sees as the pure linear acceleration `R_i^T (-g)`).
    fn kinematics_after_bias(&mut self, qd: &[Real]) {
        let (model, data) = (&*self.model, &mut self.data);
        let frame = self.cfg.frame;
        self.st.pose = frame_jacobian_after_fk(model, data, frame, Reference::World);
        let fr = &model.frames[frame];
        let v_f = fr.joint_from_frame.inv_act_motion(&data.v[fr.joint]);
        let a_f = fr.joint_from_frame.inv_act_motion(&data.a[fr.joint]);
        let r = &self.st.pose.rot;
        let lin = r * (a_f.lin + v_f.ang.cross(&v_f.lin)) + model.gravity;
        let ang = r * a_f.ang;
        self.st.jdot_qd = Vec6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z);
        self.finish_kinematics(qd);
    }

    /// Copies `data.jacobian` into `jac` and sets `twist = J qd`.
    fn finish_kinematics(&mut self, qd: &[Real]) {
        self.st.jac.copy_from(&self.data.jacobian);
        let mut v = Vec6::zeros();
        for (k, &w) in qd.iter().enumerate() {
            let col = self.st.jac.column(k);
            for r in 0..6 {
                v[r] += col[r] * w;
            }
        }
        self.st.twist = v;
    }

    /// The pose error `e = [p_d - p; e_O]` and its rate towards `sample` (after [`TaskCore::evaluate`]);
    /// records the sample, the orientation maps and the reference pose. Errors: an Euler-angle
    /// representation singularity.
    pub fn track(&mut self, sample: &CartesianSample) -> Result<()> {
        let st = &mut self.st;
        let w = Vec3::new(st.twist[3], st.twist[4], st.twist[5]);
        let w_d = Vec3::new(sample.twist[3], sample.twist[4], sample.twist[5]);
        let alpha_d = Vec3::new(sample.acc[3], sample.acc[4], sample.acc[5]);
        let angular = self.cfg.mask[3..].iter().any(|&b| b);
        let (eo, eo_dot, maps) = if angular {
            orientation_error_and_rate(
                self.cfg.orientation,
                &sample.pose.rot,
                &w_d,
                &alpha_d,
                &st.pose.rot,
                &w,
                self.cfg.euler_tolerance,
            )?
        } else {
            (Vec3::zeros(), Vec3::zeros(), OrientationMaps::default())
        };
        let ep = sample.pose.trans - st.pose.trans;
        let vp = Vec3::new(sample.twist[0] - st.twist[0], sample.twist[1] - st.twist[1], sample.twist[2] - st.twist[2]);
        for r in 0..3 {
            st.e[r] = ep[r];
            st.e[r + 3] = eo[r];
            st.edot[r] = vp[r];
            st.edot[r + 3] = eo_dot[r];
        }
        for r in 0..6 {
            if !self.cfg.mask[r] {
                st.e[r] = 0.0;
                st.edot[r] = 0.0;
            }
        }
        st.maps = maps;
        st.sample = *sample;
        st.reference = pose_vector(&sample.pose);
        Ok(())
    }

    /// Projects the linear part of the error and its rate with `omega` (3x3, world axes): `e_lin <- omega
    /// e_lin` (a force law removes the force directions from its motion error).
    pub fn project_linear_error(&mut self, omega: &Mat3) {
        let st = &mut self.st;
        let el = omega * Vec3::new(st.e[0], st.e[1], st.e[2]);
        let edl = omega * Vec3::new(st.edot[0], st.edot[1], st.edot[2]);
        for r in 0..3 {
            st.e[r] = el[r];
            st.edot[r] = edl[r];
        }
    }

    /// The world task acceleration for an error-space command `v` (`[linear; angular]`, angular in the
    /// error's space): `a = [a_d + v_lin; alpha_d + v_ang]` for the world-axes errors,
    /// `[a_d + v_lin; T (phi_d'' + v_ang) + T' phi']` for the Euler angles.
    pub fn accel_command(&self, v: &Vec6) -> Vec6 {
        let s = &self.st.sample;
        let maps = &self.st.maps;
        let mut a = Vec6::zeros();
        for r in 0..3 {
            a[r] = s.acc[r] + v[r];
        }
        let ang = if self.cfg.orientation.is_euler() {
            maps.t * (maps.phiddot_d + Vec3::new(v[3], v[4], v[5])) + maps.tdot_phidot
        } else {
            Vec3::new(s.acc[3] + v[3], s.acc[4] + v[4], s.acc[5] + v[5])
        };
        a[3] = ang.x;
        a[4] = ang.y;
        a[5] = ang.z;
        a
    }

    /// An error-space generalised force `f` as a world wrench: the moment is `T^-T f_ang` for the Euler
    /// angles (equal power), `f_ang` otherwise.
    pub fn wrench_to_world(&self, f: &Vec6) -> Vec6 {
        if !self.cfg.orientation.is_euler() {
            return *f;
        }
        let n = self.st.maps.t_inv.transpose() * Vec3::new(f[3], f[4], f[5]);
        Vec6::new(f[0], f[1], f[2], n.x, n.y, n.z)
    }

    /// A world wrench in error space: the moment becomes `T^T n` for the Euler angles.
    pub fn wrench_to_error_space(&self, f: &Vec6) -> Vec6 {
        if !self.cfg.orientation.is_euler() {
            return *f;
        }
        let n = self.st.maps.t.transpose() * Vec3::new(f[3], f[4], f[5]);
        Vec6::new(f[0], f[1], f[2], n.x, n.y, n.z)
    }

    /// `tau = RNEA(q, qd, qdd) + tau_f(qd)` of the believed model (armature and joint friction included,
    /// [`crate::control::add_friction_compensation`]), with the core's scratch.
    pub fn inverse_dynamics(&mut self, q: &[Real], qd: &[Real], qdd: &[Real], tau: &mut [Real]) {
        let t = crate::algo::rnea::inverse_dynamics(&self.model, &mut self.data, q, qd, qdd, &[]);
        tau.copy_from_slice(t.as_slice());
        add_friction_compensation(&self.model, qd, tau);
    }

    /// `tau = h` (the bias torque of the last evaluation), the start of every task law's torque.
    pub fn start_torque(&self, tau: &mut [Real]) {
        tau.copy_from_slice(self.st.h.as_slice());
    }

    /// `tau += J_s^T f_s` for a world wrench (or task force) `f`, selected rows only.
    pub fn add_jt(&self, f: &Vec6, tau: &mut [Real]) {
        let st = &self.st;
        for (k, t) in tau.iter_mut().enumerate() {
            let mut s = 0.0;
            for i in 0..st.m {
                let r = st.rows[i];
                s += st.jac[(r, k)] * f[r];
            }
            *t += s;
        }
    }

    /// `tau += J_s^T Lambda (a - Jdot qd)_s` for a world task acceleration `a` (needs `Lambda`).
    pub fn add_jt_lambda(&self, a: &Vec6, tau: &mut [Real]) {
        let y = a - self.st.jdot_qd;
        self.add_jt_lambda_raw(&y, tau);
    }

    /// `tau += J_s^T Lambda y_s` for a world task acceleration `y` (no `Jdot qd` term; needs `Lambda`).
    pub fn add_jt_lambda_raw(&self, y: &Vec6, tau: &mut [Real]) {
        let st = &self.st;
        let mut x = Vec6::zeros();
        for i in 0..st.m {
            x[i] = y[st.rows[i]];
        }
        let f = st.lambda * x;
        let mut full = Vec6::zeros();
        for i in 0..st.m {
            full[st.rows[i]] = f[i];
        }
        self.add_jt(&full, tau);
    }

    /// The external wrench on the controlled frame from the F/T reading, in world axes with the moment about
    /// the frame's origin (after the kinematics): `f_w = R_s (f - b_f)`, `n_w = R_s (n - b_n) + (p_s - p_e)
    /// x f_w`, low-pass filtered. Stored in `wrench_ext`; `Ok(false)` without a reading.
    fn read_wrench(&mut self, input: &ControlInput<'_>) -> Result<bool> {
        let Some(ft) = input.sensors.ft else { return Ok(false) };
        let t = input.t;
        if ft.frame >= self.model.frames.len() {
            return Err(Error::invalid("force/torque sensor frame", format!("index {} out of range", ft.frame)));
        }
        crate::error::check_finite("force/torque reading", ft.wrench.as_slice())?;
        let x = frame_placement(&self.model, &self.data, ft.frame);
        let w = ft.wrench - self.cfg.filter.bias;
        let f = x.rot * Vec3::new(w[0], w[1], w[2]);
        let n = x.rot * Vec3::new(w[3], w[4], w[5]) + (x.trans - self.st.pose.trans).cross(&f);
        let raw = Vec6::new(f.x, f.y, f.z, n.x, n.y, n.z);
        let fc = self.cfg.filter.cutoff;
        if fc > 0.0 && self.filter_t.is_finite() {
            let dt = t - self.filter_t;
            if dt > 0.0 {
                // y += a (x - y), a = dt / (dt + 1 / (2 pi f_c))
                let a = dt / (dt + 1.0 / (std::f64::consts::TAU * fc));
                self.st.wrench_ext += (raw - self.st.wrench_ext) * a;
                self.filter_t = t;
            }
        } else {
            self.st.wrench_ext = raw;
            self.filter_t = t;
        }
        Ok(true)
    }
}

/// `[x, y, z, qw, qx, qy, qz]` of a pose.
fn pose_vector(p: &Se3) -> [Real; 7] {
    let qt = p.quat();
    [p.trans.x, p.trans.y, p.trans.z, qt[0], qt[1], qt[2], qt[3]]
}

/// A 6x6 gain matrix's checks: finite entries (`Error::NonFinite`).
pub fn check_gain(what: &str, k: &Mat6) -> Result<()> {
    crate::error::check_finite(what, k.as_slice())
}
