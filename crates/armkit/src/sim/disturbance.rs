//! External disturbances: wrenches on frames of the robot as functions of time (a push).

use std::fmt::Debug;

use crate::math::{Real, Vec6};
use crate::Result;

/// A wrench as a function of time, `[f; n]` in world axes, moment about the frame's origin (N, N m).
pub trait WrenchProfile: Send + Sync + Debug {
    /// The wrench at time `t` (s). An error stops the simulation (e.g. a Python callable that raised).
    fn wrench(&self, t: Real) -> Result<Vec6>;
    /// A copy (for batches of simulations).
    fn box_clone(&self) -> Box<dyn WrenchProfile>;
}

/// A constant wrench during `start <= t < end`, zero otherwise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pulse {
    /// The wrench `[f; n]`, world axes, moment about the frame's origin (N, N m).
    pub wrench: Vec6,
    /// When it starts (s).
    pub start: Real,
    /// When it ends (s), `>= start`.
    pub end: Real,
}

impl WrenchProfile for Pulse {
    fn wrench(&self, t: Real) -> Result<Vec6> {
        Ok(if t >= self.start && t < self.end { self.wrench } else { Vec6::zeros() })
    }
    fn box_clone(&self) -> Box<dyn WrenchProfile> {
        Box::new(*self)
    }
}

/// A disturbance: a wrench profile applied at a frame's origin.
#[derive(Debug)]
pub struct Disturbance {
    /// The frame (an index into `model.frames`).
    pub frame: usize,
    /// The wrench as a function of time.
    pub profile: Box<dyn WrenchProfile>,
}

impl Clone for Disturbance {
    fn clone(&self) -> Self {
        Disturbance { frame: self.frame, profile: self.profile.box_clone() }
    }
}
