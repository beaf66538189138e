//! Controllers: small types behind one trait, [`Controller`], usable in the simulator's loop (the fast
//! path: no Python per step) and on their own, so the same object drives a real robot's loop.
//!
//! A controller owns the robot model it *believes* (an `Arc<Model>` that may differ from the simulated
//! one: the "hats" of the course notes, `H_hat`, `h_hat`) and its own scratch [`Data`](crate::Data). Each
//! call sees only a [`ControlInput`] (time, measured `q`, `qd` and the sensor readings) and writes the
//! commanded joint torques; its internal state (a PID's integral, an admittance loop's compliant pose)
//! lives in the controller and [`Controller::reset`] clears it. A controller never reaches into the
//! simulator. What it computed last is read through [`Controller::diagnostics`] (borrowed, no allocation).
//!
//! References are a constant or a trajectory: [`JointReference`] in joint space, [`PoseReference`] in
//! task space.
//!
//! The model-based laws (PD + gravity, computed torque, inverse-dynamics feed-forward, every task-space and
//! interaction law) compensate the joint friction of the model they believe, when it has any:
//! `tau_f(qd) = D qd + F_c tanh(qd / v_s)` ([`add_friction_compensation`], `D` = `model.damping`, `F_c` =
//! `model.friction`, `v_s` = [`FRICTION_VELOCITY`], the simulator's regularised sign). To leave it out,
//! give the controller a model whose `damping` and `friction` are zero.
//!
//! Layout:
//! - [`joint`]: one generic [`JointController`] over a [`JointLaw`]: [`Pd`], [`PdGravity`], [`Pid`],
//!   [`Decentralized`], [`ComputedTorque`], [`InverseDynamicsFeedForward`]; gain design ([`gains`]) and the
//!   analysis of the loop ([`pd_equilibrium`], [`state_space`], [`closed_loop_matrix`]).
//! - [`task`]: the frame quantities of one controlled frame ([`TaskCore`] evaluating a [`TaskState`]), the
//!   task inertia, the null-space posture, the orientation errors, and the motion laws [`TaskSpacePD`],
//!   [`OperationalSpace`], [`IKComputedTorque`].
//! - [`interaction`]: [`ForceMotion`] (direct and hybrid force control), [`Impedance`], [`Admittance`].

pub mod interaction;
pub mod joint;
pub mod lqr;
pub mod task;

use std::sync::Arc;

pub use interaction::{Admittance, ForceMotion, Impedance};
pub use joint::decentralized::{Decentralized, JointGains};
pub use joint::equilibrium::{closed_loop_matrix, closed_loop_poles, pd_equilibrium, state_space, Equilibrium};
pub use joint::pid::{AntiWindup, Pid, PidLaw, PidOptions};
pub use joint::{gains, ComputedTorque, InverseDynamicsFeedForward, JointController, JointLaw, Pd, PdGravity};
pub use lqr::Lqr;
pub use task::orientation::{self, OrientationError};
pub use task::{
    Damping, ForceFilter, IKComputedTorque, OperationalSpace, Posture, Projector, TaskConfig, TaskCore, TaskExtras,
    TaskLaw, TaskSpacePD, TaskState,
};

use crate::math::{Real, Vec6};
use crate::model::Model;
use crate::spatial::Se3;
use crate::trajectory::{CartesianSample, CartesianTrajectory, JointTrajectory};
use crate::Result;

/// The velocity scale `v_s` (rad/s or m/s) of the regularised Coulomb sign `tanh(qd / v_s)` used by the
/// controllers' friction compensation: the simulator's default `JointEffects::friction_velocity`, so that a
/// controller that believes the true model cancels the simulated friction exactly.
pub const FRICTION_VELOCITY: Real = 0.01;

/// Adds the believed model's joint friction torque at the velocity `qd` to `tau` (both `nq`):
/// `tau_k += D_k qd_k + F_k tanh(qd_k / v_s)` with `D = model.damping` (N m s/rad), `F = model.friction`
/// (N m) and `v_s` = [`FRICTION_VELOCITY`]; within 1 % of `F_k sign(qd_k)` for `|qd_k| > 2.65 v_s`. This is
/// the torque the motors must add to cancel the friction `-D qd - F tanh(qd / v_s)` that the simulator
/// applies. A model without friction adds nothing. Allocates nothing.
pub fn add_friction_compensation(model: &Model, qd: &[Real], tau: &mut [Real]) {
    for (k, (t, &v)) in tau.iter_mut().zip(qd).enumerate() {
        let (d, f) = (model.damping[k], model.friction[k]);
        // tau_f = D qd + F_c tanh(qd / v_s)
        if d != 0.0 {
            *t += d * v;
        }
        if f != 0.0 {
            *t += f * (v / FRICTION_VELOCITY).tanh();
        }
    }
}

/// A six-axis force/torque sensor reading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceTorqueReading {
    /// The frame the sensor is mounted on (an index into `model.frames`).
    pub frame: usize,
    /// The wrench `[f; n]` that the environment exerts on the tool, expressed in the sensor frame, moment
    /// about the sensor frame's origin (N, N m), after the sensor's bias, noise and filter.
    pub wrench: Vec6,
}

/// What the robot's sensors report at a control instant (besides `q` and `qd`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sensors {
    /// The force/torque sensor, when one is mounted.
    pub ft: Option<ForceTorqueReading>,
}

/// Everything a controller sees at one control instant.
#[derive(Clone, Copy, Debug)]
pub struct ControlInput<'a> {
    /// Time (s).
    pub t: Real,
    /// Measured joint positions, `nq`.
    pub q: &'a [Real],
    /// Measured joint velocities, `nq`.
    pub qd: &'a [Real],
    /// The other sensors.
    pub sensors: &'a Sensors,
}

/// What a controller computed at its last [`Controller::compute`] (before the first call: its value at
/// `t = 0` or zeros), borrowed from the controller, for the simulator's log and for Python.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Diagnostics<'a> {
    /// The reference (e.g. `q_d(t)`, `nq` entries; or a pose as position and quaternion
    /// `[x, y, z, qw, qx, qy, qz]`). Its length is fixed for the controller's life.
    pub reference: &'a [Real],
    /// The tracking error (e.g. `q_d - q`, `nq`; or the 6-D pose error `[p_d - p; e_O]`). Fixed length.
    pub error: &'a [Real],
    /// The damping `d` applied to the task inertia or the pseudo-inverse near a singularity (0 away from
    /// one); `None` for a law without a task inertia.
    pub lambda_damping: Option<Real>,
    /// The smallest eigenvalue of the inverted `J H^-1 J^T` (or `J J^T`), or its lower bound; `None` for a
    /// law without one.
    pub sigma_min: Option<Real>,
    /// The (filtered) external wrench `[f; n]` on the controlled frame, world axes, moment about the frame's
    /// origin (N, N m); `None` for a law that reads no force/torque sensor.
    pub wrench: Option<Vec6>,
}

/// A feedback law `tau = f(t, q, qd, sensors; internal state)`.
///
/// Implementations allocate nothing in [`Controller::compute`]. Cloning a `Box<dyn Controller>` copies
/// the parameters and the internal state (`dyn-clone`), for batches of simulations.
pub trait Controller: Send + std::fmt::Debug + dyn_clone::DynClone {
    /// A short name of the law (e.g. `"PDGravity"`).
    fn name(&self) -> &'static str;
    /// Number of coordinates of the robot it controls (the length of `q`, `qd`, `tau`).
    fn nq(&self) -> usize;
    /// Writes the commanded joint torques `tau` (`nq`, N m or N) for `input`, updating the internal state.
    /// Errors: bad input (wrong lengths), a missing sensor reading, and a non-finite torque from finite
    /// inputs (`Error::NonFinite`, e.g. gains of 1e308).
    fn compute(&mut self, input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()>;
    /// Clears the internal state (integrals, filters, compliant references) to its initial value.
    fn reset(&mut self);
    /// The internal state as numbers (a PID's integral and filtered derivative, an admittance loop's
    /// compliant pose and velocity, the time of the last call, ...), for pickling and checkpoints;
    /// empty for a stateless law. `set_state(state())` restores it exactly.
    fn state(&self) -> Vec<Real> {
        Vec::new()
    }
    /// Restores a state written by [`Controller::state`] (`Error::Shape` when its length is wrong,
    /// `Error::NonFinite` for non-finite entries where the state must be finite).
    fn set_state(&mut self, state: &[Real]) -> Result<()> {
        if state.is_empty() {
            Ok(())
        } else {
            Err(crate::Error::length("controller state", 0, state.len()))
        }
    }
    /// The reference, error and singularity/wrench figures of the last `compute` (see [`Diagnostics`]).
    fn diagnostics(&self) -> Diagnostics<'_>;
    /// Whether `compute` needs a force/torque reading in [`Sensors::ft`] (a simulator without a sensor
    /// refuses such a controller up front).
    fn needs_ft_sensor(&self) -> bool {
        false
    }
    /// Makes the reference of the following `compute` calls the sample `(q_d, qd_d, qdd_d)` (`nq` each)
    /// instead of the law's own reference, for a reference source that wraps the law (e.g.
    /// [`crate::trajectory::follower::TargetFollower`]). Allocates nothing. The default is
    /// `Error::Invalid`: a law that follows no joint reference (task-space laws, LQR).
    fn set_joint_reference(&mut self, q_d: &[Real], qd_d: &[Real], qdd_d: &[Real]) -> Result<()> {
        let _ = (q_d, qd_d, qdd_d);
        Err(crate::Error::invalid(self.name(), "this law takes no joint-space reference from a reference source"))
    }
}

dyn_clone::clone_trait_object!(Controller);

/// A joint-space reference: a constant configuration or a joint trajectory.
#[derive(Clone, Debug)]
pub enum JointReference {
    /// A fixed configuration (`nq`), zero velocity and acceleration.
    Constant(Vec<Real>),
    /// A trajectory followed in time.
    Trajectory(Arc<dyn JointTrajectory>),
}

impl JointReference {
    /// Number of coordinates.
    pub fn dof(&self) -> usize {
        match self {
            JointReference::Constant(q) => q.len(),
            JointReference::Trajectory(t) => t.dof(),
        }
    }

    /// Writes `q_d(t)`, `qd_d(t)`, `qdd_d(t)`.
    pub fn eval(&self, t: Real, q: &mut [Real], qd: &mut [Real], qdd: &mut [Real]) {
        match self {
            JointReference::Constant(c) => {
                q.copy_from_slice(c);
                qd.fill(0.0);
                qdd.fill(0.0);
            }
            JointReference::Trajectory(traj) => traj.eval(t, q, qd, qdd),
        }
    }
}

/// A task-space reference: a constant pose or a Cartesian trajectory.
#[derive(Clone, Debug)]
pub enum PoseReference {
    /// A fixed pose `world_from_target`, zero twist and acceleration.
    Constant(Se3),
    /// A trajectory followed in time.
    Trajectory(Arc<dyn CartesianTrajectory>),
}

impl PoseReference {
    /// The sample at time `t`.
    pub fn eval(&self, t: Real) -> CartesianSample {
        match self {
            PoseReference::Constant(pose) => CartesianSample { pose: *pose, twist: Vec6::zeros(), acc: Vec6::zeros() },
            PoseReference::Trajectory(traj) => traj.eval(t),
        }
    }
}
