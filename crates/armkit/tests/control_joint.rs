//! The joint-space controllers' textbook claims, checked in a test-local simulation: RK4 over
//! `algo::forward_dynamics` of the "true" model, the controller's torque held over each step (zero-order
//! hold, as a digital controller does). The oracles are the closed forms of the notes (the PD
//! equilibrium `g(q) = Kp (q_d - q)`, the error ODE `e'' + Kd e' + Kp e = 0` of computed torque), the
//! linear algebra of CRBA, and comparisons between laws on the same task.

use std::sync::Arc;

use armkit::algo;
use armkit::control::{
    closed_loop_poles, pd_equilibrium, AntiWindup, ComputedTorque, ControlInput, Controller, Decentralized,
    InverseDynamicsFeedForward, JointGains, JointReference, Pd, PdGravity, Pid, PidOptions, Sensors,
};
use armkit::math::{DMat, DVec, Real};
use armkit::trajectory::JointTrajectory;
use armkit::{Data, Model};

fn load(name: &str) -> Arc<Model> {
    let mut m = armkit::models::load(name).unwrap();
    if name == "planar2r" {
        // the embedded planar arm moves in a horizontal plane (g(q) = 0): stand it up, gravity along -y
        m.gravity = armkit::math::Vec3::new(0.0, -9.81, 0.0);
    }
    Arc::new(m)
}

/// A copy of `model` whose last moving body is `factor` times heavier (same centre of mass).
fn heavier_last_link(model: &Model, factor: Real) -> Arc<Model> {
    let mut m = model.clone();
    let last = (1..m.njoints()).rev().find(|&i| m.inertias[i].mass > 0.0).unwrap();
    m.inertias[last].mass *= factor;
    m.inertias[last].h *= factor;
    m.inertias[last].i_o *= factor;
    Arc::new(m)
}

/// The result of a simulated run: the final state and the largest tracking error seen.
struct Run {
    q: Vec<Real>,
    qd: Vec<Real>,
    /// `max_t max_k |q_d(t) - q(t)|` along the run (with the reference of `track`, if any).
    max_error: Real,
    /// `max_t (q_k(t) - q_ref_k)` for the joint `watch` (overshoot past a constant reference).
    max_excess: Real,
}

/// Simulates `plant` from `(q0, 0)` for `t_end` with steps `dt` under `ctrl` (torque held over each
/// step, clamped to `tau_max` when given), integrating with RK4. `track` is the reference the tracking
/// error is measured against; `watch` a joint and its constant reference for the overshoot.
#[allow(clippy::too_many_arguments)]
fn simulate(
    plant: &Model,
    ctrl: &mut dyn Controller,
    q0: &[Real],
    t_end: Real,
    dt: Real,
    tau_max: Option<&[Real]>,
    track: Option<&JointReference>,
    watch: Option<(usize, Real)>,
) -> Run {
    let nq = plant.nq;
    let mut data = Data::new(plant);
    let (mut q, mut qd) = (q0.to_vec(), vec![0.0; nq]);
    let mut tau = vec![0.0; nq];
    let sensors = Sensors::default();
    let steps = (t_end / dt).round() as usize;
    let (mut rq, mut rv, mut ra) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
    let (mut max_error, mut max_excess) = (0.0_f64, Real::NEG_INFINITY);
    let f = |data: &mut Data, q: &[Real], qd: &[Real], tau: &[Real]| -> Vec<Real> {
        algo::forward_dynamics(plant, data, q, qd, tau, &[]).as_slice().to_vec()
    };
    for s in 0..steps {
        let t = s as Real * dt;
        if let Some(r) = track {
            r.eval(t, &mut rq, &mut rv, &mut ra);
            for k in 0..nq {
                max_error = max_error.max((rq[k] - q[k]).abs());
            }
        }
        if let Some((k, r)) = watch {
            max_excess = max_excess.max(q[k] - r);
        }
        ctrl.compute(&ControlInput { t, q: &q, qd: &qd, sensors: &sensors }, &mut tau).unwrap();
        if let Some(lim) = tau_max {
            for k in 0..nq {
                tau[k] = tau[k].clamp(-lim[k], lim[k]);
            }
        }
        // RK4 on x = [q; qd] with tau held
        let add = |x: &[Real], k: &[Real], h: Real| -> Vec<Real> { x.iter().zip(k).map(|(a, b)| a + h * b).collect() };
        let k1v = qd.clone();
        let k1a = f(&mut data, &q, &qd, &tau);
        let (q2, v2) = (add(&q, &k1v, dt / 2.0), add(&qd, &k1a, dt / 2.0));
        let k2a = f(&mut data, &q2, &v2, &tau);
        let (q3, v3) = (add(&q, &v2, dt / 2.0), add(&qd, &k2a, dt / 2.0));
        let k3a = f(&mut data, &q3, &v3, &tau);
        let (q4, v4) = (add(&q, &v3, dt), add(&qd, &k3a, dt));
        let k4a = f(&mut data, &q4, &v4, &tau);
        for k in 0..nq {
            q[k] += dt / 6.0 * (k1v[k] + 2.0 * v2[k] + 2.0 * v3[k] + v4[k]);
            qd[k] += dt / 6.0 * (k1a[k] + 2.0 * k2a[k] + 2.0 * k3a[k] + k4a[k]);
        }
    }
    Run { q, qd, max_error, max_excess }
}

fn diag(v: &[Real]) -> DMat {
    DMat::from_diagonal(&DVec::from_column_slice(v))
}

fn scalar(n: usize, k: Real) -> DMat {
    DMat::from_diagonal_element(n, n, k)
}

fn max_abs_diff(a: &[Real], b: &[Real]) -> Real {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, Real::max)
}

fn argmax_abs(x: &[Real]) -> usize {
    (0..x.len()).max_by(|&i, &j| x[i].abs().total_cmp(&x[j].abs())).unwrap()
}

/// Torque-level PD gains critically damping each joint at `omega` about `q` (`Kp = J w^2`, `Kd = 2 J w`).
fn pd_gains(model: &Model, q: &[Real], omega: Real) -> (DMat, DMat) {
    let j = armkit::control::gains::reflected_inertia(model, q).unwrap();
    let kp: Vec<Real> = j.iter().map(|j| j * omega * omega).collect();
    let kd: Vec<Real> = j.iter().map(|j| 2.0 * j * omega).collect();
    (diag(&kp), diag(&kd))
}

/// A rest-to-rest quintic from `a` to `b` in `duration` (test-local: `armkit.trajectory` lives on
/// another branch), `s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5`.
#[derive(Debug)]
struct Quintic {
    a: Vec<Real>,
    b: Vec<Real>,
    duration: Real,
}

impl JointTrajectory for Quintic {
    fn dof(&self) -> usize {
        self.a.len()
    }
    fn duration(&self) -> Real {
        self.duration
    }
    fn eval(&self, t: Real, q: &mut [Real], qd: &mut [Real], qdd: &mut [Real]) {
        let tt = self.duration;
        let x = (t / tt).clamp(0.0, 1.0);
        let s = x * x * x * (10.0 - 15.0 * x + 6.0 * x * x);
        let ds = 30.0 * x * x * (1.0 - x) * (1.0 - x) / tt;
        let dds = 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x) / (tt * tt);
        for k in 0..self.a.len() {
            let d = self.b[k] - self.a[k];
            q[k] = self.a[k] + s * d;
            qd[k] = ds * d;
            qdd[k] = dds * d;
        }
    }
}

/// The panda's reference configuration of these tests (away from singularities, gravity loaded).
fn panda_ref(model: &Model) -> Vec<Real> {
    let mut q = model.neutral();
    let pose = [0.3, -0.4, 0.2, -1.8, 0.1, 1.5, 0.6];
    for (k, v) in pose.iter().enumerate().take(q.len()) {
        q[k] = *v;
    }
    q
}

#[test]
fn pd_settles_at_the_pd_equilibrium_with_the_largest_error_where_the_weight_is() {
    for name in ["planar2r", "panda"] {
        let model = load(name);
        let nq = model.nq;
        let q_ref = if name == "panda" { panda_ref(&model) } else { vec![0.6, -0.4] };
        let (kp, kd) = pd_gains(&model, &q_ref, 6.0);
        let eq = pd_equilibrium(&model, &kp, &q_ref, None, 1e-11, 100).unwrap();
        assert!(eq.converged, "{name}: residual {}", eq.residual);
        // the closed form: g(q_eq) = Kp (q_ref - q_eq)
        let mut data = Data::new(&model);
        let g = algo::gravity_torques(&model, &mut data, &eq.q).clone();
        let e_eq: Vec<Real> = (0..nq).map(|k| q_ref[k] - eq.q[k]).collect();
        let kpe = &kp * DVec::from_column_slice(&e_eq);
        assert!(max_abs_diff(g.as_slice(), kpe.as_slice()) < 1e-9);
        assert!(e_eq.iter().map(|e| e.abs()).fold(0.0, Real::max) > 1e-3, "{name}: PD should leave an error");

        let mut ctrl = Pd::new(model.clone(), kp.clone(), kd, Some(JointReference::Constant(q_ref.clone()))).unwrap();
        let run = simulate(&model, &mut ctrl, &q_ref, 12.0, 1e-3, None, None, None);
        let dev = max_abs_diff(&run.q, &eq.q);
        assert!(dev < 1e-6, "{name}: PD settled {dev:.2e} rad away from pd_equilibrium");
        assert!(run.qd.iter().all(|v| v.abs() < 1e-6));
        // with equal stiffness on every joint, the error is largest at the joint carrying most weight
        // (the largest gravity torque at q_ref: the shoulder)
        let g_ref = algo::gravity_torques(&model, &mut data, &q_ref).clone();
        let k_eq = if name == "panda" { 300.0 } else { 40.0 };
        let j = armkit::control::gains::reflected_inertia(&model, &q_ref).unwrap();
        let kd_eq: Vec<Real> = j.iter().map(|j| 2.0 * (k_eq * j).sqrt()).collect();
        let mut c =
            Pd::new(model.clone(), scalar(nq, k_eq), diag(&kd_eq), Some(JointReference::Constant(q_ref.clone())))
                .unwrap();
        let r = simulate(&model, &mut c, &q_ref, 12.0, 1e-3, None, None, None);
        let e: Vec<Real> = (0..nq).map(|k| q_ref[k] - r.q[k]).collect();
        eprintln!("{name}: PD error with Kp = {k_eq} {e:?}, g(q_ref) {g_ref}");
        assert_eq!(argmax_abs(&e), argmax_abs(g_ref.as_slice()), "{name}");
        let eq = pd_equilibrium(&model, &scalar(nq, k_eq), &q_ref, None, 1e-11, 100).unwrap();
        assert!(max_abs_diff(&r.q, &eq.q) < 1e-6);
    }
}

#[test]
fn pd_gravity_settles_at_the_reference() {
    for name in ["planar2r", "panda"] {
        let model = load(name);
        let q_ref = if name == "panda" { panda_ref(&model) } else { vec![0.6, -0.4] };
        let q0 = model.neutral();
        let (kp, kd) = pd_gains(&model, &q_ref, 6.0);
        let mut ctrl = PdGravity::new(model.clone(), kp, kd, Some(JointReference::Constant(q_ref.clone()))).unwrap();
        let run = simulate(&model, &mut ctrl, &q0, 12.0, 1e-3, None, None, None);
        let dev = max_abs_diff(&run.q, &q_ref);
        assert!(dev < 1e-6, "{name}: PD + gravity settled {dev:.2e} rad from the reference");
        assert!(ctrl.diagnostics().error.iter().all(|e| e.abs() < 1e-6));
    }
}

#[test]
fn pid_removes_the_steady_state_error_of_pd() {
    let model = load("panda");
    let nq = model.nq;
    let q_ref = panda_ref(&model);
    // omega = 10, Ki = 3 Kp: the slowest closed-loop pole is at -1.46 1/s (closed_loop_poles), so 12 s
    // decay the transient by e^-17
    let (kp, kd) = pd_gains(&model, &q_ref, 10.0);
    let ki = &kp * 3.0;
    let reference = Some(JointReference::Constant(q_ref.clone()));
    let mut pd = Pd::new(model.clone(), kp.clone(), kd.clone(), reference.clone()).unwrap();
    let run_pd = simulate(&model, &mut pd, &q_ref, 12.0, 1e-3, None, None, None);
    let mut pid = Pid::new(model.clone(), kp, ki, kd, reference, PidOptions::default()).unwrap();
    let run_pid = simulate(&model, &mut pid, &q_ref, 12.0, 1e-3, None, None, None);
    let e_pd = max_abs_diff(&run_pd.q, &q_ref);
    let e_pid = max_abs_diff(&run_pid.q, &q_ref);
    assert!(e_pd > 1e-2, "PD error {e_pd}");
    assert!(e_pid < 1e-6, "PID error {e_pid:.2e} vs PD {e_pd:.2e}");
    // at equilibrium the integral supplies gravity: Ki z = g(q_ref)
    let mut data = Data::new(&model);
    let g = algo::gravity_torques(&model, &mut data, &q_ref).clone();
    let kiz = pid.law().ki().clone() * DVec::from_column_slice(pid.law().integral());
    assert!(max_abs_diff(kiz.as_slice(), g.as_slice()) < 1e-4 * g.amax(), "{kiz} vs {g}");
    assert_eq!(nq, pid.nq());
}

/// Max over `[0, t_end]` of `|e_sim(t) - e_exact(t)| / |e0|` for computed torque with the exact model
/// and critically damped gains `Kp = w^2`, `Kd = 2 w`, against `e(t) = (e0 + (e0' + w e0) t) exp(-w t)`.
fn computed_torque_deviation(model: &Arc<Model>, q_ref: &[Real], e0: &[Real], omega: Real, dt: Real) -> Real {
    let nq = model.nq;
    let mut ctrl = ComputedTorque::new(
        model.clone(),
        scalar(nq, omega * omega),
        scalar(nq, 2.0 * omega),
        Some(JointReference::Constant(q_ref.to_vec())),
    )
    .unwrap();
    let q0: Vec<Real> = (0..nq).map(|k| q_ref[k] - e0[k]).collect();
    let e0_norm = e0.iter().map(|e| e.abs()).fold(0.0, Real::max);
    let mut worst = 0.0_f64;
    // compare at every step over 1.5 s (6 time constants)
    let t_end = 1.5;
    let mut q = q0.clone();
    let mut qd = vec![0.0; nq];
    let sensors = Sensors::default();
    let mut data = Data::new(model);
    let mut tau = vec![0.0; nq];
    let steps = (t_end / dt).round() as usize;
    for s in 0..=steps {
        let t = s as Real * dt;
        for k in 0..nq {
            let exact = (e0[k] + omega * e0[k] * t) * (-omega * t).exp();
            worst = worst.max(((q_ref[k] - q[k]) - exact).abs() / e0_norm);
        }
        if s == steps {
            break;
        }
        ctrl.compute(&ControlInput { t, q: &q, qd: &qd, sensors: &sensors }, &mut tau).unwrap();
        let mut f =
            |q: &[Real], qd: &[Real]| algo::forward_dynamics(model, &mut data, q, qd, &tau, &[]).as_slice().to_vec();
        let add = |x: &[Real], k: &[Real], h: Real| -> Vec<Real> { x.iter().zip(k).map(|(a, b)| a + h * b).collect() };
        let k1a = f(&q, &qd);
        let (q2, v2) = (add(&q, &qd, dt / 2.0), add(&qd, &k1a, dt / 2.0));
        let k2a = f(&q2, &v2);
        let (q3, v3) = (add(&q, &v2, dt / 2.0), add(&qd, &k2a, dt / 2.0));
        let k3a = f(&q3, &v3);
        let (q4, v4) = (add(&q, &v3, dt), add(&qd, &k3a, dt));
        let k4a = f(&q4, &v4);
        for k in 0..nq {
            q[k] += dt / 6.0 * (qd[k] + 2.0 * v2[k] + 2.0 * v3[k] + v4[k]);
            qd[k] += dt / 6.0 * (k1a[k] + 2.0 * k2a[k] + 2.0 * k3a[k] + k4a[k]);
        }
    }
    worst
}

#[test]
fn computed_torque_error_follows_the_linear_ode_with_a_zoh_deviation_linear_in_dt() {
    let model = load("panda");
    let q_ref = panda_ref(&model);
    let e0: Vec<Real> = (0..model.nq).map(|k| if k < 7 { 0.2 - 0.05 * k as Real } else { 0.0 }).collect();
    let omega = 5.0;
    let dts = [8e-4, 4e-4, 2e-4, 1e-4];
    let devs: Vec<Real> = dts.iter().map(|&dt| computed_torque_deviation(&model, &q_ref, &e0, omega, dt)).collect();
    eprintln!("computed torque, omega = 5: deviation / |e0| at dt = {dts:?}: {devs:?}");
    // first order in dt: halving dt halves the deviation (the held torque lags by dt/2)
    for w in devs.windows(2) {
        let ratio = w[0] / w[1];
        assert!((1.8..2.2).contains(&ratio), "deviation ratio {ratio} (devs {devs:?})");
    }
    // and small: the exact closed loop is the linear ODE
    assert!(devs[3] < 1e-2, "deviation at 0.1 ms: {}", devs[3]);
}

#[test]
fn computed_torque_degrades_gracefully_with_a_heavier_last_link() {
    let plant = load("panda");
    let nq = plant.nq;
    let q_ref = panda_ref(&plant);
    let start: Vec<Real> = q_ref.iter().enumerate().map(|(k, q)| if k < 7 { q - 0.5 } else { *q }).collect();
    let traj = JointReference::Trajectory(Arc::new(Quintic { a: start.clone(), b: q_ref.clone(), duration: 1.0 }));
    let omega: Real = 8.0;
    let mut errors = vec![];
    for factor in [1.0, 1.1, 1.2] {
        let believed = heavier_last_link(&plant, factor);
        let mut ctrl = ComputedTorque::new(
            believed.clone(),
            scalar(nq, omega * omega),
            scalar(nq, 2.0 * omega),
            Some(traj.clone()),
        )
        .unwrap();
        let run = simulate(&plant, &mut ctrl, &start, 6.0, 1e-3, None, Some(&traj), None);
        errors.push(run.max_error);
        // at rest with a wrong model, g_hat(q) + H_hat(q) Kp e = g(q): e = Kp^-1 H_hat^-1 (g - g_hat)
        let mut d = Data::new(&plant);
        let g = algo::gravity_torques(&plant, &mut d, &run.q).clone();
        let mut dh = Data::new(&believed);
        let g_hat = algo::gravity_torques(&believed, &mut dh, &run.q).clone();
        let h_hat = algo::mass_matrix(&believed, &mut dh, &run.q).clone();
        let predicted = h_hat.lu().solve(&(g - g_hat)).unwrap() / (omega * omega);
        let e: Vec<Real> = (0..nq).map(|k| q_ref[k] - run.q[k]).collect();
        assert!(max_abs_diff(&e, predicted.as_slice()) < 1e-7, "factor {factor}: {e:?} vs {predicted}");
    }
    eprintln!("computed torque, max tracking error for a 0 / 10 / 20 % heavier last link: {errors:?}");
    assert!(errors[0] < 1e-3, "exact model tracking error {}", errors[0]);
    assert!(errors[0] < errors[1] && errors[1] < errors[2]);
    // graceful: roughly proportional to the model error, no blow-up
    assert!(errors[2] < 3.0 * errors[1] && errors[2] < 0.05, "{errors:?}");
}

#[test]
fn inverse_dynamics_feed_forward_tracks_a_fast_quintic_better_than_pd_gravity() {
    let model = load("panda");
    let q_ref = panda_ref(&model);
    let start: Vec<Real> = q_ref.iter().enumerate().map(|(k, q)| if k < 7 { q - 0.8 } else { *q }).collect();
    let traj = JointReference::Trajectory(Arc::new(Quintic { a: start.clone(), b: q_ref.clone(), duration: 0.6 }));
    let (kp, kd) = pd_gains(&model, &q_ref, 10.0);
    let mut pdg = PdGravity::new(model.clone(), kp.clone(), kd.clone(), Some(traj.clone())).unwrap();
    let mut idff = InverseDynamicsFeedForward::new(model.clone(), kp, kd, Some(traj.clone())).unwrap();
    let e_pdg = simulate(&model, &mut pdg, &start, 1.5, 1e-3, None, Some(&traj), None).max_error;
    let e_idff = simulate(&model, &mut idff, &start, 1.5, 1e-3, None, Some(&traj), None).max_error;
    eprintln!("fast quintic: max error PD+gravity {e_pdg:.3e} rad, ID feed-forward + PD {e_idff:.3e} rad");
    assert!(e_idff < 0.2 * e_pdg, "ID feed-forward {e_idff} vs PD + gravity {e_pdg}");
}

#[test]
fn anti_windup_overshoots_less_than_plain_pid_under_saturation() {
    // the embedded planar arm as it is, in a horizontal plane: the torque limit alone saturates
    let model = Arc::new(armkit::models::load("planar2r").unwrap());
    let nq = model.nq;
    let q_ref = vec![1.2, 0.0];
    let reference = Some(JointReference::Constant(q_ref.clone()));
    let kp = scalar(nq, 60.0);
    let kd = scalar(nq, 15.0);
    let ki = scalar(nq, 80.0);
    let mut data = Data::new(&model);
    let g = algo::gravity_torques(&model, &mut data, &q_ref).clone();
    // the motors can just hold the robot at the reference, with 60 % margin
    let tau_max: Vec<Real> = (0..nq).map(|k| 1.6 * g[k].abs().max(5.0)).collect();
    let mut excess = vec![];
    for scheme in [AntiWindup::None, AntiWindup::Clamping, AntiWindup::BackCalculation { tracking_time: None }] {
        let options = PidOptions {
            tau_max: if scheme == AntiWindup::None { None } else { Some(tau_max.clone()) },
            anti_windup: scheme,
            ..PidOptions::default()
        };
        let mut pid = Pid::new(model.clone(), kp.clone(), ki.clone(), kd.clone(), reference.clone(), options).unwrap();
        let run = simulate(&model, &mut pid, &[0.0, 0.0], 8.0, 1e-3, Some(&tau_max), None, Some((0, q_ref[0])));
        excess.push(run.max_excess);
    }
    eprintln!(
        "overshoot of joint 0 under saturation: plain {:.3e}, clamping {:.3e}, back-calculation {:.3e} rad",
        excess[0], excess[1], excess[2]
    );
    assert!(excess[0] > 0.05, "plain PID should overshoot under saturation: {excess:?}");
    assert!(excess[1] < 0.5 * excess[0] && excess[2] < 0.5 * excess[0], "{excess:?}");
}

#[test]
fn decentralized_gains_come_from_the_reflected_inertia_and_pd_settles_at_its_equilibrium() {
    let model = load("panda");
    let nq = model.nq;
    let q_ref = panda_ref(&model);
    let omega = vec![7.0; nq];
    let zeta = vec![1.0; nq];
    let mut data = Data::new(&model);
    let h = algo::mass_matrix(&model, &mut data, &q_ref).clone();
    let inertia: Vec<Real> = (0..nq).map(|k| h[(k, k)]).collect();
    let gains = JointGains::design(&inertia, &omega, &zeta).unwrap();
    for k in 0..nq {
        assert!((gains.kp[k] - h[(k, k)] * 49.0).abs() < 1e-12 * gains.kp[k].max(1.0));
        assert!((gains.kd[k] - 2.0 * h[(k, k)] * 7.0).abs() < 1e-12 * gains.kd[k].max(1.0));
    }
    let reference = Some(JointReference::Constant(q_ref.clone()));
    let mut dec =
        Decentralized::new(model.clone(), gains.clone(), reference.clone(), None, false, false, PidOptions::default())
            .unwrap();
    assert!(max_abs_diff(dec.law().inertia(), &inertia) < 1e-12);
    let run = simulate(&model, &mut dec, &q_ref, 12.0, 1e-3, None, None, None);
    let eq = pd_equilibrium(&model, &diag(&gains.kp), &q_ref, None, 1e-11, 100).unwrap();
    assert!(max_abs_diff(&run.q, &eq.q) < 1e-6);
    // with an integral action the coupling and gravity disturbances are rejected at rest
    let mut with_i = gains.clone();
    with_i.ki = gains.kp.iter().map(|k| 1.5 * k).collect();
    let mut dec_i =
        Decentralized::new(model.clone(), with_i, reference, None, false, false, PidOptions::default()).unwrap();
    let run_i = simulate(&model, &mut dec_i, &q_ref, 15.0, 1e-3, None, None, None);
    assert!(max_abs_diff(&run_i.q, &q_ref) < 1e-4, "{}", max_abs_diff(&run_i.q, &q_ref));
}

#[test]
fn closed_loop_poles_match_the_linear_algebra() {
    let model = load("panda");
    let nq = model.nq;
    let q_ref = panda_ref(&model);
    // computed torque with the exact model: the roots of s^2 + kd s + kp on every joint
    let (w, z) = (6.0, 0.6);
    let ct = ComputedTorque::new(
        model.clone(),
        scalar(nq, w * w),
        scalar(nq, 2.0 * z * w),
        Some(JointReference::Constant(q_ref.clone())),
    )
    .unwrap();
    let poles = closed_loop_poles(&model, &ct, 0.0, &q_ref, None).unwrap();
    let (re, im) = (-z * w, w * (1.0 - z * z).sqrt());
    assert_eq!(poles.len(), 2 * nq);
    for p in &poles {
        assert!((p.0 - re).abs() < 1e-5 && (p.1.abs() - im).abs() < 1e-5, "pole {p:?} vs {re} +- {im}i");
    }
    // PD + gravity at its reference: eig [[0, I], [-H^-1 Kp, -H^-1 Kd]] with H from CRBA
    let (kp, kd) = pd_gains(&model, &q_ref, 5.0);
    let pdg =
        PdGravity::new(model.clone(), kp.clone(), kd.clone(), Some(JointReference::Constant(q_ref.clone()))).unwrap();
    let mut data = Data::new(&model);
    let hinv = algo::mass_matrix(&model, &mut data, &q_ref).clone().try_inverse().unwrap();
    let mut a = DMat::zeros(2 * nq, 2 * nq);
    a.view_mut((0, nq), (nq, nq)).copy_from(&DMat::identity(nq, nq));
    a.view_mut((nq, 0), (nq, nq)).copy_from(&(-&hinv * &kp));
    a.view_mut((nq, nq), (nq, nq)).copy_from(&(-&hinv * &kd));
    let mut expected: Vec<(Real, Real)> = a.complex_eigenvalues().iter().map(|c| (c.re, c.im)).collect();
    let mut got = closed_loop_poles(&model, &pdg, 0.0, &q_ref, None).unwrap();
    let key = |p: &(Real, Real)| (p.0 * 1e6).round() as i64 * 1_000_000_000 + (p.1 * 1e3).round() as i64;
    expected.sort_by_key(key);
    got.sort_by_key(key);
    for (p, e) in got.iter().zip(&expected) {
        let scale = 1.0 + e.0.abs() + e.1.abs();
        assert!((p.0 - e.0).abs() < 1e-4 * scale && (p.1 - e.1).abs() < 1e-4 * scale, "{p:?} vs {e:?}");
    }
    assert!(got.iter().all(|p| p.0 < 0.0), "PD + gravity is stable");
}

#[test]
fn bad_input_is_rejected_with_typed_errors() {
    use armkit::Error;
    let model = load("planar2r");
    let nq = model.nq;
    assert!(matches!(Pd::new(model.clone(), scalar(3, 1.0), scalar(nq, 1.0), None), Err(Error::Shape { .. })));
    let mut nan = scalar(nq, 1.0);
    nan[(1, 1)] = Real::NAN;
    assert!(matches!(PdGravity::new(model.clone(), nan, scalar(nq, 1.0), None), Err(Error::NonFinite { .. })));
    assert!(matches!(
        ComputedTorque::new(model.clone(), scalar(nq, -1.0), scalar(nq, 1.0), None),
        Err(Error::Invalid { .. })
    ));
    assert!(matches!(
        Pd::new(model.clone(), scalar(nq, 1.0), scalar(nq, 1.0), Some(JointReference::Constant(vec![0.0; 3]))),
        Err(Error::Shape { .. })
    ));
    // wrong lengths at compute
    let mut pd = Pd::new(model.clone(), scalar(nq, 1.0), scalar(nq, 1.0), None).unwrap();
    let s = Sensors::default();
    let mut tau = vec![0.0; nq];
    let r = pd.compute(&ControlInput { t: 0.0, q: &[0.0; 3], qd: &[0.0; 2], sensors: &s }, &mut tau);
    assert!(matches!(r, Err(Error::Shape { .. })));
    // a PID refuses time going backwards, and restarts after reset
    let mut pid =
        Pid::new(model.clone(), scalar(nq, 1.0), scalar(nq, 1.0), scalar(nq, 0.0), None, PidOptions::default())
            .unwrap();
    let q = [0.1, 0.2];
    pid.compute(&ControlInput { t: 1.0, q: &q, qd: &[0.0; 2], sensors: &s }, &mut tau).unwrap();
    let r = pid.compute(&ControlInput { t: 0.5, q: &q, qd: &[0.0; 2], sensors: &s }, &mut tau);
    assert!(matches!(r, Err(Error::Invalid { .. })));
    pid.reset();
    pid.compute(&ControlInput { t: 0.5, q: &q, qd: &[0.0; 2], sensors: &s }, &mut tau).unwrap();
    // a model without effort limits cannot anti-windup without tau_max
    let mut unlimited = (*model).clone();
    unlimited.effort_limits = vec![Real::INFINITY; nq];
    let opts = PidOptions { anti_windup: AntiWindup::Clamping, ..PidOptions::default() };
    let r = Pid::new(Arc::new(unlimited), scalar(nq, 1.0), scalar(nq, 1.0), scalar(nq, 0.0), None, opts);
    assert!(matches!(r, Err(Error::Invalid { .. })));
}

#[test]
fn pid_integrates_the_time_differences_of_its_calls() {
    // u = Kp e + Ki z: with e constant, z = e (t - t_0) by the rectangle rule, the first call integrating nothing
    let model = load("planar2r");
    let nq = model.nq;
    let q_ref = vec![0.5, -0.25];
    let mut pid = Pid::new(
        model.clone(),
        scalar(nq, 2.0),
        scalar(nq, 3.0),
        scalar(nq, 0.0),
        Some(JointReference::Constant(q_ref.clone())),
        PidOptions::default(),
    )
    .unwrap();
    let s = Sensors::default();
    let q = [0.0, 0.0];
    let mut tau = vec![0.0; nq];
    for (t, z_expected) in [(0.3, 0.0), (0.5, 0.2), (0.9, 0.6)] {
        pid.compute(&ControlInput { t, q: &q, qd: &[0.0; 2], sensors: &s }, &mut tau).unwrap();
        for k in 0..nq {
            let expected = 2.0 * q_ref[k] + 3.0 * q_ref[k] * z_expected;
            assert!((tau[k] - expected).abs() < 1e-12, "t = {t}: {} vs {expected}", tau[k]);
        }
    }
    // state round trip
    let st = pid.state();
    let mut other = pid.clone();
    other.reset();
    other.set_state(&st).unwrap();
    assert_eq!(other.state(), st);
}
