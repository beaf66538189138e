//! The simulator: integrates the forward dynamics of a "true" model with joint friction, limits, torque
//! saturation, environment contact and a force/torque sensor, with a [`crate::control::Controller`] (or
//! any closure) in the loop.
//!
//! A [`Simulation`] owns the true model (`Arc<Model>`), the state `(t, q, qd)`, the environment (planes,
//! contact points, disturbances), the sensor and its own [`Data`]. Each step is one fixed pipeline, read
//! top to bottom in [`Simulation::step_pipeline`] (like MuJoCo's `mj_step`):
//!
//! 1. forces at the state: passive joint torques ([`joint_effects`]), contacts ([`contact`]),
//!    disturbances ([`disturbance`]);
//! 2. sense: the force/torque sensor reads the contact and disturbance wrenches on the tool ([`sensor`]);
//! 3. control, every `control_every` steps (zero-order hold in between);
//! 4. saturate at the effort limits;
//! 5. forward dynamics and integration ([`integrator`]): every Runge-Kutta stage recomputes the passive
//!    forces, contacts and disturbances at its own state with the control held; semi-implicit Euler solves
//!    `(H + A + dt D) qdd = tau - h - D qd + J^T F` (the viscous damping implicit);
//! 6. check the new state (a non-finite or runaway velocity stops the run with `Error::Simulation`);
//! 7. record into the [`Log`] (every `record_every` steps).
//!
//! Nothing in a step allocates: every buffer is sized when the simulation is built. A run is a list of
//! [`Phase`]s with one clock and one log ([`Simulation::run_phases_into`]); [`batch::run_batch`] runs many
//! simulations from many initial states on the rayon pool.

pub mod batch;
pub mod contact;
pub mod disturbance;
pub mod integrator;
pub mod joint_effects;
pub mod log;
pub mod sensor;

use std::sync::Arc;

use crate::algo::{self, ExternalWrench};
use crate::control::{ControlInput, Controller, ForceTorqueReading, Sensors};
use crate::data::Data;
use crate::math::{Real, Vec6};
use crate::model::Model;
use crate::{Error, Result};

pub use batch::{run_batch, BatchFailure, BatchOptions};
pub use contact::{ContactForce, ContactPoint, Plane};
pub use disturbance::{Disturbance, Pulse, WrenchProfile};
pub use integrator::{Acceleration, Integrator, Stepper};
pub use joint_effects::JointEffects;
pub use log::{Log, LogContent};
pub use sensor::{ForceTorqueSensor, Rng};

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

/// The physics a stage evaluates: the true model, the environment and their scratch buffers.
#[derive(Clone, Debug)]
pub struct Plant {
    /// The true model.
    pub model: Arc<Model>,
    /// Its scratch data.
    pub data: Data,
    /// Friction, limits, saturation.
    pub effects: JointEffects,
    /// The planes of the environment.
    pub planes: Vec<Plane>,
    /// The spheres on the robot that touch them.
    pub points: Vec<ContactPoint>,
    /// Wrench disturbances.
    pub disturbances: Vec<Disturbance>,
    /// The active contacts of the last evaluation.
    pub contacts: Vec<ContactForce>,
    /// Passive joint torques of the last evaluation, `nq`.
    pub tau_passive: Vec<Real>,
    /// Coordinates beyond a position limit in the last evaluation, `nq`.
    pub at_limit: Vec<bool>,
    wrenches: Vec<ExternalWrench>,
    tau_total: Vec<Real>,
    /// True when the forces in the buffers belong to the next evaluation's state (set by the pipeline
    /// after step 1, consumed by the first stage).
    ready: bool,
    /// True when the joint effects can exert no torque (no damping, no friction, limits off): the
    /// passive torques stay zero and are not evaluated (kept by [`Plant::set_effects`]).
    passive_free: bool,
    /// The implicit-damping diagonal `dt D` (`nq`) added to the mass matrix when the integrator treats
    /// the viscous damping implicitly (semi-implicit Euler); empty otherwise (kept by
    /// [`Plant::set_implicit`]).
    implicit: Vec<Real>,
}

impl Plant {
    fn new(model: Arc<Model>) -> Self {
        let nq = model.nq;
        Plant {
            data: Data::new(&model),
            effects: JointEffects::from_model(&model),
            planes: Vec::new(),
            points: Vec::new(),
            disturbances: Vec::new(),
            contacts: Vec::new(),
            tau_passive: vec![0.0; nq],
            at_limit: vec![false; nq],
            wrenches: Vec::new(),
            tau_total: vec![0.0; nq],
            ready: false,
            passive_free: false,
            implicit: Vec::new(),
            model,
        }
        .with_effects_flag()
    }

    fn with_effects_flag(mut self) -> Self {
        self.set_effects(self.effects.clone());
        self
    }

    /// Replaces the joint effects and clears the passive torques and limit flags when they exert none.
    fn set_effects(&mut self, effects: JointEffects) {
        let e = &effects;
        self.passive_free = !e.limits && e.damping.iter().all(|&d| d == 0.0) && e.friction.iter().all(|&f| f == 0.0);
        if self.passive_free {
            self.tau_passive.fill(0.0);
            self.at_limit.fill(false);
        }
        self.effects = effects;
    }

    /// Treats the viscous damping implicitly at step `dt` (`Some`: semi-implicit Euler) or explicitly
    /// (`None`): the diagonal `dt D` joins the mass matrix, `(H + dt D) qdd = tau - h - D qd + J^T F`.
    fn set_implicit(&mut self, dt: Option<Real>) {
        self.implicit.clear();
        if let Some(dt) = dt.filter(|_| self.effects.damping.iter().any(|&d| d > 0.0)) {
            self.implicit.extend(self.effects.damping.iter().map(|&d| dt * d));
        }
    }

    /// Sizes the contact and wrench buffers for the environment (the only allocation).
    fn reserve(&mut self) {
        let nc = self.planes.len() * self.points.len();
        self.contacts = Vec::with_capacity(nc);
        self.wrenches = Vec::with_capacity(nc + self.disturbances.len());
    }

    /// Stage 1 of the pipeline at `(t, q, qd)`: passive torques, contact forces and disturbance wrenches.
    pub fn forces(&mut self, t: Real, q: &[Real], qd: &[Real]) -> Result<()> {
        let model = &*self.model;
        if !self.passive_free {
            joint_effects::passive_torques(
                model,
                &mut self.data,
                &self.effects,
                q,
                qd,
                &mut self.tau_passive,
                &mut self.at_limit,
            );
        }
        self.wrenches.clear();
        self.contacts.clear();
        if !self.planes.is_empty() && !self.points.is_empty() {
            algo::forward_velocity(model, &mut self.data, q, qd);
            contact::contact_forces(
                model,
                &self.data,
                &self.planes,
                &self.points,
                self.effects.friction_velocity,
                &mut self.contacts,
                &mut self.wrenches,
            );
        }
        for d in self.disturbances.iter_mut() {
            let w = d.profile.wrench(t)?;
            if w.iter().any(|v| !v.is_finite()) {
                return Err(Error::invalid("disturbance", format!("non-finite wrench at t = {t}")));
            }
            self.wrenches.push(ExternalWrench::new(d.frame, w.fixed_rows::<3>(0).into(), w.fixed_rows::<3>(3).into()));
        }
        Ok(())
    }
}

impl Acceleration for Plant {
    /// `qdd = FD(q, qd, tau + tau_passive(q, qd), contacts(q, qd) + disturbances(t))`.
    fn accel(&mut self, t: Real, q: &[Real], qd: &[Real], tau: &[Real], qdd: &mut [Real]) -> Result<()> {
        if !std::mem::take(&mut self.ready) {
            self.forces(t, q, qd)?;
        }
        let tau_total = if self.passive_free {
            tau
        } else {
            for k in 0..tau.len() {
                self.tau_total[k] = tau[k] + self.tau_passive[k];
            }
            &self.tau_total[..]
        };
        let a = if self.implicit.is_empty() {
            algo::forward_dynamics(&self.model, &mut self.data, q, qd, tau_total, &self.wrenches)
        } else {
            algo::forward_dynamics_with_diagonal(
                &self.model,
                &mut self.data,
                q,
                qd,
                tau_total,
                &self.wrenches,
                &self.implicit,
            )
        };
        qdd.copy_from_slice(a.as_slice());
        Ok(())
    }
}

/// A simulated robot: the true model, its environment and sensor, the state `(t, q, qd)` and the
/// integrator. See the module docs for the step pipeline.
#[derive(Clone, Debug)]
pub struct Simulation {
    plant: Plant,
    options: SimOptions,
    stepper: Stepper,
    sensor: Option<ForceTorqueSensor>,
    t: Real,
    q: Vec<Real>,
    qd: Vec<Real>,
    q_next: Vec<Real>,
    qd_next: Vec<Real>,
    qdd: Vec<Real>,
    tau_cmd: Vec<Real>,
    tau: Vec<Real>,
    sensors: Sensors,
    contact_wrench: Vec6,
    steps: u64,
    saturation_count: Vec<u64>,
    limit_count: Vec<u64>,
    velocity_count: Vec<u64>,
    /// The frame whose pose, twist and contact wrench the log reports (default the model's end effector).
    pub ee_frame: usize,
}

impl Simulation {
    /// A simulation of `model` at its neutral configuration at rest, with the default options and the
    /// model's joint effects (see [`JointEffects::from_model`]), no environment, no sensor.
    pub fn new(model: Arc<Model>) -> Self {
        let nq = model.nq;
        let options = SimOptions::default();
        let q = model.neutral();
        Simulation {
            stepper: Stepper::new(options.integrator, nq, options.rtol, options.atol),
            options,
            sensor: None,
            t: 0.0,
            q,
            qd: vec![0.0; nq],
            q_next: vec![0.0; nq],
            qd_next: vec![0.0; nq],
            qdd: vec![0.0; nq],
            tau_cmd: vec![0.0; nq],
            tau: vec![0.0; nq],
            sensors: Sensors::default(),
            contact_wrench: Vec6::zeros(),
            steps: 0,
            saturation_count: vec![0; nq],
            limit_count: vec![0; nq],
            velocity_count: vec![0; nq],
            ee_frame: model.end_effector,
            plant: Plant::new(model),
        }
        .with_implicit()
    }

    fn with_implicit(mut self) -> Self {
        self.update_implicit();
        self
    }

    /// The simulated model.
    pub fn model(&self) -> &Arc<Model> {
        &self.plant.model
    }

    /// The options.
    pub fn options(&self) -> &SimOptions {
        &self.options
    }

    /// Replaces the options (checked first, also that the clock advances: `t + dt > t`).
    pub fn set_options(&mut self, options: SimOptions) -> Result<()> {
        options.validate()?;
        let old = std::mem::replace(&mut self.options, options);
        if let Err(e) = self.check_clock(self.t) {
            self.options = old;
            return Err(e);
        }
        self.stepper = Stepper::new(self.options.integrator, self.plant.model.nq, self.options.rtol, self.options.atol);
        self.update_implicit();
        Ok(())
    }

    /// The semi-implicit Euler treats the viscous damping implicitly; the other integrators explicitly.
    fn update_implicit(&mut self) {
        let dt = (self.options.integrator == Integrator::SemiImplicitEuler).then_some(self.options.dt);
        self.plant.set_implicit(dt);
    }

    /// The joint effects.
    pub fn effects(&self) -> &JointEffects {
        &self.plant.effects
    }

    /// Replaces the joint effects (checked first).
    pub fn set_effects(&mut self, effects: JointEffects) -> Result<()> {
        effects.validate(self.plant.model.nq)?;
        self.plant.set_effects(effects);
        self.update_implicit();
        Ok(())
    }

    /// Sets the environment: planes and the contact spheres on the robot (frames checked).
    pub fn set_environment(&mut self, planes: Vec<Plane>, points: Vec<ContactPoint>) -> Result<()> {
        let planes = planes.into_iter().map(Plane::validated).collect::<Result<Vec<_>>>()?;
        for p in &points {
            self.check_frame(p.frame, "contact frame")?;
            crate::error::check_finite("contact offset", p.offset.as_slice())?;
            if !(p.radius.is_finite() && p.radius >= 0.0) {
                return Err(Error::invalid("contact radius", format!("{} is not >= 0", p.radius)));
            }
        }
        self.plant.planes = planes;
        self.plant.points = points;
        self.plant.reserve();
        Ok(())
    }

    /// The planes and contact points.
    pub fn environment(&self) -> (&[Plane], &[ContactPoint]) {
        (&self.plant.planes, &self.plant.points)
    }

    /// Adds a wrench disturbance (frame checked).
    pub fn add_disturbance(&mut self, disturbance: Disturbance) -> Result<()> {
        self.check_frame(disturbance.frame, "disturbance frame")?;
        self.plant.disturbances.push(disturbance);
        self.plant.reserve();
        Ok(())
    }

    /// Removes every disturbance.
    pub fn clear_disturbances(&mut self) {
        self.plant.disturbances.clear();
    }

    /// Mounts a force/torque sensor (frame checked), or removes it with `None`.
    pub fn set_sensor(&mut self, sensor: Option<ForceTorqueSensor>) -> Result<()> {
        if let Some(s) = &sensor {
            self.check_frame(s.frame, "sensor frame")?;
        }
        self.sensor = sensor;
        self.sensors = Sensors::default();
        Ok(())
    }

    /// The sensor, when mounted.
    pub fn sensor(&self) -> Option<&ForceTorqueSensor> {
        self.sensor.as_ref()
    }

    fn check_frame(&self, frame: usize, what: &str) -> Result<()> {
        let n = self.plant.model.frames.len();
        if frame >= n {
            return Err(Error::invalid(what, format!("frame index {frame} out of range for {n} frames")));
        }
        Ok(())
    }

    /// Time (s).
    pub fn t(&self) -> Real {
        self.t
    }
    /// Joint positions, `nq`.
    pub fn q(&self) -> &[Real] {
        &self.q
    }
    /// Joint velocities, `nq`.
    pub fn qd(&self) -> &[Real] {
        &self.qd
    }
    /// The acceleration at the start of the last step, `nq`.
    pub fn qdd(&self) -> &[Real] {
        &self.qdd
    }
    /// The torques applied during the last step (after saturation), `nq`.
    pub fn tau(&self) -> &[Real] {
        &self.tau
    }
    /// The sensor readings of the last step.
    pub fn sensors(&self) -> &Sensors {
        &self.sensors
    }
    /// The environment's wrench on the robot in the last step (world axes, about the ee origin).
    pub fn contact_wrench(&self) -> Vec6 {
        self.contact_wrench
    }
    /// Steps taken since the last [`Simulation::reset`].
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Per coordinate: steps clipped at the effort limit, beyond a position limit, above the velocity
    /// limit (since the last reset or run start).
    pub fn counts(&self) -> (&[u64], &[u64], &[u64]) {
        (&self.saturation_count, &self.limit_count, &self.velocity_count)
    }

    /// Sets the time (finite, and small enough that a step advances it: `t + dt > t`).
    pub fn set_t(&mut self, t: Real) -> Result<()> {
        crate::error::check_finite("t", &[t])?;
        self.check_clock(t)?;
        self.t = t;
        Ok(())
    }
    /// Sets the joint positions (`nq`, finite).
    pub fn set_q(&mut self, q: &[Real]) -> Result<()> {
        crate::error::check_vector("q", q, self.plant.model.nq)?;
        self.q.copy_from_slice(q);
        Ok(())
    }
    /// Sets the joint velocities (`nq`, finite).
    pub fn set_qd(&mut self, qd: &[Real]) -> Result<()> {
        crate::error::check_vector("qd", qd, self.plant.model.nq)?;
        self.qd.copy_from_slice(qd);
        Ok(())
    }

    /// Restarts at `t = 0` from `(q0, qd0)` (`None`: the neutral configuration, at rest): clears the
    /// counts, the step counter, the sensor's filter and noise sequence and RK45's step-size memory.
    pub fn reset(&mut self, q0: Option<&[Real]>, qd0: Option<&[Real]>) -> Result<()> {
        let nq = self.plant.model.nq;
        if let Some(q) = q0 {
            crate::error::check_vector("q0", q, nq)?;
        }
        if let Some(qd) = qd0 {
            crate::error::check_vector("qd0", qd, nq)?;
        }
        match q0 {
            Some(q) => self.q.copy_from_slice(q),
            None => self.q = self.plant.model.neutral(),
        }
        match qd0 {
            Some(qd) => self.qd.copy_from_slice(qd),
            None => self.qd.fill(0.0),
        }
        self.t = 0.0;
        self.steps = 0;
        self.clear_counts();
        self.stepper.h_last = 0.0;
        if let Some(s) = self.sensor.as_mut() {
            s.reset();
        }
        self.sensors = Sensors::default();
        Ok(())
    }

    fn clear_counts(&mut self) {
        self.saturation_count.fill(0);
        self.limit_count.fill(0);
        self.velocity_count.fill(0);
    }

    /// One step of `dt` with the commanded torques `tau_cmd` (`nq`, finite; saturated when enabled).
    pub fn step(&mut self, tau_cmd: &[Real]) -> Result<()> {
        crate::error::check_vector("tau", tau_cmd, self.plant.model.nq)?;
        self.tau_cmd.copy_from_slice(tau_cmd);
        let step = self.steps;
        self.step_pipeline(None, step)
    }

    /// One step of `dt` with `controller` in the loop (it runs when `steps % control_every == 0`).
    pub fn step_controlled(&mut self, controller: &mut dyn Controller) -> Result<()> {
        self.check_controller(controller)?;
        let step = self.steps;
        self.step_pipeline(Some(controller), step)
    }

    fn check_controller(&self, controller: &dyn Controller) -> Result<()> {
        let nq = self.plant.model.nq;
        if controller.nq() != nq {
            return Err(Error::Shape {
                what: format!("controller '{}'", controller.name()),
                expected: format!("{nq} coordinates"),
                got: format!("{} coordinates", controller.nq()),
            });
        }
        if controller.needs_ft_sensor() && self.sensor.is_none() {
            return Err(Error::invalid(
                "controller",
                format!("'{}' needs a force/torque sensor: build the simulation with one", controller.name()),
            ));
        }
        Ok(())
    }

    /// The error of a failed step `step` (at the current time), blaming coordinate `joint` if any.
    fn fail(&self, step: u64, joint: Option<usize>, message: String) -> Error {
        let model = &self.plant.model;
        Error::Simulation { t: self.t, step, joint: joint.map(|k| (k, model.coord_names[k].clone())), message }
    }

    /// The step pipeline (see the module docs). `step` is the index used for the control period and in
    /// errors. On an error the state is left at the start of the failed step.
    pub fn step_pipeline<'c>(&mut self, controller: Option<&mut (dyn Controller + 'c)>, step: u64) -> Result<()> {
        let control_now = step.is_multiple_of(self.options.control_every as u64);
        self.pipeline(controller, step, control_now)
    }

    /// The step pipeline; the controller runs when `control_now`.
    fn pipeline<'c>(
        &mut self,
        controller: Option<&mut (dyn Controller + 'c)>,
        step: u64,
        control_now: bool,
    ) -> Result<()> {
        let dt = self.options.dt;
        // 1. forces at the state: passive torques, contacts, disturbances
        if let Err(e) = self.plant.forces(self.t, &self.q, &self.qd) {
            return Err(self.fail(step, None, format!("{e}")));
        }
        self.contact_wrench = if self.plant.contacts.is_empty() {
            Vec6::zeros()
        } else {
            let ee_origin = contact::world_from_joint_frame_origin(&self.plant.model, &self.plant.data, self.ee_frame);
            contact::total_wrench(&self.plant.contacts, &ee_origin)
        };
        // 2. sense
        if let Some(s) = self.sensor.as_mut() {
            let disturbances = &self.plant.wrenches[self.plant.contacts.len()..];
            let w = s.true_wrench(&self.plant.model, &self.plant.data, &self.plant.contacts, disturbances);
            let wrench = s.sample(&w, dt);
            self.sensors.ft = Some(ForceTorqueReading { frame: s.frame, wrench });
        }
        // 3. control (zero-order hold between control instants)
        if let Some(c) = controller {
            if control_now {
                let input = ControlInput { t: self.t, q: &self.q, qd: &self.qd, sensors: &self.sensors };
                if let Err(e) = c.compute(&input, &mut self.tau_cmd) {
                    return Err(self.fail(step, None, format!("controller '{}' failed: {e}", c.name())));
                }
                if let Some(k) = self.tau_cmd.iter().position(|v| !v.is_finite()) {
                    let msg = format!("controller '{}' returned a non-finite torque ({})", c.name(), self.tau_cmd[k]);
                    return Err(self.fail(step, Some(k), msg));
                }
            }
        }
        // 4. saturate; count limits and speeds at the state
        let nq = self.q.len();
        {
            let model = &*self.plant.model;
            let sat = self.plant.effects.saturate;
            joint_effects::saturate(model, sat, &self.tau_cmd, &mut self.tau, &mut self.saturation_count);
            joint_effects::count_velocity_violations(model, &self.qd, &mut self.velocity_count);
        }
        for k in 0..nq {
            if self.plant.at_limit[k] {
                self.limit_count[k] += 1;
            }
        }
        // 5. forward dynamics and integration (the first stage reuses the forces of 1.)
        self.plant.ready = true;
        let r = self.stepper.step(
            &mut self.plant,
            self.t,
            dt,
            &self.q,
            &self.qd,
            &self.tau,
            &mut self.q_next,
            &mut self.qd_next,
            &mut self.qdd,
        );
        self.plant.ready = false;
        if let Err(e) = r {
            return Err(self.fail(step, None, format!("{e}")));
        }
        // 6. check the new state
        let vmax = self.options.max_velocity;
        let bad = (0..nq)
            .find(|&k| !self.q_next[k].is_finite() || !self.qd_next[k].is_finite() || self.qd_next[k].abs() > vmax);
        if let Some(k) = bad {
            let hint = self.stiff_damping_hint();
            let msg = format!(
                "the state diverged (q = {}, qd = {} after the step; max_velocity = {vmax}); {hint}",
                self.q_next[k], self.qd_next[k]
            );
            return Err(self.fail(step, Some(k), msg));
        }
        std::mem::swap(&mut self.q, &mut self.q_next);
        std::mem::swap(&mut self.qd, &mut self.qd_next);
        self.steps += 1;
        self.t += dt;
        Ok(())
    }

    /// The advice of a divergence: with an explicit integrator and a stiff viscous damping at the state
    /// (`dt D_k / H_kk(q) > 1`; explicit Euler is unstable beyond 2, RK4 beyond 2.79), it names the joint
    /// and suggests the semi-implicit Euler (implicit in the damping) or a smaller dt.
    fn stiff_damping_hint(&mut self) -> String {
        let generic = "try a smaller dt or another integrator".to_string();
        let plant = &mut self.plant;
        if self.options.integrator == Integrator::SemiImplicitEuler || plant.effects.damping.iter().all(|&d| d == 0.0) {
            return generic;
        }
        let dt = self.options.dt;
        let h = algo::mass_matrix(&plant.model, &mut plant.data, &self.q);
        let (k, r) = (0..self.q.len())
            .map(|k| (k, dt * plant.effects.damping[k] / h[(k, k)]))
            .fold((0, 0.0), |best, x| if x.1 > best.1 { x } else { best });
        if !(r > 1.0) {
            return generic;
        }
        format!(
            "the joint damping is too stiff for the explicit integrator '{}' at dt = {dt} s (dt D / H_kk = {r:.3} at \
             joint {k} '{}'; explicit Euler is unstable above 2, RK4 above 2.79): use integrator='semi_implicit_euler', \
             which treats the damping implicitly, or a smaller dt",
            self.options.integrator.name(),
            plant.model.coord_names[k]
        )
    }

    /// The number of steps of a run of `duration` seconds: `round(duration / dt)` (an `Error::Invalid`
    /// for a negative or non-finite duration, or one of more than [`MAX_STEPS`] steps).
    pub fn steps_for(&self, duration: Real) -> Result<usize> {
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(Error::invalid("duration", format!("{duration} is not a finite time >= 0")));
        }
        let dt = self.options.dt;
        let n = (duration / dt).round();
        if !(n <= MAX_STEPS as Real) {
            return Err(Error::invalid(
                "duration",
                format!("{duration} s at dt = {dt} s is {n:e} steps, more than the {MAX_STEPS:e} one run may take"),
            ));
        }
        Ok(n as usize)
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

    /// An empty log for the run of `phases` (their controllers indexed into `controllers`): room for
    /// `ceil(sum steps / record_every)` rows, the reference and error as wide as the widest controller's.
    pub fn new_phase_log(
        &self,
        phases: &[Phase],
        controllers: &[&dyn Controller],
        record_every: usize,
        content: LogContent,
    ) -> Result<Log> {
        if record_every == 0 {
            return Err(Error::invalid("record_every", "must be >= 1"));
        }
        let nsteps = total_steps(phases)?;
        let (mut nref, mut nerr) = (0, 0);
        for p in phases {
            if let Some(i) = p.controller {
                let c = controllers.get(i).ok_or_else(|| Error::invalid("phase", format!("no controller {i}")))?;
                nref = nref.max(c.diagnostics().reference.len());
                nerr = nerr.max(c.diagnostics().error.len());
            }
        }
        Log::with_content(self.plant.model.nq, nsteps.div_ceil(record_every), nref, nerr, content)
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

    /// Runs `phases` back to back from the current state, with one clock, one state and one log
    /// (`log.phase` holds each row's phase index): phase `p` takes `phases[p].steps` steps with the
    /// controller `controllers[phases[p].controller]` (reset at the start of the phase, as [`Simulation::run`]
    /// does; `None`: zero commanded torque). The control period restarts with each phase (its controller
    /// runs at the phase's first step); the recording period and the counts run over the whole run.
    /// Rows of a phase whose controller's reference or error is narrower than the log's are NaN-padded.
    ///
    /// `interrupt`, polled every [`INTERRUPT_EVERY`] steps, stops the run with an `Error::Simulation`
    /// ("interrupted") when it returns true. On an error the log holds every row recorded before the
    /// failed step. Allocates nothing (for a log made by [`Simulation::new_phase_log`]).
    pub fn run_phases_into(
        &mut self,
        log: &mut Log,
        phases: &[Phase],
        controllers: &mut [&mut (dyn Controller + '_)],
        record_every: usize,
        interrupt: Option<&dyn Fn() -> bool>,
    ) -> Result<()> {
        if record_every == 0 {
            return Err(Error::invalid("record_every", "must be >= 1"));
        }
        let nsteps = total_steps(phases)?;
        if log.capacity() < nsteps.div_ceil(record_every) || log.nq != self.plant.model.nq {
            return Err(Error::invalid("log", "too small for this run (make it with Simulation::new_log)"));
        }
        for p in phases {
            if let Some(i) = p.controller {
                let c = controllers.get(i).ok_or_else(|| Error::invalid("phase", format!("no controller {i}")))?;
                self.check_controller(&**c)?;
                if c.diagnostics().reference.len() > log.nref || c.diagnostics().error.len() > log.nerr {
                    return Err(Error::invalid("log", "made for another controller"));
                }
            }
        }
        self.check_clock(self.t)?;
        self.clear_counts();
        log.rows = 0;
        let nq = self.plant.model.nq;
        let full = log.content == LogContent::Full;
        // A one-evaluation integrator leaves the kinematics of the step's start state (the recorded row) in
        // the plant's data: the derived quantities are read from there instead of a second FK pass.
        let derive_inline = full
            && matches!(self.options.integrator, Integrator::SemiImplicitEuler | Integrator::Euler)
            && !self.plant.model.has_mimic();
        let control_every = self.options.control_every;
        let mut result = Ok(());
        let mut step = 0usize;
        'phases: for (index, phase) in phases.iter().enumerate() {
            let mut controller: Option<&mut (dyn Controller + '_)> = match phase.controller {
                Some(i) => Some(&mut *controllers[i]),
                None => None,
            };
            match controller.as_deref_mut() {
                Some(c) => c.reset(),
                None => self.tau_cmd.fill(0.0),
            }
            for local in 0..phase.steps {
                if step % INTERRUPT_EVERY == INTERRUPT_EVERY - 1 && interrupt.is_some_and(|f| f()) {
                    result = Err(self.fail(step as u64, None, "interrupted".into()));
                    break 'phases;
                }
                let record = step.is_multiple_of(record_every);
                let (t0, row) = (self.t, log.rows);
                if record {
                    log.t[row] = t0;
                    log.phase[row] = index as u32;
                    Log::row_mut(&mut log.q, nq, row).copy_from_slice(&self.q);
                    Log::row_mut(&mut log.qd, nq, row).copy_from_slice(&self.qd);
                }
                let control_now = local.is_multiple_of(control_every);
                if let Err(e) = self.pipeline(controller.as_deref_mut(), step as u64, control_now) {
                    result = Err(e);
                    break 'phases;
                }
                if record && full {
                    Log::row_mut(&mut log.qdd, nq, row).copy_from_slice(&self.qdd);
                    Log::row_mut(&mut log.tau_cmd, nq, row).copy_from_slice(&self.tau_cmd);
                    Log::row_mut(&mut log.tau, nq, row).copy_from_slice(&self.tau);
                    Log::row_mut(&mut log.contact_wrench, 6, row).copy_from_slice(self.contact_wrench.as_slice());
                    let ft = self.sensors.ft.map_or(Vec6::zeros(), |r| r.wrench);
                    Log::row_mut(&mut log.ft, 6, row).copy_from_slice(ft.as_slice());
                    let (r, e): (&[Real], &[Real]) = match controller.as_deref() {
                        Some(c) => {
                            let d = c.diagnostics();
                            (d.reference, d.error)
                        }
                        None => (&[], &[]),
                    };
                    // the controller's reference and error, NaN beyond its width
                    let (nref, nerr) = (log.nref, log.nerr);
                    let rr = Log::row_mut(&mut log.reference, nref, row);
                    let k = r.len().min(nref);
                    rr[..k].copy_from_slice(&r[..k]);
                    rr[k..].fill(Real::NAN);
                    let er = Log::row_mut(&mut log.error, nerr, row);
                    let k = e.len().min(nerr);
                    er[..k].copy_from_slice(&e[..k]);
                    er[k..].fill(Real::NAN);
                    if derive_inline {
                        log.derive_row(&self.plant.model, &self.plant.data, self.ee_frame, row);
                    }
                }
                if record {
                    log.rows += 1;
                }
                step += 1;
            }
        }
        log.saturation_count.copy_from_slice(&self.saturation_count);
        log.limit_count.copy_from_slice(&self.limit_count);
        log.velocity_count.copy_from_slice(&self.velocity_count);
        if !derive_inline {
            let model = self.plant.model.clone();
            log.finish(&model, &mut self.plant.data, self.ee_frame, 0);
        }
        result
    }

    /// An `Error::Invalid` when the clock could not advance from `t`: `t + dt == t` (a time so large that
    /// a step is below its rounding).
    fn check_clock(&self, t: Real) -> Result<()> {
        let dt = self.options.dt;
        if t + dt == t {
            return Err(Error::invalid(
                "t",
                format!("at t = {t} s a step of dt = {dt} s is below the clock's resolution (t + dt == t)"),
            ));
        }
        Ok(())
    }
}

/// The most steps one run may take (2^48: 8,900 years of simulated time at dt = 1 ms).
pub const MAX_STEPS: usize = 1 << 48;

/// How often (in steps) a run polls its interrupt (see [`Simulation::run_phases_into`]).
pub const INTERRUPT_EVERY: usize = 4096;

/// One phase of a run ([`Simulation::run_phases_into`]): `steps` steps with the controller of index
/// `controller` (`None`: zero commanded torque).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Phase {
    /// The number of steps.
    pub steps: usize,
    /// The index of the phase's controller in the run's controller list.
    pub controller: Option<usize>,
}

/// The steps of every phase together (an `Error::Invalid` beyond [`MAX_STEPS`]).
fn total_steps(phases: &[Phase]) -> Result<usize> {
    let n = phases.iter().try_fold(0usize, |a, p| a.checked_add(p.steps)).filter(|&n| n <= MAX_STEPS);
    n.ok_or_else(|| Error::invalid("phases", format!("more than {MAX_STEPS} steps in all")))
}
