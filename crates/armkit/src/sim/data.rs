//! [`SimData`]: everything a step writes: the state `(t, q, qd)`, each stage's outputs (the next stage's
//! inputs), the integrator's buffers, the sensor's running state and the counts. Sized once from a
//! [`SimModel`]; a step allocates nothing. Each run of a batch has its own.

use super::contact::ContactForce;
use super::integrator::Stepper;
use super::model::SimModel;
use super::sensor::SensorState;
use crate::algo::ExternalWrench;
use crate::control::Sensors;
use crate::data::Data;
use crate::math::{Real, Vec6};
use crate::{Error, Result};

/// The forces of one evaluation of the passive and contact stages at a state (the integrator's first
/// evaluation reads them; its later stages overwrite them at their own states).
#[derive(Clone, Debug, Default)]
pub struct Forces {
    /// Passive joint torques (friction, damping, limit spring-dampers), `nq`.
    pub tau_passive: Vec<Real>,
    /// Coordinates beyond a position limit, `nq`.
    pub at_limit: Vec<bool>,
    /// The active contacts (world frame).
    pub contacts: Vec<ContactForce>,
    /// The external wrenches on the robot: one per contact (first, in `contacts`' order), then one per
    /// disturbance.
    pub wrenches: Vec<ExternalWrench>,
}

/// The mutable part of a simulation (see the module docs of [`crate::sim`] for the stage that writes
/// each field).
#[derive(Clone, Debug)]
pub struct SimData {
    /// Time (s).
    pub t: Real,
    /// Joint positions, `nq`.
    pub q: Vec<Real>,
    /// Joint velocities, `nq`.
    pub qd: Vec<Real>,
    /// Steps taken since the last reset.
    pub steps: u64,
    /// The true robot's kinematics and dynamics scratch (placements, twists, ABA's buffers).
    pub kin: Data,
    /// Stages 1-2 (passive, contact): the forces at the state.
    pub forces: Forces,
    /// Stage 2 (contact): the environment's wrench on the robot, world axes, moment about the log
    /// frame's origin.
    pub contact_wrench: Vec6,
    /// Stage 3 (sense): the sensor readings the controller sees.
    pub sensors: Sensors,
    /// Stage 3 (sense): the force/torque sensor's noise sequence and filter (`None` without a sensor).
    pub sensor_state: Option<SensorState>,
    /// Stage 4 (control): the commanded torques, `nq` (held between control instants).
    pub tau_cmd: Vec<Real>,
    /// Stage 5 (actuate): the applied torques after saturation, `nq`.
    pub tau: Vec<Real>,
    /// Stage 6 (integrate): the acceleration at the step's start state, `nq`.
    pub qdd: Vec<Real>,
    /// Stage 6 (integrate): the state at the end of the step, `nq` each (committed after stage 7).
    pub q_next: Vec<Real>,
    /// See `q_next`.
    pub qd_next: Vec<Real>,
    /// Stage 6 (integrate): the integrator's stage buffers and step-size memory.
    pub stepper: Stepper,
    /// Stage 6 (integrate): `tau + tau_passive` of an evaluation, `nq`.
    pub tau_total: Vec<Real>,
    /// Stage 5 (actuate), per coordinate: steps clipped at the effort limit (since the last reset or
    /// run start).
    pub saturation_count: Vec<u64>,
    /// Likewise: steps beyond a position limit.
    pub limit_count: Vec<u64>,
    /// Likewise: steps above the velocity limit.
    pub velocity_count: Vec<u64>,
}

impl SimData {
    /// The data of `model` at the robot's neutral configuration at rest, `t = 0`.
    pub fn new(model: &SimModel) -> Self {
        let robot = model.robot();
        let nq = robot.nq;
        let o = model.options();
        let mut d = SimData {
            t: 0.0,
            q: robot.neutral(),
            qd: vec![0.0; nq],
            steps: 0,
            kin: Data::new(robot),
            forces: Forces {
                tau_passive: vec![0.0; nq],
                at_limit: vec![false; nq],
                contacts: Vec::new(),
                wrenches: Vec::new(),
            },
            contact_wrench: Vec6::zeros(),
            sensors: Sensors::default(),
            sensor_state: None,
            tau_cmd: vec![0.0; nq],
            tau: vec![0.0; nq],
            qdd: vec![0.0; nq],
            q_next: vec![0.0; nq],
            qd_next: vec![0.0; nq],
            stepper: Stepper::new(o.integrator, nq, o.rtol, o.atol),
            tau_total: vec![0.0; nq],
            saturation_count: vec![0; nq],
            limit_count: vec![0; nq],
            velocity_count: vec![0; nq],
        };
        d.fit_environment(model);
        d.fit_sensor(model);
        d
    }

    /// Sizes the contact and wrench buffers for `model`'s environment (the only allocation), and clears
    /// the passive torques when the joint effects exert none.
    pub fn fit_environment(&mut self, model: &SimModel) {
        let nc = model.max_contacts();
        self.forces.contacts = Vec::with_capacity(nc);
        self.forces.wrenches = Vec::with_capacity(nc + model.disturbances().len());
        if model.passive_free() {
            self.forces.tau_passive.fill(0.0);
            self.forces.at_limit.fill(false);
        }
    }

    /// Restarts the sensor's running state (and clears the readings) for `model`'s sensor.
    pub fn fit_sensor(&mut self, model: &SimModel) {
        self.sensor_state = model.sensor().map(|s| s.initial_state());
        self.sensors = Sensors::default();
    }

    /// A new integrator for `model`'s options (RK45's step-size memory restarts).
    pub fn fit_integrator(&mut self, model: &SimModel) {
        let o = model.options();
        self.stepper = Stepper::new(o.integrator, model.robot().nq, o.rtol, o.atol);
    }

    /// Restarts at `t = 0` from `(q0, qd0)` (`None`: the neutral configuration, at rest): clears the
    /// counts, the step counter, the sensor's filter and noise sequence and RK45's step-size memory.
    pub fn reset(&mut self, model: &SimModel, q0: Option<&[Real]>, qd0: Option<&[Real]>) -> Result<()> {
        let nq = model.robot().nq;
        if let Some(q) = q0 {
            crate::error::check_vector("q0", q, nq)?;
        }
        if let Some(qd) = qd0 {
            crate::error::check_vector("qd0", qd, nq)?;
        }
        match q0 {
            Some(q) => self.q.copy_from_slice(q),
            None => self.q.copy_from_slice(&model.robot().neutral()),
        }
        match qd0 {
            Some(qd) => self.qd.copy_from_slice(qd),
            None => self.qd.fill(0.0),
        }
        self.t = 0.0;
        self.steps = 0;
        self.clear_counts();
        self.stepper.h_last = 0.0;
        self.fit_sensor(model);
        Ok(())
    }

    /// Zeroes the saturation, limit and velocity counts.
    pub fn clear_counts(&mut self) {
        self.saturation_count.fill(0);
        self.limit_count.fill(0);
        self.velocity_count.fill(0);
    }

    /// Commits the step: `(t, q, qd) <- (t + dt, q_next, qd_next)`.
    pub fn advance(&mut self, dt: Real) {
        std::mem::swap(&mut self.q, &mut self.q_next);
        std::mem::swap(&mut self.qd, &mut self.qd_next);
        self.steps += 1;
        self.t += dt;
    }

    /// The `Error::Simulation` of the failed step `index` (at the current time), blaming coordinate
    /// `joint` if any.
    pub fn failure(&self, model: &SimModel, index: u64, joint: Option<usize>, message: String) -> Error {
        let names = &model.robot().coord_names;
        Error::Simulation { t: self.t, step: index, joint: joint.map(|k| (k, names[k].clone())), message }
    }

    /// An `Error::Invalid` when the clock could not advance from `t` at step `dt`: `t + dt == t` (a time
    /// so large that a step is below its rounding).
    pub fn check_clock(t: Real, dt: Real) -> Result<()> {
        if t + dt == t {
            return Err(Error::invalid(
                "t",
                format!("at t = {t} s a step of dt = {dt} s is below the clock's resolution (t + dt == t)"),
            ));
        }
        Ok(())
    }
}
