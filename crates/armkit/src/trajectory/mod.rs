//! Trajectories: immutable values answering `eval(t)`, evaluated in Rust so that a controller follows them
//! inside the simulation loop with no Python in between.
//!
//! Two families share the same shape:
//! - [`JointTrajectory`]: `t -> (q, qd, qdd)` for a whole configuration (point-to-point laws, splines
//!   through via points);
//! - [`CartesianTrajectory`]: `t -> (pose, twist, acceleration)` of a frame (lines, arcs, via poses).
//!
//! On the closed interval `[0, duration]` both return the motion itself: at `t = duration` the end position,
//! velocity and acceleration of the profile (a quintic with `qd1 = 1` gives `qd(T) = 1`, a trapezoid
//! `qdd(T) = -a`). Outside it they are held constant: before `t = 0` the start with zero velocity and
//! acceleration, after `duration` the end with zero velocity and acceleration (also for laws given a
//! nonzero end velocity: the hold is a rest).
//!
//! Files: [`time_law`] (scalar rest-to-rest laws `s(t)`: cubic, quintic = minimum jerk, trapezoidal,
//! double-S), [`point_to_point`] (synchronised joint motions, polynomials with boundary conditions),
//! [`piecewise`] (per-coordinate piecewise polynomials), [`spline`] (cubic and quintic splines, LSPB
//! through via points), [`cartesian`] (lines, arcs and via poses in SE(3)).
//!
//! Trajectories are `Send + Sync` and shared by `Arc`: one trajectory can feed many controllers and many
//! simulations at once.

use crate::math::{Real, Vec6};
use crate::spatial::Se3;

pub mod cartesian;
pub mod follower;
pub mod piecewise;
pub mod point_to_point;
pub mod retime;
pub mod spline;
pub mod state_to_state;
pub mod time_law;
pub mod waypoints;

pub use cartesian::{CartesianLimits, PathTrajectory, PositionPath, Segment};
pub use follower::{ScheduledTarget, TargetFollower, TargetMailbox};
pub use piecewise::{Pieces, PiecewisePolynomial};
pub use point_to_point::{cubic_boundary, quintic_boundary, PointToPoint};
pub use retime::{retime, RetimeLimits, Retimed};
pub use spline::{lspb_via, spline, SplineKind};
pub use state_to_state::{JerkLimits, State, StateToState, Synchronize};
pub use time_law::{check_motion, NormalisedLimits, TimeLaw};
pub use waypoints::{WaypointMode, Waypoints};

/// A trajectory in joint space: a configuration, its velocity and its acceleration at every time.
pub trait JointTrajectory: Send + Sync + std::fmt::Debug {
    /// Number of coordinates (the length of `q`, `qd`, `qdd`).
    fn dof(&self) -> usize;
    /// The time (s) at which the motion ends; `eval(duration)` is the motion's end state, the hold follows.
    fn duration(&self) -> Real;
    /// Writes `q(t)`, `qd(t)`, `qdd(t)` (each `dof()` long; rad or m, per s, per s^2). Allocates nothing.
    fn eval(&self, t: Real, q: &mut [Real], qd: &mut [Real], qdd: &mut [Real]);
}

/// One sample of a Cartesian trajectory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CartesianSample {
    /// `world_from_target`: the desired pose of the frame.
    pub pose: Se3,
    /// The desired twist `[v; w]` in world axes: `v` the velocity of the frame's origin, `w` its angular
    /// velocity (consistent with `jacobian(reference="world")`).
    pub twist: Vec6,
    /// Its time derivative `[a; alpha]` in world axes (the classical acceleration of the origin and the
    /// angular acceleration).
    pub acc: Vec6,
}

/// A trajectory of a frame in the world: pose, twist and acceleration at every time.
pub trait CartesianTrajectory: Send + Sync + std::fmt::Debug {
    /// The time (s) at which the motion ends; `eval(duration)` is the motion's end state, the hold follows.
    fn duration(&self) -> Real;
    /// The sample at time `t` (s). Allocates nothing.
    fn eval(&self, t: Real) -> CartesianSample;
}
