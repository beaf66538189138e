//! The machinery shared by every task-space and interaction controller: [`TaskCore`] evaluates, for one
//! control frame, the pose, twist, Jacobian `J` (world reference: origin velocity and angular velocity in
//! world axes), `Jdot qd`, the nonlinear effects `h = C qd + g`, the pose error in the chosen
//! [`OrientationError`], the damped task inertia `Lambda` with `J-bar`, the null-space posture torque and the
//! force/torque reading in world axes. All buffers are sized at construction: nothing allocates per step.
//!
//! Conventions: 6-vectors are `[linear; angular]`; the pose error is `e = [p_d - p; e_O]` and its rate
//! `e' = [v_d - v; e_O']` (see [`crate::control::orientation`]); a *mask* keeps a subset of the six world
//! axes (rows of `J`); the unselected rows are left free (they are not regulated).

use std::sync::Arc;

use crate::algo::crba::mass_matrix_after_placements;
use crate::algo::jacobian::{frame_acceleration, frame_jacobian, frame_jacobian_after_fk, motion_to_vec, Reference};
use crate::algo::kinematics::frame_placement;
use crate::algo::rnea::{gravity_torques, nonlinear_effects};
use crate::control::orientation::{orientation_error_and_rate, OrientationError, OrientationMaps};
use crate::control::{PoseReference, Sensors};
use crate::data::Data;
use crate::math::{DMat, DVec, Mat3, Mat6, Mat6X, Real, Vec3, Vec6};
use crate::model::Model;
use crate::spatial::rotation::exp_so3;
use crate::spatial::Se3;
use crate::trajectory::CartesianSample;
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

/// How the task inertia is damped near a singularity: with `A = J H^-1 J^T = V diag(s) V^T` (or
/// `A = J J^T` for a pseudo-inverse) and `s_min` its smallest eigenvalue, `d^2 = d_max^2 (1 - (s_min /
/// threshold)^2)` when `s_min < threshold` (else 0), and `A^-1` is replaced by `V diag(s / (s^2 + d^2)) V^T`
/// (continuous at the threshold, bounded at the singularity).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Damping {
    /// `d_max` (units of `A`'s eigenvalues).
    pub max: Real,
    /// `threshold` on `s_min`.
    pub threshold: Real,
}

impl Default for Damping {
    fn default() -> Self {
        Damping { max: 1e-2, threshold: 1e-2 }
    }
}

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

/// A symmetric positive semi-definite `m x m` block (top-left of `a`) inverted with the adaptive damping
/// of [`Damping`]: returns `(A^-1 padded with zeros, d, s_min)`. A fast path (Cholesky) skips the
/// eigen-decomposition when `trace(A^-1) < 1 / threshold`, which guarantees `s_min > threshold` (`s_min` is
/// then reported as its lower bound `1 / trace(A^-1)`).
pub fn damped_inverse(a: &Mat6, m: usize, damping: &Damping) -> (Mat6, Real, Real) {
    // pad the unselected block with a large multiple of the identity (it decouples and is discarded)
    let pad = 1e3 * damping.threshold.max(1.0);
    let mut full = Mat6::identity() * pad;
    full.view_mut((0, 0), (m, m)).copy_from(&a.view((0, 0), (m, m)));
    let mut out = Mat6::zeros();
    if let Some(ch) = full.cholesky() {
        let inv = ch.inverse();
        let tr: Real = (0..m).map(|k| inv[(k, k)]).sum();
        if tr * damping.threshold < 1.0 && tr.is_finite() {
            out.view_mut((0, 0), (m, m)).copy_from(&inv.view((0, 0), (m, m)));
            return (out, 0.0, if tr > 0.0 { 1.0 / tr } else { Real::INFINITY });
        }
    }
    // A^-1 ~ V diag(s / (s^2 + d^2)) V^T
    let eig = full.symmetric_eigen();
    let s_min = (0..6).map(|k| eig.eigenvalues[k]).fold(Real::INFINITY, Real::min).max(0.0);
    let d2 = if s_min < damping.threshold {
        let r = s_min / damping.threshold;
        damping.max * damping.max * (1.0 - r * r)
    } else {
        0.0
    };
    let mut inv = Mat6::zeros();
    for k in 0..6 {
        let s = eig.eigenvalues[k].max(0.0);
        let f = if s * s + d2 > 0.0 { s / (s * s + d2) } else { 0.0 };
        let v = eig.eigenvectors.column(k);
        inv += v * v.transpose() * f;
    }
    out.view_mut((0, 0), (m, m)).copy_from(&inv.view((0, 0), (m, m)));
    (out, d2.sqrt(), s_min)
}

/// The shared state and scratch of a task-space controller (see the module docs). Fields are the results
/// of the last evaluation.
#[derive(Clone, Debug)]
pub struct TaskCore {
    /// The model the controller believes.
    pub model: Arc<Model>,
    /// Its scratch.
    pub data: Data,
    /// The settings.
    pub cfg: TaskConfig,
    /// `world_from_frame` of the controlled frame.
    pub pose: Se3,
    /// Its twist `[v; w]`, world axes (`J qd`).
    pub twist: Vec6,
    /// The reference sample used for the error (for `Admittance`: the compliant reference).
    pub sample: CartesianSample,
    /// The pose error `[p_d - p; e_O]` (masked axes zero).
    pub e: Vec6,
    /// Its rate (masked axes zero).
    pub edot: Vec6,
    /// The orientation maps of the last error.
    pub maps: OrientationMaps,
    /// The frame Jacobian, world reference, `6 x nq`.
    pub jac: Mat6X,
    /// `Jdot qd` (world reference: the origin's classical acceleration and the angular acceleration at
    /// `qdd = 0`).
    pub jdot_qd: Vec6,
    /// `h = C(q, qd) qd + g(q)` or `g(q)` (whichever the law asked for), `nq`.
    pub h: DVec,
    /// The selected rows (first `m` entries).
    pub rows: [usize; 6],
    /// The number of selected rows.
    pub m: usize,
    /// `Lambda` (top-left `m x m`).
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
    pub reference_buf: [Real; 7],
    /// The filter's state: time of the last reading (NaN before the first).
    pub filter_t: Real,
    /// Scratch `nq`.
    pub tau0: DVec,
    /// Scratch `nq`.
    pub tmp: DVec,
}

impl TaskCore {
    /// A core for `model` and `cfg`. Errors: a frame index out of range, a posture of the wrong size, an
    /// empty mask, or a partial angular mask with an Euler-angle error.
    pub fn new(model: Arc<Model>, cfg: TaskConfig) -> Result<Self> {
        let nq = model.nq;
        if cfg.frame >= model.frames.len() {
            return Err(Error::invalid(
                "frame",
                format!("index {} out of range ({} frames)", cfg.frame, model.frames.len()),
            ));
        }
        if let Some(p) = &cfg.posture {
            if p.q0.len() != nq {
                return Err(Error::length("posture", nq, p.q0.len()));
            }
            if p.kp.shape() != (nq, nq) || p.kd.shape() != (nq, nq) {
                return Err(Error::invalid("posture_gain", format!("expected {nq} x {nq} gains")));
            }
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
        if !(cfg.euler_tolerance >= 0.0) || !(cfg.damping.max >= 0.0) || !(cfg.damping.threshold >= 0.0) {
            return Err(Error::invalid("damping", "damping, threshold and tolerance must be >= 0"));
        }
        if !(cfg.filter.cutoff >= 0.0) {
            return Err(Error::invalid("force_filter", "the cut-off frequency must be >= 0"));
        }
        let data = Data::new(&model);
        let sample = cfg.reference.eval(0.0);
        Ok(TaskCore {
            data,
            pose: Se3::identity(),
            twist: Vec6::zeros(),
            sample,
            e: Vec6::zeros(),
            edot: Vec6::zeros(),
            maps: OrientationMaps::default(),
            jac: Mat6X::zeros(nq),
            jdot_qd: Vec6::zeros(),
            h: DVec::zeros(nq),
            rows,
            m,
            lambda: Mat6::zeros(),
            a: Mat6::zeros(),
            jbar: DMat::zeros(nq, 6),
            damping_applied: 0.0,
            sigma_min: Real::INFINITY,
            wrench_ext: Vec6::zeros(),
            reference_buf: [0.0; 7],
            filter_t: Real::NAN,
            tau0: DVec::zeros(nq),
            tmp: DVec::zeros(nq),
            model,
            cfg,
        })
    }

    /// Length of [`TaskCore::state`].
    pub const STATE_LEN: usize = 7;

    /// The filter state `[t_last, wrench_ext (6)]`.
    pub fn state(&self) -> Vec<Real> {
        let mut s = vec![self.filter_t];
        s.extend_from_slice(self.wrench_ext.as_slice());
        s
    }

    /// Restores [`TaskCore::state`] (`Error::Shape` for a wrong length).
    pub fn set_state(&mut self, state: &[Real]) -> Result<()> {
        if state.len() != Self::STATE_LEN {
            return Err(Error::length("controller state", Self::STATE_LEN, state.len()));
        }
        self.filter_t = state[0];
        self.wrench_ext.copy_from_slice(&state[1..7]);
        Ok(())
    }

    /// Clears the filter state.
    pub fn reset(&mut self) {
        self.filter_t = Real::NAN;
        self.wrench_ext = Vec6::zeros();
    }

    /// `h = C qd + g` (`full`) or `g` into `self.h`. Run before [`TaskCore::kinematics`] (it overwrites
    /// the placements the latter needs).
    pub fn bias(&mut self, q: &[Real], qd: &[Real], full: bool) {
        let h = if full {
            nonlinear_effects(&self.model, &mut self.data, q, qd)
        } else {
            gravity_torques(&self.model, &mut self.data, q)
        };
        self.h.copy_from(h);
    }

    /// Pose, twist, `J` and (when `with_jdot`) `Jdot qd` of the controlled frame from scratch; leaves the
    /// placements of `q` in `data`. `Jdot qd` is the frame's world acceleration at `qdd = 0`, from one
    /// forward velocity/acceleration pass ([`frame_acceleration`]), not from a `6 x nq` `Jdot`.
    /// After [`TaskCore::bias`] with `full = true`, [`TaskCore::kinematics_after_bias`] gives the same
    /// results without repeating the forward pass.
    pub fn kinematics(&mut self, q: &[Real], qd: &[Real], with_jdot: bool) {
        let (model, data) = (&*self.model, &mut self.data);
        let frame = self.cfg.frame;
        if with_jdot {
            self.tmp.fill(0.0);
            let a = frame_acceleration(model, data, q, qd, self.tmp.as_slice(), frame, Reference::World);
            self.jdot_qd = motion_to_vec(&a);
            self.pose = frame_jacobian_after_fk(model, data, frame, Reference::World);
        } else {
            self.pose = frame_jacobian(model, data, q, frame, Reference::World);
            self.jdot_qd = Vec6::zeros();
        }
        self.finish_kinematics(qd);
    }

    /// [`TaskCore::kinematics`] with `Jdot qd`, reusing the pass of [`TaskCore::bias`] (`full = true`, same
    /// `q` and `qd`): RNEA leaves the placements, the body twists `v_i` and the body accelerations `a_i` at
    /// `qdd = 0` with the base accelerating at `-g`. With `v_f`, `a_f` the frame's (fixed on its body) in
    /// its own axes and `R` its orientation, the world acceleration of its origin at `qdd = 0` is
    /// `Jdot qd = [R (a_f,lin + w_f x v_f,lin) + g; R a_f,ang]` (the `+ g` removes the base's `-g`, which
    /// every body sees as the pure linear acceleration `R_i^T (-g)`).
    pub fn kinematics_after_bias(&mut self, qd: &[Real]) {
        let (model, data) = (&*self.model, &mut self.data);
        let frame = self.cfg.frame;
        self.pose = frame_jacobian_after_fk(model, data, frame, Reference::World);
        let fr = &model.frames[frame];
        let v_f = fr.joint_from_frame.inv_act_motion(&data.v[fr.joint]);
        let a_f = fr.joint_from_frame.inv_act_motion(&data.a[fr.joint]);
        let r = &self.pose.rot;
        let lin = r * (a_f.lin + v_f.ang.cross(&v_f.lin)) + model.gravity;
        let ang = r * a_f.ang;
        self.jdot_qd = Vec6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z);
        self.finish_kinematics(qd);
    }

    /// Copies `data.jacobian` into `jac` and sets `twist = J qd`.
    fn finish_kinematics(&mut self, qd: &[Real]) {
        self.jac.copy_from(&self.data.jacobian);
        let mut v = Vec6::zeros();
        for (k, &w) in qd.iter().enumerate() {
            let col = self.jac.column(k);
            for r in 0..6 {
                v[r] += col[r] * w;
            }
        }
        self.twist = v;
    }

    /// The pose error and its rate towards `sample` (after [`TaskCore::kinematics`]); fills `e`, `edot`,
    /// `maps`, `sample` and the reference buffer. Errors: an Euler-angle representation singularity.
    pub fn errors(&mut self, sample: &CartesianSample) -> Result<()> {
        let w = Vec3::new(self.twist[3], self.twist[4], self.twist[5]);
        let w_d = Vec3::new(sample.twist[3], sample.twist[4], sample.twist[5]);
        let alpha_d = Vec3::new(sample.acc[3], sample.acc[4], sample.acc[5]);
        let angular = self.cfg.mask[3..].iter().any(|&b| b);
        let (eo, eo_dot, maps) = if angular {
            orientation_error_and_rate(
                self.cfg.orientation,
                &sample.pose.rot,
                &w_d,
                &alpha_d,
                &self.pose.rot,
                &w,
                self.cfg.euler_tolerance,
            )?
        } else {
            (Vec3::zeros(), Vec3::zeros(), OrientationMaps::default())
        };
        let ep = sample.pose.trans - self.pose.trans;
        let vp = Vec3::new(
            sample.twist[0] - self.twist[0],
            sample.twist[1] - self.twist[1],
            sample.twist[2] - self.twist[2],
        );
        for r in 0..3 {
            self.e[r] = ep[r];
            self.e[r + 3] = eo[r];
            self.edot[r] = vp[r];
            self.edot[r + 3] = eo_dot[r];
        }
        for r in 0..6 {
            if !self.cfg.mask[r] {
                self.e[r] = 0.0;
                self.edot[r] = 0.0;
            }
        }
        self.maps = maps;
        self.sample = *sample;
        let qt = sample.pose.quat();
        self.reference_buf =
            [sample.pose.trans.x, sample.pose.trans.y, sample.pose.trans.z, qt[0], qt[1], qt[2], qt[3]];
        Ok(())
    }

    /// The world task acceleration for an error-space command `v` (`[linear; angular]`, angular in the
    /// error's space): `a = [a_d + v_lin; alpha_d + v_ang]` for the world-axes errors,
    /// `[a_d + v_lin; T (phi_d'' + v_ang) + T' phi']` for the Euler angles.
    pub fn accel_command(&self, v: &Vec6) -> Vec6 {
        let s = &self.sample;
        let mut a = Vec6::zeros();
        for r in 0..3 {
            a[r] = s.acc[r] + v[r];
        }
        let ang = if self.cfg.orientation.is_euler() {
            self.maps.t * (self.maps.phiddot_d + Vec3::new(v[3], v[4], v[5])) + self.maps.tdot_phidot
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
        let n = self.maps.t_inv.transpose() * Vec3::new(f[3], f[4], f[5]);
        Vec6::new(f[0], f[1], f[2], n.x, n.y, n.z)
    }

    /// A world wrench in error space: the moment becomes `T^T n` for the Euler angles.
    pub fn wrench_to_error_space(&self, f: &Vec6) -> Vec6 {
        if !self.cfg.orientation.is_euler() {
            return *f;
        }
        let n = self.maps.t.transpose() * Vec3::new(f[3], f[4], f[5]);
        Vec6::new(f[0], f[1], f[2], n.x, n.y, n.z)
    }

    /// `Lambda = (J_s H^-1 J_s^T)^-1` (damped, see [`Damping`]) and `J-bar = H^-1 J_s^T Lambda`, after
    /// [`TaskCore::kinematics`] (needs the placements of `q`). Returns false (and fills NaN) for a singular
    /// `H`.
    pub fn task_inertia(&mut self) -> bool {
        mass_matrix_after_placements(&self.model, &mut self.data);
        // the common arm sizes get a copy of the kernel with `nq` a constant (unrolled, no bounds checks)
        match self.model.nq {
            6 => self.task_inertia_kernel(6),
            7 => self.task_inertia_kernel(7),
            nq => self.task_inertia_kernel(nq),
        }
    }

    /// [`TaskCore::task_inertia`] after the mass matrix, for `nq` coordinates (inlined so that a constant
    /// `nq` specialises it).
    #[inline(always)]
    fn task_inertia_kernel(&mut self, nq: usize) -> bool {
        let data = &mut self.data;
        // H = L L^T (lower triangle of `l`, column-major slices: (i, j) at i + j nq)
        Data::ensure_square(&mut data.scratch_qq, nq);
        let l = data.scratch_qq.as_mut_slice();
        l.copy_from_slice(data.mass_matrix.as_slice());
        if !cholesky_lower(l, nq) {
            self.lambda.fill(Real::NAN);
            self.jbar.fill(Real::NAN);
            return false;
        }
        let l = &*l;
        // Y = L^-1 J_s^T (column c of Y in scratch_q6's column c), A = Y^T Y
        let m = self.m;
        let y = data.scratch_q6.as_mut_slice();
        for c in 0..m {
            let col = &mut y[c * nq..(c + 1) * nq];
            let jr = self.rows[c];
            for (k, v) in col.iter_mut().enumerate() {
                *v = self.jac[(jr, k)];
            }
            solve_lower(l, nq, col);
        }
        let mut a = Mat6::zeros();
        for r in 0..m {
            let yr = &y[r * nq..(r + 1) * nq];
            for c in 0..=r {
                let yc = &y[c * nq..(c + 1) * nq];
                let v: Real = yr.iter().zip(yc).map(|(p, q)| p * q).sum();
                a[(r, c)] = v;
                a[(c, r)] = v;
            }
        }
        let (lambda, d, s) = damped_inverse(&a, m, &self.cfg.damping);
        self.a = a;
        self.lambda = lambda;
        self.damping_applied = d;
        self.sigma_min = s;
        // J-bar = L^-T (Y Lambda)
        let jbar = self.jbar.as_mut_slice();
        jbar.fill(0.0);
        for c in 0..m {
            let col = &mut jbar[c * nq..(c + 1) * nq];
            for r in 0..m {
                let w = lambda[(r, c)];
                for (o, v) in col.iter_mut().zip(&y[r * nq..(r + 1) * nq]) {
                    *o += v * w;
                }
            }
            solve_upper_transposed(l, nq, col);
        }
        true
    }

    /// `tau += J_s^T f_s` for a world wrench (or task force) `f`, selected rows only.
    pub fn add_jt(&self, f: &Vec6, tau: &mut [Real]) {
        for (k, t) in tau.iter_mut().enumerate() {
            let mut s = 0.0;
            for i in 0..self.m {
                let r = self.rows[i];
                s += self.jac[(r, k)] * f[r];
            }
            *t += s;
        }
    }

    /// `tau += J_s^T Lambda (a - Jdot qd)_s` for a world task acceleration `a` (after
    /// [`TaskCore::task_inertia`]).
    pub fn add_jt_lambda(&self, a: &Vec6, tau: &mut [Real]) {
        let mut x = Vec6::zeros();
        for i in 0..self.m {
            x[i] = a[self.rows[i]] - self.jdot_qd[self.rows[i]];
        }
        let f = self.lambda * x;
        let mut full = Vec6::zeros();
        for i in 0..self.m {
            full[self.rows[i]] = f[i];
        }
        self.add_jt(&full, tau);
    }

    /// `tau += J_s^T Lambda y_s` for a world task acceleration `y` (no `Jdot qd` term; after
    /// [`TaskCore::task_inertia`]).
    pub fn add_jt_lambda_raw(&self, y: &Vec6, tau: &mut [Real]) {
        let mut x = Vec6::zeros();
        for i in 0..self.m {
            x[i] = y[self.rows[i]];
        }
        let f = self.lambda * x;
        let mut full = Vec6::zeros();
        for i in 0..self.m {
            full[self.rows[i]] = f[i];
        }
        self.add_jt(&full, tau);
    }

    /// The posture torque `tau_0 = K_p (q_0 - q) - K_d qd` (or acceleration, for `IKComputedTorque`) into
    /// `self.tau0`; false when there is no posture task.
    pub fn posture_raw(&mut self, q: &[Real], qd: &[Real]) -> bool {
        let Some(p) = &self.cfg.posture else { return false };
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

    /// `tau += N^T tau_0`, the posture torque through its projector (after [`TaskCore::task_inertia`] for
    /// the dynamic one). Nothing without a posture task.
    pub fn add_posture(&mut self, q: &[Real], qd: &[Real], tau: &mut [Real]) {
        if !self.posture_raw(q, qd) {
            return;
        }
        let projector = self.cfg.posture.as_ref().map(|p| p.projector).unwrap_or(Projector::Dynamic);
        let nq = q.len();
        // y = J-bar_s^T tau_0 (dynamic) or (J_s J_s^T)^-1 J_s tau_0 (kinematic), m entries
        let mut y = Vec6::zeros();
        match projector {
            Projector::Dynamic => {
                for i in 0..self.m {
                    y[i] = self.jbar.column(i).dot(&self.tau0);
                }
            }
            Projector::Kinematic => {
                let mut jjt = Mat6::zeros();
                let mut jt0 = Vec6::zeros();
                for i in 0..self.m {
                    let ri = self.rows[i];
                    for c in 0..self.m {
                        let rc = self.rows[c];
                        jjt[(i, c)] = (0..nq).map(|k| self.jac[(ri, k)] * self.jac[(rc, k)]).sum();
                    }
                    jt0[i] = (0..nq).map(|k| self.jac[(ri, k)] * self.tau0[k]).sum();
                }
                let (inv, _, _) = damped_inverse(&jjt, self.m, &self.cfg.damping);
                y = inv * jt0;
            }
        }
        // tau += tau_0 - J_s^T y
        for (k, t) in tau.iter_mut().enumerate() {
            let mut s = self.tau0[k];
            for i in 0..self.m {
                s -= self.jac[(self.rows[i], k)] * y[i];
            }
            *t += s;
        }
    }

    /// The external wrench on the controlled frame from the F/T reading, in world axes with the moment about
    /// the frame's origin (after [`TaskCore::kinematics`]): `f_w = R_s (f - b_f)`, `n_w = R_s (n - b_n) +
    /// (p_s - p_e) x f_w`, low-pass filtered. Stored in `wrench_ext`; `Ok(false)` without a reading.
    /// Errors: a sensor frame out of range, a non-finite reading.
    pub fn read_wrench(&mut self, t: Real, sensors: &Sensors) -> Result<bool> {
        let Some(ft) = sensors.ft else { return Ok(false) };
        if ft.frame >= self.model.frames.len() {
            return Err(Error::invalid("force/torque sensor frame", format!("index {} out of range", ft.frame)));
        }
        crate::error::check_finite("force/torque reading", ft.wrench.as_slice())?;
        let x = frame_placement(&self.model, &self.data, ft.frame);
        let w = ft.wrench - self.cfg.filter.bias;
        let f = x.rot * Vec3::new(w[0], w[1], w[2]);
        let n = x.rot * Vec3::new(w[3], w[4], w[5]) + (x.trans - self.pose.trans).cross(&f);
        let raw = Vec6::new(f.x, f.y, f.z, n.x, n.y, n.z);
        let fc = self.cfg.filter.cutoff;
        if fc > 0.0 && self.filter_t.is_finite() {
            let dt = t - self.filter_t;
            if dt > 0.0 {
                let a = dt / (dt + 1.0 / (std::f64::consts::TAU * fc));
                self.wrench_ext += (raw - self.wrench_ext) * a;
                self.filter_t = t;
            }
        } else {
            self.wrench_ext = raw;
            self.filter_t = t;
        }
        Ok(true)
    }
}

/// Cholesky `A = L L^T` in place of the lower triangle of the column-major `n x n` slice `a` (the upper
/// triangle is left as it was). False when a pivot is not positive (or NaN): `A` is not positive definite.
#[inline(always)]
fn cholesky_lower(a: &mut [Real], n: usize) -> bool {
    for j in 0..n {
        // L_jj = sqrt(A_jj - sum_k L_jk^2)
        let mut d = a[j + j * n];
        for k in 0..j {
            d -= a[j + k * n] * a[j + k * n];
        }
        if d.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return false;
        }
        let ljj = d.sqrt();
        a[j + j * n] = ljj;
        // column j below the diagonal: L_ij = (A_ij - sum_k L_ik L_jk) / L_jj
        for k in 0..j {
            let ljk = a[j + k * n];
            let (head, tail) = a.split_at_mut(j * n);
            let src = &head[k * n + j + 1..(k + 1) * n];
            for (dst, s) in tail[j + 1..n].iter_mut().zip(src) {
                *dst -= s * ljk;
            }
        }
        let inv = 1.0 / ljj;
        for v in &mut a[j * n + j + 1..(j + 1) * n] {
            *v *= inv;
        }
    }
    true
}

/// Solves `L y = b` in place, `L` the lower triangle of the column-major `n x n` slice `l`.
#[inline(always)]
fn solve_lower(l: &[Real], n: usize, b: &mut [Real]) {
    for j in 0..n {
        let yj = b[j] / l[j + j * n];
        b[j] = yj;
        for (bi, lij) in b[j + 1..n].iter_mut().zip(&l[j * n + j + 1..(j + 1) * n]) {
            *bi -= lij * yj;
        }
    }
}

/// Solves `L^T x = y` in place, `L` the lower triangle of the column-major `n x n` slice `l`.
#[inline(always)]
fn solve_upper_transposed(l: &[Real], n: usize, y: &mut [Real]) {
    for i in (0..n).rev() {
        let s: Real = l[i * n + i + 1..(i + 1) * n].iter().zip(&y[i + 1..n]).map(|(a, b)| a * b).sum();
        y[i] = (y[i] - s) / l[i + i * n];
    }
}

/// A sample displaced by a compliant offset: position `p_d + dx_lin`, rotation `exp(dx_ang) R_d` (world
/// axes), twist and acceleration plus `dx'` and `dx''`.
pub fn displaced_sample(s: &CartesianSample, dx: &Vec6, dxd: &Vec6, dxdd: &Vec6) -> CartesianSample {
    let rot: Mat3 = exp_so3(&Vec3::new(dx[3], dx[4], dx[5])) * s.pose.rot;
    let trans = s.pose.trans + Vec3::new(dx[0], dx[1], dx[2]);
    CartesianSample { pose: Se3::new(rot, trans), twist: s.twist + dxd, acc: s.acc + dxdd }
}

/// A 6x6 gain matrix's checks: finite entries (`Error::NonFinite`).
pub fn check_gain(what: &str, k: &Mat6) -> Result<()> {
    crate::error::check_finite(what, k.as_slice())
}
