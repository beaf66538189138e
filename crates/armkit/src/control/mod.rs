//! Controllers: small types behind one trait, [`Controller`], usable in the simulator's loop (the fast
//! path: no Python per step) and on their own, so the same object drives a real robot's loop.
//!
//! A controller owns the robot model it *believes* (an `Arc<Model>` that may differ from the simulated
//! one: the "hats" of the course notes, `H_hat`, `h_hat`) and its own scratch [`Data`]. Each call sees
//! only a [`ControlInput`] (time, measured `q`, `qd` and the sensor readings) and writes the commanded
//! joint torques; its internal state (a PID's integral, an admittance loop's compliant pose) lives in the
//! controller and [`Controller::reset`] clears it. A controller never reaches into the simulator.
//!
//! References are a constant or a trajectory: [`JointReference`] in joint space, [`PoseReference`] in
//! task space.
//!
//! Joint-space laws: [`Pd`], [`PdGravity`], [`Pid`], [`Decentralized`], [`ComputedTorque`],
//! [`InverseDynamicsFeedForward`]; their analysis: [`pd_equilibrium`], [`state_space`],
//! [`closed_loop_matrix`].

pub mod admittance;
pub mod force;
pub mod ik_computed_torque;
pub mod impedance;
pub mod orientation;
pub mod task_common;
pub mod task_space;

use std::sync::Arc;

pub mod computed_torque;
pub mod decentralized;
pub mod equilibrium;
pub mod gains;
pub mod joint;
pub mod lqr;
pub mod pd;
pub mod pid;

pub use computed_torque::{ComputedTorque, InverseDynamicsFeedForward};
pub use decentralized::{Decentralized, JointGains};
pub use equilibrium::{closed_loop_matrix, closed_loop_poles, pd_equilibrium, state_space, Equilibrium};
pub use lqr::Lqr;
pub use pd::{Pd, PdGravity};
pub use pid::{AntiWindup, Pid, PidLaw, PidOptions};

use crate::math::{Real, Vec6};
use crate::spatial::Se3;
use crate::trajectory::{CartesianSample, CartesianTrajectory, JointTrajectory};
use crate::Result;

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

/// A feedback law `tau = f(t, q, qd, sensors; internal state)`.
///
/// Implementations allocate nothing in [`Controller::compute`].
pub trait Controller: Send + std::fmt::Debug {
    /// A short name of the law (e.g. `"PDGravity"`).
    fn name(&self) -> &'static str;
    /// Number of coordinates of the robot it controls (the length of `q`, `qd`, `tau`).
    fn nq(&self) -> usize;
    /// Writes the commanded joint torques `tau` (`nq`, N m or N) for `input`, updating the internal state.
    /// Errors are bad input (wrong lengths are checked by the caller; a non-finite result is reported by
    /// the simulator).
    fn compute(&mut self, input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()>;
    /// Clears the internal state (integrals, filters, compliant references) to its initial value.
    fn reset(&mut self);
    /// The reference of the last `compute` (e.g. `q_d`, `nq` entries; or a pose as position and
    /// quaternion `[x, y, z, qw, qx, qy, qz]`). Its length is fixed for the controller's life.
    fn reference(&self) -> &[Real];
    /// The tracking error of the last `compute` (e.g. `q_d - q`, `nq`; or a 6-D pose error). Fixed length.
    fn error(&self) -> &[Real];
    /// A copy with the same parameters and the same internal state (for batches of simulations).
    fn box_clone(&self) -> Box<dyn Controller>;
    /// The internal state as numbers (a PID's integral and filtered derivative, an admittance loop's
    /// compliant pose and velocity, the time of the last call, ...), for pickling and checkpoints;
    /// empty for a stateless law. `set_state(state())` restores it exactly.
    fn state(&self) -> Vec<Real> {
        Vec::new()
    }
    /// Restores a state written by [`Controller::state`] (an `Error::Shape` when its length is wrong).
    fn set_state(&mut self, state: &[Real]) -> Result<()> {
        if state.is_empty() {
            Ok(())
        } else {
            Err(crate::Error::length("controller state", 0, state.len()))
        }
    }
    /// For downcasting to the concrete type (the bindings read controller-specific diagnostics).
    fn as_any(&self) -> &dyn std::any::Any;
}

impl Clone for Box<dyn Controller> {
    fn clone(&self) -> Self {
        self.box_clone()
    }
}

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
