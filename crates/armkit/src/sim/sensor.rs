//! Stage 3, sense: the force/torque sensor reads `y = [R^T f; R^T n_o] + bias + noise`, low-passed
//! ([`sense`]). The six-axis force/torque sensor: the wrench the environment exerts on the tool (the contact forces
//! on the bodies at or beyond the sensor), in the sensor frame, with bias, seeded Gaussian noise and a
//! first-order low-pass filter. A sensor that carries a tool (`load`) also reads the tool's weight and
//! inertial wrench. Also the small deterministic random generator behind the noise.

use super::data::SimData;
use super::model::SimModel;
use crate::algo::{self, ExternalWrench};
use crate::control::ForceTorqueReading;
use crate::data::Data;
use crate::math::{Mat3, Real, Vec3, Vec6};
use crate::model::Model;
use crate::sim::contact::ContactForce;
use crate::spatial::{Inertia, Motion};
use crate::{Error, Result};

/// A deterministic pseudo-random generator (SplitMix64, Steele, Lea and Flood 2014), with standard
/// normal samples by the Box-Muller transform.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rng {
    state: u64,
    spare: Option<Real>,
}

impl Rng {
    /// A generator seeded with `seed` (the same seed gives the same sequence on every platform).
    pub fn new(seed: u64) -> Self {
        Rng { state: seed, spare: None }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform sample in `(0, 1]`.
    pub fn uniform(&mut self) -> Real {
        ((self.next_u64() >> 11) as Real + 1.0) / (1u64 << 53) as Real
    }

    /// A standard normal sample: `sqrt(-2 ln u1) (cos, sin)(2 pi u2)`, the second kept for the next call.
    pub fn normal(&mut self) -> Real {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let r = (-2.0 * self.uniform().ln()).sqrt();
        let a = 2.0 * std::f64::consts::PI * self.uniform();
        self.spare = Some(r * a.sin());
        r * a.cos()
    }
}

/// A six-axis force/torque sensor mounted on a frame.
#[derive(Clone, Debug, PartialEq)]
pub struct ForceTorqueSensor {
    /// The frame (an index into `model.frames`); its origin is the moment's reference point.
    pub frame: usize,
    /// A constant offset added to every reading, `[f; n]` (N, N m), sensor axes.
    pub bias: Vec6,
    /// The standard deviation of the white Gaussian noise of each axis (N, N m), >= 0.
    pub noise_std: Vec6,
    /// The cutoff frequency `f_c` of the first-order low-pass filter (Hz); 0 or infinity: no filter.
    pub cutoff_hz: Real,
    /// The noise generator's seed.
    pub seed: u64,
    /// The inertia the sensor carries (a tool, a payload: what is rigidly mounted beyond it), about the
    /// sensor's origin in its axes; zero by default. The simulated robot must carry it too (its model
    /// built with `identification::with_payload` on the sensor's frame): the sensor only reads it.
    pub load: Inertia,
}

/// The running state of a force/torque sensor (its noise sequence and filter), in [`super::SimData`]:
/// the sensor's description ([`ForceTorqueSensor`]) stays in the immutable [`super::SimModel`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorState {
    rng: Rng,
    filtered: Vec6,
    started: bool,
}

impl SensorState {
    /// The state before the first sample of a sensor seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        SensorState { rng: Rng::new(seed), filtered: Vec6::zeros(), started: false }
    }
}

impl ForceTorqueSensor {
    /// An ideal sensor on `frame`: no bias, no noise, no filter.
    pub fn new(frame: usize) -> Self {
        ForceTorqueSensor {
            frame,
            bias: Vec6::zeros(),
            noise_std: Vec6::zeros(),
            cutoff_hz: 0.0,
            seed: 0,
            load: Inertia::zero(),
        }
    }

    /// The sensor carrying a load of mass `mass` (>= 0) with its centre of mass at `com` and rotational
    /// inertia `inertia` about it (symmetric, physical), both in the sensor frame's axes.
    pub fn with_load(mut self, mass: Real, com: Vec3, inertia: Mat3) -> Result<Self> {
        if !(mass.is_finite() && mass >= 0.0) || com.iter().chain(inertia.iter()).any(|v| !v.is_finite()) {
            return Err(Error::invalid("sensor load", format!("mass {mass} must be >= 0 and every value finite")));
        }
        let load = Inertia::from_com(mass, com, inertia);
        if mass > 0.0 && !load.is_physical() {
            return Err(Error::invalid(
                "sensor load",
                "the inertia is not physical (symmetric, PSD, triangle inequality)",
            ));
        }
        self.load = if mass > 0.0 { load } else { Inertia::zero() };
        Ok(self)
    }

    /// The wrench the load exerts on the sensor, `-(L a_s + v_s x* L v_s)` (sensor axes, moment about its
    /// origin; at rest its weight `m g` and `c x m g`), with `v_s`, `a_s` the sensor frame's twist and
    /// acceleration (gravity as the base's fictitious acceleration `-g`) from its joint's `data.v`,
    /// `data.a` (joint frame).
    pub fn load_wrench(&self, model: &Model, data: &Data) -> Vec6 {
        let fr = &model.frames[self.frame];
        let (v, a) = (data.v[fr.joint], data.a[fr.joint]);
        let (v, a) = (fr.joint_from_frame.inv_act_motion(&v), fr.joint_from_frame.inv_act_motion(&a));
        let f = self.load.mul_motion(&a) + v.cross_force(&self.load.mul_motion(&v));
        -f.to_vec()
    }

    /// The sensor with bias, noise and filter (checked: finite, `noise_std >= 0`, `cutoff_hz >= 0`).
    pub fn with(mut self, bias: Vec6, noise_std: Vec6, cutoff_hz: Real, seed: u64) -> Result<Self> {
        crate::error::check_finite("sensor bias", bias.as_slice())?;
        crate::error::check_finite("sensor noise", noise_std.as_slice())?;
        if noise_std.iter().any(|&s| s < 0.0) {
            return Err(Error::invalid("sensor noise", "standard deviations must be >= 0"));
        }
        if cutoff_hz.is_nan() || cutoff_hz < 0.0 {
            return Err(Error::invalid("sensor cutoff_hz", format!("{cutoff_hz} is not >= 0")));
        }
        self.bias = bias;
        self.noise_std = noise_std;
        self.cutoff_hz = cutoff_hz;
        self.seed = seed;
        Ok(self)
    }

    /// The state of this sensor before its first sample (the noise sequence at its seed, no filter
    /// history).
    pub fn initial_state(&self) -> SensorState {
        SensorState::new(self.seed)
    }

    /// The true wrench on the tool: the contact forces and the disturbance wrenches acting on bodies at or
    /// beyond the sensor's joint (what the environment, a wall or a hand, exerts on the tool), as
    /// `[R^T f; R^T n_o]` with `(R, o)` the sensor frame's placement from `data` (`world_from_joint`
    /// current), `f` the total force and `n_o` the total moment about `o`: a contact force `f_c` at point
    /// `x` adds `(x - o) x f_c`; a disturbance `[f_d; n_d]` at frame origin `p` (world axes, moment about `p`,
    /// as [`crate::algo::ExternalWrench`]) adds `n_d + (p - o) x f_d`.
    pub fn true_wrench(
        &self,
        model: &Model,
        data: &Data,
        contacts: &[ContactForce],
        disturbances: &[ExternalWrench],
    ) -> Vec6 {
        let fr = &model.frames[self.frame];
        let world_from_sensor = data.world_from_joint[fr.joint] * fr.joint_from_frame;
        let o = world_from_sensor.trans;
        let mut f = Vec3::zeros();
        let mut n = Vec3::zeros();
        for c in contacts {
            if is_at_or_beyond(model, c.joint, fr.joint) {
                f += c.force;
                n += (c.point - o).cross(&c.force);
            }
        }
        for d in disturbances {
            let fd = &model.frames[d.frame];
            if is_at_or_beyond(model, fd.joint, fr.joint) {
                let p = data.world_from_joint[fd.joint].act_point(&fd.joint_from_frame.trans);
                f += d.wrench.lin;
                n += d.wrench.ang + (p - o).cross(&d.wrench.lin);
            }
        }
        let f_s = world_from_sensor.rot.tr_mul(&f);
        let n_s = world_from_sensor.rot.tr_mul(&n);
        Vec6::new(f_s.x, f_s.y, f_s.z, n_s.x, n_s.y, n_s.z)
    }

    /// One sample taken `dt` after the previous one (`state` advances): `y = x + bias + noise`, then
    /// `y_f += alpha (y - y_f)` with `alpha = 1 - exp(-2 pi f_c dt)` (the exact discretisation of
    /// `tau y_f' = y - y_f`, `tau = 1 / (2 pi f_c)`); the filter starts at the first sample.
    pub fn sample(&self, state: &mut SensorState, true_wrench: &Vec6, dt: Real) -> Vec6 {
        let mut y = true_wrench + self.bias;
        for i in 0..6 {
            if self.noise_std[i] > 0.0 {
                y[i] += self.noise_std[i] * state.rng.normal();
            }
        }
        if self.cutoff_hz > 0.0 && self.cutoff_hz.is_finite() && state.started {
            let alpha = 1.0 - (-2.0 * std::f64::consts::PI * self.cutoff_hz * dt).exp();
            state.filtered += (y - state.filtered) * alpha;
        } else {
            state.filtered = y;
        }
        state.started = true;
        state.filtered
    }
}

/// Stage 3 at the step's state: the sensor (when mounted) samples the true wrench of the contacts and
/// disturbances of stage 2 on the tool into `sensors.ft`, advancing `sensor_state`. Without contacts
/// stage 2 computed no kinematics, so the sensor's placement is computed here (`kin` at the state).
///
/// A sensor with a load adds [`ForceTorqueSensor::load_wrench`] at the state's `(q, qd)` and the last
/// step's acceleration `data.qdd` (the acceleration of this step is not known before the controller has
/// read the sensor: a one-step latency in the inertial part; zero before the first step).
pub fn sense(model: &SimModel, data: &mut SimData) {
    let (Some(s), Some(state)) = (model.sensor(), data.sensor_state.as_mut()) else {
        return;
    };
    let robot = model.robot();
    if model.max_contacts() == 0 {
        algo::forward_velocity(robot, &mut data.kin, &data.q, &data.qd);
    }
    let f = &data.forces;
    let mut w = s.true_wrench(robot, &data.kin, &f.contacts, &f.wrenches[f.contacts.len()..]);
    if s.load.mass > 0.0 {
        // a_i = X_i^-1 a_p + S_i qdd_i + v_i x S_i qd_i, a_0 = -g (RNEA's forward pass)
        let kin = &mut data.kin;
        algo::kinematics::joint_rates(robot, &data.qdd, &mut kin.qdd_joint);
        kin.a[0] = Motion::new(-robot.gravity, Vec3::zeros());
        for i in 1..robot.njoints() {
            let sub = robot.kinds[i].motion_subspace();
            let ap = kin.parent_from_joint[i].inv_act_motion(&kin.a[robot.parents[i]]);
            kin.a[i] = ap + sub * kin.qdd_joint[i] + kin.v[i].cross_motion(&(sub * kin.qd_joint[i]));
        }
        w += s.load_wrench(robot, kin);
    }
    let wrench = s.sample(state, &w, model.options().dt);
    data.sensors.ft = Some(ForceTorqueReading { frame: s.frame, wrench });
}

/// True when joint `j` is `ancestor` or in its subtree.
pub fn is_at_or_beyond(model: &Model, mut j: usize, ancestor: usize) -> bool {
    if ancestor == 0 {
        return true;
    }
    while j > ancestor {
        j = model.parents[j];
    }
    j == ancestor
}
