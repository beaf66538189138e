//! A test-local simulator for the task-space controller tests: RK4 over `algo::forward_dynamics`, a
//! contact plane as a one-sided spring-damper on the tool's origin, a constant push, and a force/torque
//! sensor on the tool frame (with optional bias and noise). The controller runs once per step (zero-order
//! hold, as on a real robot) or, for continuous-time identities, at every RK4 stage.

#![allow(dead_code)]

use armkit::algo::{self, ExternalWrench, Reference};
use armkit::control::{ControlInput, Controller, ForceTorqueReading, Sensors};
use armkit::math::{Real, Vec3, Vec6};
use armkit::spatial::Se3;
use armkit::{Data, Model};

/// A plane `n . (p - point) >= 0` is free space; below it the tool feels `n (k pen - d v_n)`, `>= 0`.
#[derive(Clone, Copy, Debug)]
pub struct Plane {
    pub point: Vec3,
    pub normal: Vec3,
    pub k: Real,
    pub d: Real,
}

pub struct Sim<'a> {
    pub model: &'a Model,
    pub data: Data,
    pub frame: usize,
    pub dt: Real,
    pub zoh: bool,
    pub plane: Option<Plane>,
    pub push: Vec3,
    pub bias: Vec6,
    pub noise: Real,
    pub seed: u64,
    pub t: Real,
    pub q: Vec<Real>,
    pub qd: Vec<Real>,
    /// The force the environment exerts on the tool at the start of the last step (world axes).
    pub force: Vec3,
}

/// One state of a recorded run.
#[derive(Clone, Debug)]
pub struct Rec {
    pub t: Real,
    pub q: Vec<Real>,
    pub pose: Se3,
    pub force: Vec3,
    pub error: Vec<Real>,
}

impl<'a> Sim<'a> {
    pub fn new(model: &'a Model, frame: usize, q: &[Real]) -> Self {
        Sim {
            model,
            data: Data::new(model),
            frame,
            dt: 1e-3,
            zoh: true,
            plane: None,
            push: Vec3::zeros(),
            bias: Vec6::zeros(),
            noise: 0.0,
            seed: 1,
            t: 0.0,
            q: q.to_vec(),
            qd: vec![0.0; q.len()],
            force: Vec3::zeros(),
        }
    }

    pub fn pose(&mut self) -> Se3 {
        algo::forward_kinematics(self.model, &mut self.data, &self.q);
        algo::frame_placement(self.model, &self.data, self.frame)
    }

    /// The environment's force on the tool (world axes) at `(q, qd)`.
    fn env_force(&mut self, q: &[Real], qd: &[Real]) -> Vec3 {
        let mut f = self.push;
        if let Some(pl) = self.plane {
            let v = algo::frame_velocity(self.model, &mut self.data, q, qd, self.frame, Reference::World);
            let p = algo::frame_placement(self.model, &self.data, self.frame).trans;
            let pen = -(p - pl.point).dot(&pl.normal);
            if pen > 0.0 {
                let fn_ = (pl.k * pen - pl.d * v.lin.dot(&pl.normal)).max(0.0);
                f += pl.normal * fn_;
            }
        }
        f
    }

    fn qdd(&mut self, q: &[Real], qd: &[Real], tau: &[Real]) -> Vec<Real> {
        let f = self.env_force(q, qd);
        let w = [ExternalWrench::new(self.frame, f, Vec3::zeros())];
        algo::forward_dynamics(self.model, &mut self.data, q, qd, tau, &w).as_slice().to_vec()
    }

    fn uniform(&mut self) -> Real {
        // xorshift64*
        self.seed ^= self.seed >> 12;
        self.seed ^= self.seed << 25;
        self.seed ^= self.seed >> 27;
        let x = self.seed.wrapping_mul(0x2545F4914F6CDD1D);
        (x >> 11) as Real / (1u64 << 53) as Real * 2.0 - 1.0
    }

    /// The sensor reading at `(q, qd)`: the environment's wrench on the tool in the tool frame.
    fn sense(&mut self, q: &[Real], qd: &[Real]) -> Sensors {
        let f = self.env_force(q, qd);
        algo::forward_kinematics(self.model, &mut self.data, q);
        let x = algo::frame_placement(self.model, &self.data, self.frame);
        let fl = x.rot.transpose() * f;
        let mut w = Vec6::new(fl.x, fl.y, fl.z, 0.0, 0.0, 0.0) + self.bias;
        if self.noise > 0.0 {
            for k in 0..6 {
                w[k] += self.noise * self.uniform();
            }
        }
        Sensors { ft: Some(ForceTorqueReading { frame: self.frame, wrench: w }) }
    }

    fn control(&mut self, ctrl: &mut dyn Controller, t: Real, q: &[Real], qd: &[Real]) -> Vec<Real> {
        let sensors = self.sense(q, qd);
        let mut tau = vec![0.0; q.len()];
        ctrl.compute(&ControlInput { t, q, qd, sensors: &sensors }, &mut tau).expect("controller failed");
        assert!(tau.iter().all(|x| x.is_finite()), "non-finite torque at t = {t}");
        tau
    }

    /// One RK4 step of `dt`.
    pub fn step(&mut self, ctrl: &mut dyn Controller) {
        let (q, qd, t, h) = (self.q.clone(), self.qd.clone(), self.t, self.dt);
        self.force = self.env_force(&q, &qd);
        let tau0 = self.control(ctrl, t, &q, &qd);
        let n = q.len();
        let add = |x: &[Real], k: &[Real], s: Real| -> Vec<Real> { (0..n).map(|i| x[i] + s * k[i]).collect() };
        let mut tau_at = |sim: &mut Self, tt: Real, qq: &[Real], vv: &[Real]| {
            if sim.zoh {
                tau0.clone()
            } else {
                sim.control(ctrl, tt, qq, vv)
            }
        };
        let k1v = qd.clone();
        let k1a = self.qdd(&q, &qd, &tau0);
        let (q2, v2) = (add(&q, &k1v, h / 2.0), add(&qd, &k1a, h / 2.0));
        let tau2 = tau_at(self, t + h / 2.0, &q2, &v2);
        let k2a = self.qdd(&q2, &v2, &tau2);
        let (q3, v3) = (add(&q, &v2, h / 2.0), add(&qd, &k2a, h / 2.0));
        let tau3 = tau_at(self, t + h / 2.0, &q3, &v3);
        let k3a = self.qdd(&q3, &v3, &tau3);
        let (q4, v4) = (add(&q, &v3, h), add(&qd, &k3a, h));
        let tau4 = tau_at(self, t + h, &q4, &v4);
        let k4a = self.qdd(&q4, &v4, &tau4);
        for i in 0..n {
            self.q[i] += h / 6.0 * (k1v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
            self.qd[i] += h / 6.0 * (k1a[i] + 2.0 * k2a[i] + 2.0 * k3a[i] + k4a[i]);
        }
        self.t += h;
    }

    /// Runs until `t_end`, recording every `every` steps (and the first state).
    pub fn run(&mut self, ctrl: &mut dyn Controller, t_end: Real, every: usize) -> Vec<Rec> {
        let mut out = Vec::new();
        let mut k = 0;
        while self.t < t_end - 1e-12 {
            self.step(ctrl);
            if k % every == 0 {
                let pose = self.pose();
                out.push(Rec {
                    t: self.t,
                    q: self.q.clone(),
                    pose,
                    force: self.force,
                    error: ctrl.diagnostics().error.to_vec(),
                });
            }
            k += 1;
        }
        out
    }
}

/// A comfortable Panda configuration (tool pointing down, elbow up, away from singularities and limits).
pub const PANDA_Q0: [Real; 7] = [0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785];

pub fn panda() -> (std::sync::Arc<Model>, usize) {
    let m = armkit::models::load("panda").unwrap();
    let f = m.end_effector;
    (std::sync::Arc::new(m), f)
}
