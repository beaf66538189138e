//! [`SimModel`]: everything a simulation holds fixed during a run (the true robot, the environment, the
//! joint effects, the sensor's description and the step options), shared read-only (`Arc`) by every run
//! of a batch. Its setters check their input and keep the quantities derived from it in step.

use std::sync::Arc;

use super::contact::{ContactPoint, Plane};
use super::disturbance::Disturbance;
use super::integrator::Integrator;
use super::joint_effects::JointEffects;
use super::sensor::ForceTorqueSensor;
use crate::math::Real;
use crate::model::Model;
use crate::{Error, Result};

/// The step-wide options of a simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct SimOptions {
    /// The fixed time step (s), > 0 (default 1 ms).
    pub dt: Real,
    /// The integrator (default semi-implicit Euler).
    pub integrator: Integrator,
    /// RK45's relative tolerance (default 1e-10).
    pub rtol: Real,
    /// RK45's absolute tolerance (default 1e-12).
    pub atol: Real,
    /// The control period in steps, >= 1 (the controller runs at `t = k control_every dt`; default 1).
    pub control_every: usize,
    /// A speed above which the state counts as diverged (rad/s or m/s; default 1e4).
    pub max_velocity: Real,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            dt: 1e-3,
            integrator: Integrator::SemiImplicitEuler,
            rtol: 1e-10,
            atol: 1e-12,
            control_every: 1,
            max_velocity: 1e4,
        }
    }
}

impl SimOptions {
    /// Checks every field (an `Error::Invalid` naming it).
    pub fn validate(&self) -> Result<()> {
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(Error::invalid("dt", format!("{} is not a finite time step > 0", self.dt)));
        }
        for (what, v) in [("rtol", self.rtol), ("atol", self.atol)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid(what, format!("{v} is not > 0")));
            }
        }
        if self.control_every == 0 {
            return Err(Error::invalid("control_every", "must be >= 1"));
        }
        if !(self.max_velocity > 0.0) {
            return Err(Error::invalid("max_velocity", format!("{} is not > 0", self.max_velocity)));
        }
        Ok(())
    }
}

/// The immutable part of a simulation: what every step reads and no step writes.
#[derive(Clone, Debug)]
pub struct SimModel {
    robot: Arc<Model>,
    options: SimOptions,
    effects: JointEffects,
    planes: Vec<Plane>,
    points: Vec<ContactPoint>,
    disturbances: Vec<Disturbance>,
    sensor: Option<ForceTorqueSensor>,
    ee_frame: usize,
    /// True when the joint effects can exert no torque (no damping, no friction, limits off): the
    /// passive stage then leaves its zero torques alone.
    passive_free: bool,
    /// The implicit-damping diagonal `dt D` (`nq`) that joins the mass matrix when the integrator treats
    /// the viscous damping implicitly (semi-implicit Euler with some `D > 0`); empty otherwise.
    implicit: Vec<Real>,
}

impl SimModel {
    /// The model of a simulation of `robot` with the default options, the robot's joint effects
    /// ([`JointEffects::from_model`]), no environment, no sensor, the log's frame the end effector.
    pub fn new(robot: Arc<Model>) -> Self {
        let mut m = SimModel {
            options: SimOptions::default(),
            effects: JointEffects::from_model(&robot),
            planes: Vec::new(),
            points: Vec::new(),
            disturbances: Vec::new(),
            sensor: None,
            ee_frame: robot.end_effector,
            passive_free: false,
            implicit: Vec::new(),
            robot,
        };
        m.derive();
        m
    }

    /// Recomputes the derived fields from the others.
    fn derive(&mut self) {
        let e = &self.effects;
        self.passive_free = !e.limits && e.damping.iter().all(|&d| d == 0.0) && e.friction.iter().all(|&f| f == 0.0);
        self.implicit.clear();
        let dt = self.options.dt;
        if self.options.integrator == Integrator::SemiImplicitEuler && e.damping.iter().any(|&d| d > 0.0) {
            // E = dt D: (H + A + dt D) qdd = tau - h - D qd + J^T F
            self.implicit.extend(e.damping.iter().map(|&d| dt * d));
        }
    }

    /// The true robot.
    pub fn robot(&self) -> &Arc<Model> {
        &self.robot
    }
    /// The step options.
    pub fn options(&self) -> &SimOptions {
        &self.options
    }
    /// The joint effects.
    pub fn effects(&self) -> &JointEffects {
        &self.effects
    }
    /// The planes of the environment.
    pub fn planes(&self) -> &[Plane] {
        &self.planes
    }
    /// The spheres on the robot that touch the planes.
    pub fn points(&self) -> &[ContactPoint] {
        &self.points
    }
    /// The wrench disturbances.
    pub fn disturbances(&self) -> &[Disturbance] {
        &self.disturbances
    }
    /// The force/torque sensor's description, when one is mounted (its running state is in
    /// [`super::SimData`]).
    pub fn sensor(&self) -> Option<&ForceTorqueSensor> {
        self.sensor.as_ref()
    }
    /// The frame whose pose, twist and contact wrench the log reports.
    pub fn ee_frame(&self) -> usize {
        self.ee_frame
    }
    /// Whether the joint effects exert no torque at all (the passive stage is skipped).
    pub fn passive_free(&self) -> bool {
        self.passive_free
    }
    /// The diagonal `dt D` added to the mass matrix by an integrator implicit in the damping (empty:
    /// the damping is explicit, or zero).
    pub fn implicit_diagonal(&self) -> &[Real] {
        &self.implicit
    }
    /// The most contact forces one evaluation can produce (`planes x points`).
    pub fn max_contacts(&self) -> usize {
        self.planes.len() * self.points.len()
    }

    /// Replaces the options (checked first).
    pub fn set_options(&mut self, options: SimOptions) -> Result<()> {
        options.validate()?;
        self.options = options;
        self.derive();
        Ok(())
    }

    /// Replaces the joint effects (checked first).
    pub fn set_effects(&mut self, effects: JointEffects) -> Result<()> {
        effects.validate(self.robot.nq)?;
        self.effects = effects;
        self.derive();
        Ok(())
    }

    /// Sets the environment: planes and the contact spheres on the robot (frames, offsets, radii checked).
    pub fn set_environment(&mut self, planes: Vec<Plane>, points: Vec<ContactPoint>) -> Result<()> {
        let planes = planes.into_iter().map(Plane::validated).collect::<Result<Vec<_>>>()?;
        for p in &points {
            self.check_frame(p.frame, "contact frame")?;
            crate::error::check_finite("contact offset", p.offset.as_slice())?;
            if !(p.radius.is_finite() && p.radius >= 0.0) {
                return Err(Error::invalid("contact radius", format!("{} is not >= 0", p.radius)));
            }
        }
        self.planes = planes;
        self.points = points;
        Ok(())
    }

    /// Adds a wrench disturbance (frame checked).
    pub fn add_disturbance(&mut self, disturbance: Disturbance) -> Result<()> {
        self.check_frame(disturbance.frame, "disturbance frame")?;
        self.disturbances.push(disturbance);
        Ok(())
    }

    /// Removes every disturbance.
    pub fn clear_disturbances(&mut self) {
        self.disturbances.clear();
    }

    /// Mounts a force/torque sensor (frame checked), or removes it with `None`.
    pub fn set_sensor(&mut self, sensor: Option<ForceTorqueSensor>) -> Result<()> {
        if let Some(s) = &sensor {
            self.check_frame(s.frame, "sensor frame")?;
        }
        self.sensor = sensor;
        Ok(())
    }

    /// Sets the frame the log reports (checked).
    pub fn set_ee_frame(&mut self, frame: usize) -> Result<()> {
        self.check_frame(frame, "log frame")?;
        self.ee_frame = frame;
        Ok(())
    }

    /// An `Error::Invalid` when `frame` is not a frame of the robot.
    pub fn check_frame(&self, frame: usize, what: &str) -> Result<()> {
        let n = self.robot.frames.len();
        if frame >= n {
            return Err(Error::invalid(what, format!("frame index {frame} out of range for {n} frames")));
        }
        Ok(())
    }
}
