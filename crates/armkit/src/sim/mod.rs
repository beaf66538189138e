//! The simulator: integrates the forward dynamics of a "true" model with joint friction, limits, torque
//! saturation, environment contact and a force/torque sensor, with a [`crate::control::Controller`] (or
//! any closure) in the loop.
//!
//! The design follows MuJoCo's `mjModel` / `mjData` split: an immutable [`SimModel`] (the true robot,
//! the environment, the joint effects, the sensor's description, the options; shared by `Arc` across the
//! runs of a batch) and a [`SimData`] (the state `(t, q, qd)`, every stage's outputs, the integrator's
//! buffers, the sensor's running state, the counts). One step, [`step::step`], calls one function per
//! stage in this order, each in its own file and each reading its inputs from and writing its outputs to
//! `SimData`:
//!
//! 1. [`passive`]: joint friction, damping and limit torques `tau_p(q, qd)` -> `forces.tau_passive`;
//! 2. [`contact`]: Hunt-Crossley contact forces and disturbance wrenches -> `forces.contacts`,
//!    `forces.wrenches`, `contact_wrench`;
//! 3. [`sensor`] (`sense`): the F/T reading `[R^T f; R^T n] + bias + noise`, low-passed -> `sensors`;
//! 4. [`control`]: `tau_cmd = controller(t, q, qd, sensors)` at control instants (held in between);
//! 5. [`actuate`]: `tau = clamp(tau_cmd, -tau_max, tau_max)`, the limit counts;
//! 6. [`integrator`] (`integrate`): `qdd = FD(q, qd, tau + tau_p, F)` from stages 1-2's forces (a
//!    documented precondition, as MuJoCo's RK4 reuses the step's `mj_forward`), then the integrator's
//!    step to `(q_next, qd_next)`; every later Runge-Kutta stage re-evaluates stages 1-2 at its own
//!    state with `tau` held; semi-implicit Euler solves `(H + A + dt D) qdd = tau - h - D qd + J^T F`
//!    (the viscous damping implicit);
//! 7. [`check`]: the new state is finite and below `max_velocity`, else `Error::Simulation`;
//! 8. [`record`]: the log row of the step's start state; then `(t, q, qd) <- (t + dt, q', qd')`.
//!
//! Nothing in a step allocates: every buffer is sized when the data is made. A run is a list of
//! [`Phase`]s with one clock and one log ([`run::run_phases_into`]); [`batch::run_batch`] runs many
//! initial states on the rayon pool, each worker with its own `SimData` and the one shared `SimModel`.
//! [`Simulation`] holds one of each for the callers that want a single object (the Python binding).

pub mod actuate;
pub mod batch;
pub mod check;
pub mod contact;
pub mod control;
pub mod data;
pub mod disturbance;
pub mod integrator;
pub mod joint_effects;
pub mod log;
pub mod model;
pub mod passive;
pub mod record;
pub mod run;
pub mod sensor;
pub mod step;

use std::sync::Arc;

use crate::control::{Controller, Sensors};
use crate::math::{Real, Vec6};
use crate::model::Model;
use crate::Result;

pub use batch::{run_batch, BatchFailure, BatchOptions};
pub use contact::{ContactForce, ContactPoint, Plane};
pub use data::{Forces, SimData};
pub use disturbance::{Disturbance, Pulse, WrenchProfile};
pub use integrator::{Acceleration, Integrator, Stepper};
pub use joint_effects::JointEffects;
pub use log::{Log, LogContent};
pub use model::{SimModel, SimOptions};
pub use record::Recorder;
pub use run::{new_phase_log, run_phases_into, steps_for, Phase, INTERRUPT_EVERY, MAX_STEPS};
pub use sensor::{ForceTorqueSensor, Rng, SensorState};
pub use step::{step, StepPlan};

/// A simulated robot: one [`SimModel`] (copy-on-write behind an `Arc`: the setters change this
/// simulation's copy only) and its [`SimData`]. See the module docs for the step.
#[derive(Clone, Debug)]
pub struct Simulation {
    model: Arc<SimModel>,
    data: SimData,
}

impl Simulation {
    /// A simulation of `model` at its neutral configuration at rest, with the default options and the
    /// model's joint effects (see [`JointEffects::from_model`]), no environment, no sensor.
    pub fn new(model: Arc<Model>) -> Self {
        let model = SimModel::new(model);
        let data = SimData::new(&model);
        Simulation { model: Arc::new(model), data }
    }

    /// The simulated (true) robot.
    pub fn model(&self) -> &Arc<Model> {
        self.model.robot()
    }

    /// The simulation's model (shared with the runs of a batch).
    pub fn sim_model(&self) -> &Arc<SimModel> {
        &self.model
    }

    /// The simulation's data: its state and every stage's last outputs.
    pub fn data(&self) -> &SimData {
        &self.data
    }

    /// The options.
    pub fn options(&self) -> &SimOptions {
        self.model.options()
    }

    /// Replaces the options (checked first, also that the clock advances: `t + dt > t`); the integrator
    /// restarts (RK45's step-size memory).
    pub fn set_options(&mut self, options: SimOptions) -> Result<()> {
        options.validate()?;
        SimData::check_clock(self.data.t, options.dt)?;
        Arc::make_mut(&mut self.model).set_options(options)?;
        self.data.fit_integrator(&self.model);
        Ok(())
    }

    /// The joint effects.
    pub fn effects(&self) -> &JointEffects {
        self.model.effects()
    }

    /// Replaces the joint effects (checked first).
    pub fn set_effects(&mut self, effects: JointEffects) -> Result<()> {
        Arc::make_mut(&mut self.model).set_effects(effects)?;
        self.data.fit_environment(&self.model);
        Ok(())
    }

    /// Sets the environment: planes and the contact spheres on the robot (frames checked).
    pub fn set_environment(&mut self, planes: Vec<Plane>, points: Vec<ContactPoint>) -> Result<()> {
        Arc::make_mut(&mut self.model).set_environment(planes, points)?;
        self.data.fit_environment(&self.model);
        Ok(())
    }

    /// The planes and contact points.
    pub fn environment(&self) -> (&[Plane], &[ContactPoint]) {
        (self.model.planes(), self.model.points())
    }

    /// Adds a wrench disturbance (frame checked).
    pub fn add_disturbance(&mut self, disturbance: Disturbance) -> Result<()> {
        Arc::make_mut(&mut self.model).add_disturbance(disturbance)?;
        self.data.fit_environment(&self.model);
        Ok(())
    }

    /// Removes every disturbance.
    pub fn clear_disturbances(&mut self) {
        Arc::make_mut(&mut self.model).clear_disturbances();
    }

    /// Mounts a force/torque sensor (frame checked; its noise sequence and filter start afresh), or
    /// removes it with `None`.
    pub fn set_sensor(&mut self, sensor: Option<ForceTorqueSensor>) -> Result<()> {
        Arc::make_mut(&mut self.model).set_sensor(sensor)?;
        self.data.fit_sensor(&self.model);
        Ok(())
    }

    /// The sensor, when mounted.
    pub fn sensor(&self) -> Option<&ForceTorqueSensor> {
        self.model.sensor()
    }

    /// The frame whose pose, twist and contact wrench the log reports (default the end effector).
    pub fn ee_frame(&self) -> usize {
        self.model.ee_frame()
    }

    /// Sets the frame the log reports (checked).
    pub fn set_ee_frame(&mut self, frame: usize) -> Result<()> {
        Arc::make_mut(&mut self.model).set_ee_frame(frame)
    }

    /// Time (s).
    pub fn t(&self) -> Real {
        self.data.t
    }
    /// Joint positions, `nq`.
    pub fn q(&self) -> &[Real] {
        &self.data.q
    }
    /// Joint velocities, `nq`.
    pub fn qd(&self) -> &[Real] {
        &self.data.qd
    }
    /// The acceleration at the start of the last step, `nq`.
    pub fn qdd(&self) -> &[Real] {
        &self.data.qdd
    }
    /// The torques applied during the last step (after saturation), `nq`.
    pub fn tau(&self) -> &[Real] {
        &self.data.tau
    }
    /// The sensor readings of the last step.
    pub fn sensors(&self) -> &Sensors {
        &self.data.sensors
    }
    /// The environment's wrench on the robot in the last step (world axes, about the ee origin).
    pub fn contact_wrench(&self) -> Vec6 {
        self.data.contact_wrench
    }
    /// Steps taken since the last [`Simulation::reset`].
    pub fn steps(&self) -> u64 {
        self.data.steps
    }
    /// Per coordinate: steps clipped at the effort limit, beyond a position limit, above the velocity
    /// limit (since the last reset or run start).
    pub fn counts(&self) -> (&[u64], &[u64], &[u64]) {
        (&self.data.saturation_count, &self.data.limit_count, &self.data.velocity_count)
    }

    /// Sets the time (finite, and small enough that a step advances it: `t + dt > t`).
    pub fn set_t(&mut self, t: Real) -> Result<()> {
        crate::error::check_finite("t", &[t])?;
        SimData::check_clock(t, self.options().dt)?;
        self.data.t = t;
        Ok(())
    }
    /// Sets the joint positions (`nq`, finite).
    pub fn set_q(&mut self, q: &[Real]) -> Result<()> {
        crate::error::check_vector("q", q, self.model().nq)?;
        self.data.q.copy_from_slice(q);
        Ok(())
    }
    /// Sets the joint velocities (`nq`, finite).
    pub fn set_qd(&mut self, qd: &[Real]) -> Result<()> {
        crate::error::check_vector("qd", qd, self.model().nq)?;
        self.data.qd.copy_from_slice(qd);
        Ok(())
    }

    /// Restarts at `t = 0` from `(q0, qd0)` (`None`: the neutral configuration, at rest): clears the
    /// counts, the step counter, the sensor's filter and noise sequence and RK45's step-size memory.
    pub fn reset(&mut self, q0: Option<&[Real]>, qd0: Option<&[Real]>) -> Result<()> {
        self.data.reset(&self.model, q0, qd0)
    }

    /// One step of `dt` with the commanded torques `tau_cmd` (`nq`, finite; saturated when enabled).
    pub fn step(&mut self, tau_cmd: &[Real]) -> Result<()> {
        crate::error::check_vector("tau", tau_cmd, self.model().nq)?;
        self.data.tau_cmd.copy_from_slice(tau_cmd);
        let plan = StepPlan { index: self.data.steps, control: false, record: None };
        step::step(&self.model, &mut self.data, None, plan)
    }

    /// One step of `dt` with `controller` in the loop (it runs when `steps % control_every == 0`).
    pub fn step_controlled(&mut self, controller: &mut dyn Controller) -> Result<()> {
        run::check_controller(&self.model, controller)?;
        let index = self.data.steps;
        let control = index.is_multiple_of(self.options().control_every as u64);
        step::step(&self.model, &mut self.data, Some(controller), StepPlan { index, control, record: None })
    }

    /// The number of steps of a run of `duration` seconds (see [`run::steps_for`]).
    pub fn steps_for(&self, duration: Real) -> Result<usize> {
        run::steps_for(&self.model, duration)
    }

    /// An empty log for a run of `nsteps` steps recording every `record_every` steps with `controller`.
    pub fn new_log(&self, nsteps: usize, record_every: usize, controller: Option<&dyn Controller>) -> Result<Log> {
        self.new_log_with(nsteps, record_every, controller, LogContent::Full)
    }

    /// [`Simulation::new_log`] recording `content` ([`LogContent::State`]: `t`, `q`, `qd` only).
    /// An `Error::OutOfMemory` when the log would not fit (see [`Log::with_content`]).
    pub fn new_log_with(
        &self,
        nsteps: usize,
        record_every: usize,
        controller: Option<&dyn Controller>,
        content: LogContent,
    ) -> Result<Log> {
        let phases = [Phase { steps: nsteps, controller: controller.map(|_| 0) }];
        self.new_phase_log(&phases, controller.as_slice(), record_every, content)
    }

    /// An empty log for the run of `phases` (see [`run::new_phase_log`]).
    pub fn new_phase_log(
        &self,
        phases: &[Phase],
        controllers: &[&dyn Controller],
        record_every: usize,
        content: LogContent,
    ) -> Result<Log> {
        run::new_phase_log(&self.model, phases, controllers, record_every, content)
    }

    /// Runs `duration` seconds from the current state with `controller` (or zero commanded torque),
    /// recording every `record_every` steps. The controller is reset first; the counts restart.
    ///
    /// Errors: bad arguments, or an `Error::Simulation` at the failed step (use [`Simulation::run_into`]
    /// to keep the log up to there).
    pub fn run(&mut self, duration: Real, controller: Option<&mut dyn Controller>, record_every: usize) -> Result<Log> {
        let nsteps = self.steps_for(duration)?;
        let mut log = self.new_log(nsteps, record_every, controller.as_deref())?;
        self.run_into(&mut log, nsteps, controller, record_every)?;
        Ok(log)
    }

    /// [`Simulation::run`] of `nsteps` steps into a log made by [`Simulation::new_log`]: on an error the
    /// log holds every row recorded before the failed step (with its derived quantities and counts).
    /// Allocates nothing.
    pub fn run_into(
        &mut self,
        log: &mut Log,
        nsteps: usize,
        controller: Option<&mut (dyn Controller + '_)>,
        record_every: usize,
    ) -> Result<()> {
        let phases = [Phase { steps: nsteps, controller: controller.as_ref().map(|_| 0) }];
        match controller {
            Some(c) => self.run_phases_into(log, &phases, &mut [c], record_every, None),
            None => self.run_phases_into(log, &phases, &mut [], record_every, None),
        }
    }

    /// Runs `phases` back to back from the current state into `log` (see [`run::run_phases_into`]).
    pub fn run_phases_into(
        &mut self,
        log: &mut Log,
        phases: &[Phase],
        controllers: &mut [&mut (dyn Controller + '_)],
        record_every: usize,
        interrupt: Option<&dyn Fn() -> bool>,
    ) -> Result<()> {
        run::run_phases_into(&self.model, &mut self.data, log, phases, controllers, record_every, interrupt)
    }
}
