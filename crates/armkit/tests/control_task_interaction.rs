//! Interaction control in simulation (test-local RK4, a table as a one-sided spring-damper, a force/torque
//! sensor on the tool; see `control_task_sim`): impedance against environments of three stiffnesses and
//! its free-space transient, admittance under a known push, direct force and hybrid force/motion on a
//! table, a noisy biased sensor and a lost contact. Oracles: the series-spring formula
//! `k k_e / (k + k_e)`, the closed-form response of the designed mass-spring-damper, `K^-1 F`, and the
//! force set-point.

mod control_task_sim;

use std::sync::Arc;

use armkit::control::Admittance;
use armkit::control::ForceMotion;
use armkit::control::Impedance;
use armkit::control::{ControlInput, Controller, PoseReference, Sensors};
use armkit::control::{Posture, Projector, TaskConfig};
use armkit::math::{DMat, DVec, Mat3, Mat6, Real, Vec3, Vec6};
use armkit::spatial::Se3;
use armkit::trajectory::{CartesianSample, CartesianTrajectory};
use control_task_sim::{panda, Plane, Sim, PANDA_Q0};

fn posture(q0: &[Real]) -> Posture {
    let n = q0.len();
    Posture {
        q0: DVec::from_column_slice(q0),
        kp: DMat::from_diagonal_element(n, n, 10.0),
        kd: DMat::from_diagonal_element(n, n, 5.0),
        projector: Projector::Dynamic,
    }
}

fn diag6(lin: Real, ang: Real) -> Mat6 {
    Mat6::from_diagonal(&Vec6::new(lin, lin, lin, ang, ang, ang))
}

/// The continuous-time impedance step's bound, as a fraction of the step (measured 6.5e-11).
const EXACT_TRANSIENT: Real = 1e-9;
/// The steady force bound of the direct-force and hybrid laws (N): measured |f - 10| 3.9e-4 N after 3 s
/// on the 1e4 N/m table (the integral still settling), 9.3e-11 N on 1e5 N/m.
const FORCE_TOL: Real = 4e-3;
/// The largest force excursion during the hybrid slide (N), measured 2.4e-4 N.
const HYBRID_FORCE_TOL: Real = 2.5e-3;

fn start_pose() -> Se3 {
    let (model, frame) = panda();
    Sim::new(&model, frame, &PANDA_Q0).pose()
}

/// A table 1 cm below the tool's start, normal +z, stiffness `k`.
fn table(k: Real) -> Plane {
    let p0 = start_pose();
    Plane { point: p0.trans - Vec3::new(0.0, 0.0, 0.01), normal: Vec3::z(), k, d: 2.0 * 0.1 * (k * 3.0).sqrt() }
}

fn mean_force_z(recs: &[control_task_sim::Rec], t0: Real) -> Real {
    let v: Vec<Real> = recs.iter().filter(|r| r.t >= t0).map(|r| r.force.z).collect();
    v.iter().sum::<Real>() / v.len() as Real
}

#[test]
fn impedance_settles_at_the_predicted_contact_force_for_three_environment_stiffnesses() {
    let (model, frame) = panda();
    let p0 = start_pose();
    let k = 500.0;
    let penetration = 0.02;
    for k_e in [1e3, 1e4, 1e5] {
        let plane = table(k_e);
        let reference = Se3::new(p0.rot, Vec3::new(p0.trans.x, p0.trans.y, plane.point.z - penetration));
        let predicted = k * k_e / (k + k_e) * penetration;
        for with_inertia in [false, true] {
            let mut cfg = TaskConfig::new(frame, PoseReference::Constant(reference));
            cfg.posture = Some(posture(&PANDA_Q0));
            let (inertia, damping) = if with_inertia {
                (Some(diag6(2.0, 0.05)), diag6(2.0 * 0.8 * (2.0 * k).sqrt(), 2.0 * 0.8 * (0.05 * 50.0 as Real).sqrt()))
            } else {
                (None, diag6(2.0 * 0.8 * (3.0 * k).sqrt(), 3.0))
            };
            let mut ctrl = Impedance::new(model.clone(), cfg, diag6(k, 50.0), damping, inertia).unwrap();
            let mut sim = Sim::new(&model, frame, &PANDA_Q0);
            sim.plane = Some(plane);
            let recs = sim.run(&mut ctrl, 4.0, 1);
            let f = mean_force_z(&recs, 3.5);
            eprintln!("k_e = {k_e:.0e}, inertia {with_inertia}: force {f:.4} N, predicted {predicted:.4} N");
            let rel = (f - predicted).abs() / predicted;
            eprintln!("  relative error {rel:.2e}");
            // measured (mean over 3.5-4 s): <= 4.1e-13 relative with the inertia shaping, <= 4.9e-6 without
            // (the slow mode of Lambda-inertia still settling); a stiffness scaled by 0.985 is off by ~1.5e-2
            let bound = if with_inertia { 4e-12 } else { 5e-5 };
            assert!(rel < bound, "k_e = {k_e}: {f} N vs {predicted} N (relative {rel:.2e})");
        }
    }
}

/// The largest deviation of the tool's x from the designed step response of `M_d xdd + D xd + K x = 0`
/// (`M_d` = 2 kg, K = 200 N/m, zeta = 0.5) to a 5 cm step, as a fraction of the step; `zoh`: the torque
/// held over each 1 ms step (else the law evaluated at every RK4 stage).
fn impedance_step_deviation(zoh: bool, k_scale: Real, m_scale: Real) -> Real {
    let (model, frame) = panda();
    let p0 = start_pose();
    let step = 0.05;
    let (m, k, zeta) = (2.0, 200.0, 0.5);
    let d = 2.0 * zeta * (m * k as Real).sqrt();
    let reference = Se3::new(p0.rot, p0.trans + Vec3::new(step, 0.0, 0.0));
    let mut cfg = TaskConfig::new(frame, PoseReference::Constant(reference));
    cfg.posture = Some(posture(&PANDA_Q0));
    let mut ctrl = Impedance::new(
        model.clone(),
        cfg,
        diag6(k * k_scale, 20.0),
        diag6(d, 2.0 * 0.05_f64.sqrt() * 20f64.sqrt()),
        Some(diag6(m * m_scale, 0.05)),
    )
    .unwrap();
    let mut sim = Sim::new(&model, frame, &PANDA_Q0);
    sim.zoh = zoh;
    let recs = sim.run(&mut ctrl, 2.0, 1);
    let wn = (k / m as Real).sqrt();
    let wd = wn * (1.0 - zeta * zeta as Real).sqrt();
    let mut worst: Real = 0.0;
    for r in &recs {
        let x = step
            * (1.0
                - (-zeta * wn * r.t).exp()
                    * ((wd * r.t).cos() + zeta / (1.0 - zeta * zeta as Real).sqrt() * (wd * r.t).sin()));
        worst = worst.max((r.pose.trans.x - p0.trans.x - x).abs());
    }
    worst / step
}

#[test]
fn impedance_free_space_transient_matches_the_designed_second_order_response() {
    // the continuous-time law (evaluated at every RK4 stage) is the designed response up to RK4's error:
    // measured 6.5e-11 of the step
    let exact = impedance_step_deviation(false, 1.0, 1.0);
    // with the torque held over each 1 ms step (as on a robot): measured 0.31 % of the step (README)
    let held = impedance_step_deviation(true, 1.0, 1.0);
    eprintln!("free-space transient: largest deviation from the designed response {:.2e} (continuous law), {:.2} % (held torque) of the step", exact, 100.0 * held);
    assert!(exact < EXACT_TRANSIENT, "continuous law: {exact:.2e} of the step");
    assert!(held < 0.005, "held torque: {:.2} % of the step", 100.0 * held);
}

#[test]
fn impedance_transient_tells_a_5_percent_stiffness_or_inertia_error() {
    // the mutations of issue 16 item 5 (2.75 % and 3.1 % with the held torque, both under the old 5 %)
    for (k, m) in [(0.95, 1.0), (1.0, 1.1), (1.0, 0.95)] {
        let dev = impedance_step_deviation(false, k, m);
        eprintln!("stiffness x{k}, inertia x{m}: deviation {dev:.2e} of the step");
        assert!(dev > 100.0 * EXACT_TRANSIENT, "a stiffness x{k} / inertia x{m} passes: {dev:.2e}");
    }
}

#[test]
fn admittance_displaces_by_k_inverse_f_under_a_known_push() {
    let (model, frame) = panda();
    let p0 = start_pose();
    let push = Vec3::new(0.0, 10.0, -4.0);
    let k = Mat6::from_diagonal(&Vec6::new(1000.0, 1000.0, 2000.0, 50.0, 50.0, 50.0));
    let m = diag6(2.0, 0.1);
    let d = Mat6::from_diagonal(&Vec6::new(
        2.0 * (2.0 * 1000.0 as Real).sqrt(),
        2.0 * (2.0 * 1000.0 as Real).sqrt(),
        2.0 * (2.0 * 2000.0 as Real).sqrt(),
        2.0 * (0.1 * 50.0 as Real).sqrt(),
        2.0 * (0.1 * 50.0 as Real).sqrt(),
        2.0 * (0.1 * 50.0 as Real).sqrt(),
    ));
    let mut cfg = TaskConfig::new(frame, PoseReference::Constant(p0));
    cfg.posture = Some(posture(&PANDA_Q0));
    let mut ctrl = Admittance::new(model.clone(), cfg, k, d, m, diag6(400.0, 400.0), diag6(40.0, 40.0), true).unwrap();
    let mut sim = Sim::new(&model, frame, &PANDA_Q0);
    sim.push = push;
    let recs = sim.run(&mut ctrl, 3.0, 10);
    let dp = recs.last().unwrap().pose.trans - p0.trans;
    let expected = Vec3::new(push.x / 1000.0, push.y / 1000.0, push.z / 2000.0);
    let rel = (dp - expected).norm() / expected.norm();
    eprintln!("admittance: displacement {dp:?}, K^-1 F = {expected:?}, relative error {rel:.2e}");
    // measured 4.6e-10 (README "1e-9")
    assert!(rel < 5e-9, "displaced by {dp:?}, expected {expected:?}: relative {rel:.2e}");
}

fn direct_force(
    model: &Arc<armkit::Model>,
    frame: usize,
    reference: PoseReference,
    cutoff: Real,
    bias: Vec6,
) -> ForceMotion {
    let mut cfg = TaskConfig::new(frame, reference);
    cfg.posture = Some(posture(&PANDA_Q0));
    cfg.filter.cutoff = cutoff;
    cfg.filter.bias = bias;
    let (sel, f) = ForceMotion::direction(&Vec3::new(0.0, 0.0, -1.0), 10.0).unwrap();
    ForceMotion::new(
        "DirectForce",
        model.clone(),
        cfg,
        diag6(400.0, 400.0),
        diag6(40.0, 40.0),
        sel,
        f,
        // k_v = 300 1/s: the impact on a 1e5 N/m table is about critically damped (Lambda k_v ~ 2 sqrt(Lambda k_e))
        [0.0, 20.0, 300.0, 10.0],
    )
    .unwrap()
}

#[test]
fn direct_force_reaches_10n_without_losing_contact() {
    let (model, frame) = panda();
    let p0 = start_pose();
    for k_e in [1e4, 1e5] {
        let mut ctrl = direct_force(&model, frame, PoseReference::Constant(p0), 0.0, Vec6::zeros());
        let mut sim = Sim::new(&model, frame, &PANDA_Q0);
        sim.plane = Some(table(k_e));
        let recs = sim.run(&mut ctrl, 3.0, 1);
        let first = recs.iter().position(|r| r.force.z > 0.0).expect("never touched the table");
        let lost = recs[first..].iter().filter(|r| r.force.z <= 0.0).count();
        let f = recs.last().unwrap().force.z;
        // the in-plane drift once settled, and during the approach (the decoupling term keeps the force
        // command from pushing the tool sideways through the off-diagonal terms of Lambda^-1)
        let xy = ((recs.last().unwrap().pose.trans - p0.trans).xy()).norm();
        let xy_peak = recs.iter().map(|r| ((r.pose.trans - p0.trans).xy()).norm()).fold(0.0, Real::max);
        eprintln!("k_e = {k_e:.0e}: peak in-plane excursion during the approach {xy_peak:.1e} m");
        eprintln!("k_e = {k_e:.0e}: contact at t = {:.3} s, final force {f:.4} N (|f - 10| {:.1e}), lost contact on {lost} steps, xy drift {xy:.1e} m", recs[first].t, (f - 10.0).abs());
        assert_eq!(lost, 0, "lost contact after touching");
        assert!((f - 10.0).abs() < FORCE_TOL, "steady force {f} N");
        assert!(xy < 1e-4, "in-plane drift {xy} m");
        assert!(xy_peak < 1e-3, "in-plane excursion during the approach {xy_peak} m");
    }
}

/// A line on the table after a pause: constant at `a` until `t0`, then to `a + d` with a quintic law.
#[derive(Debug)]
struct PausedLine {
    a: Se3,
    d: Vec3,
    t0: Real,
    duration: Real,
}

impl CartesianTrajectory for PausedLine {
    fn duration(&self) -> Real {
        self.t0 + self.duration
    }
    fn eval(&self, t: Real) -> CartesianSample {
        let tau = ((t - self.t0) / self.duration).clamp(0.0, 1.0);
        let inside = tau > 0.0 && tau < 1.0;
        let s = 10.0 * tau.powi(3) - 15.0 * tau.powi(4) + 6.0 * tau.powi(5);
        let sd =
            if inside { (30.0 * tau.powi(2) - 60.0 * tau.powi(3) + 30.0 * tau.powi(4)) / self.duration } else { 0.0 };
        let sdd =
            if inside { (60.0 * tau - 180.0 * tau.powi(2) + 120.0 * tau.powi(3)) / self.duration.powi(2) } else { 0.0 };
        let mut twist = Vec6::zeros();
        let mut acc = Vec6::zeros();
        for r in 0..3 {
            twist[r] = self.d[r] * sd;
            acc[r] = self.d[r] * sdd;
        }
        CartesianSample { pose: Se3::new(self.a.rot, self.a.trans + self.d * s), twist, acc }
    }
}

#[test]
fn hybrid_control_holds_10n_while_following_a_20cm_line_on_the_table() {
    let (model, frame) = panda();
    let p0 = start_pose();
    let line = PausedLine { a: p0, d: Vec3::new(0.2, 0.0, 0.0), t0: 1.0, duration: 3.0 };
    let reference =
        PoseReference::Trajectory(Arc::new(PausedLine { a: line.a, d: line.d, t0: line.t0, duration: line.duration }));
    let mut cfg = TaskConfig::new(frame, reference);
    cfg.posture = Some(posture(&PANDA_Q0));
    // task frame = world axes, force along its z (the table's normal), motion along x and y
    let (sel, f) = ForceMotion::task_frame(&Mat3::identity(), [false, false, true], &Vec3::new(0.0, 0.0, -10.0));
    let mut ctrl = ForceMotion::new(
        "HybridForceMotion",
        model.clone(),
        cfg,
        diag6(400.0, 400.0),
        diag6(40.0, 40.0),
        sel,
        f,
        [0.0, 10.0, 50.0, 10.0],
    )
    .unwrap();
    let mut sim = Sim::new(&model, frame, &PANDA_Q0);
    sim.plane = Some(table(1e4));
    let recs = sim.run(&mut ctrl, 5.5, 1);
    let mut worst_pos: Real = 0.0;
    let mut worst_f: Real = 0.0;
    for r in recs.iter().filter(|r| r.t >= 1.0) {
        let x_d = line.eval(r.t).pose.trans;
        worst_pos = worst_pos.max((r.pose.trans - x_d).xy().norm());
        worst_f = worst_f.max((r.force.z - 10.0).abs());
    }
    let f_end = recs.last().unwrap().force.z;
    let travelled = recs.last().unwrap().pose.trans.x - p0.trans.x;
    eprintln!("hybrid: largest in-plane error {worst_pos:.2e} m, largest |f - 10| {worst_f:.2e} N during the slide, final {f_end:.4} N, travelled {travelled:.6} m");
    // measured: in-plane error 1.30e-6 m (README), bounds 10x
    assert!((travelled - 0.2).abs() < 1.5e-5, "travelled {travelled} m");
    assert!(worst_pos < 1.5e-5, "in-plane error {worst_pos} m");
    assert!(worst_f < HYBRID_FORCE_TOL, "force left 10 N by {worst_f} N during the slide");
    assert!((f_end - 10.0).abs() < FORCE_TOL);
}

#[test]
fn a_noisy_biased_sensor_is_filtered_and_a_lost_contact_recovers() {
    let (model, frame) = panda();
    let p0 = start_pose();
    // +-3 N uniform noise on every axis and a 2 N offset along the sensor's z, known from calibration
    let bias = Vec6::new(0.0, 0.0, 2.0, 0.0, 0.0, 0.0);
    let mut ctrl = direct_force(&model, frame, PoseReference::Constant(p0), 15.0, bias);
    let mut sim = Sim::new(&model, frame, &PANDA_Q0);
    sim.plane = Some(table(1e4));
    sim.bias = bias;
    sim.noise = 3.0;
    let recs = sim.run(&mut ctrl, 3.0, 1);
    let f = mean_force_z(&recs, 2.0);
    eprintln!("noisy sensor: mean force {f:.4} N over the last second");
    assert!((f - 10.0).abs() < 0.1, "mean force {f}");
    // the table drops by 5 mm: contact is lost, then found again
    let mut pl = sim.plane.unwrap();
    pl.point.z -= 0.005;
    sim.plane = Some(pl);
    let recs = sim.run(&mut ctrl, 6.0, 1);
    assert!(recs.iter().any(|r| r.force.z == 0.0), "contact was never lost");
    let f = mean_force_z(&recs, 5.0);
    eprintln!("after the loss of contact: mean force {f:.4} N");
    assert!((f - 10.0).abs() < 0.1, "did not recover: {f} N");
}

#[test]
fn interaction_laws_need_a_sensor_and_reject_bad_parameters() {
    let (model, frame) = panda();
    let p0 = start_pose();
    let mut ctrl = direct_force(&model, frame, PoseReference::Constant(p0), 0.0, Vec6::zeros());
    let none = Sensors::default();
    let mut tau = [0.0; 7];
    let e = ctrl.compute(&ControlInput { t: 0.0, q: &PANDA_Q0, qd: &[0.0; 7], sensors: &none }, &mut tau).unwrap_err();
    assert!(e.to_string().contains("sensor"));
    assert!(ForceMotion::direction(&Vec3::zeros(), 1.0).is_err());
    let cfg = TaskConfig::new(frame, PoseReference::Constant(p0));
    assert!(
        Impedance::new(model.clone(), cfg.clone(), diag6(1.0, 1.0), diag6(1.0, 1.0), Some(-Mat6::identity())).is_err()
    );
    let mut i =
        Impedance::new(model.clone(), cfg.clone(), diag6(1.0, 1.0), diag6(1.0, 1.0), Some(Mat6::identity())).unwrap();
    assert!(i.compute(&ControlInput { t: 0.0, q: &PANDA_Q0, qd: &[0.0; 7], sensors: &none }, &mut tau).is_err());
    let mut i = Impedance::new(model.clone(), cfg.clone(), diag6(1.0, 1.0), diag6(1.0, 1.0), None).unwrap();
    i.compute(&ControlInput { t: 0.0, q: &PANDA_Q0, qd: &[0.0; 7], sensors: &none }, &mut tau).unwrap();
    assert!(Admittance::new(
        model.clone(),
        cfg.clone(),
        diag6(1.0, 1.0),
        diag6(1.0, 1.0),
        Mat6::zeros(),
        diag6(1.0, 1.0),
        diag6(1.0, 1.0),
        true
    )
    .is_err());
    let (sel, f) = ForceMotion::direction(&Vec3::z(), 1.0).unwrap();
    assert!(ForceMotion::new(
        "DirectForce",
        model.clone(),
        cfg.clone(),
        diag6(1.0, 1.0),
        diag6(1.0, 1.0),
        sel,
        f,
        [-1.0, 0.0, 0.0, 0.0]
    )
    .is_err());
    // state round trip
    let mut a = direct_force(&model, frame, PoseReference::Constant(p0), 0.0, Vec6::zeros());
    let mut sim = Sim::new(&model, frame, &PANDA_Q0);
    sim.plane = Some(table(1e4));
    sim.run(&mut a, 0.3, 100);
    let s = a.state();
    let mut b = direct_force(&model, frame, PoseReference::Constant(p0), 0.0, Vec6::zeros());
    b.set_state(&s).unwrap();
    assert_eq!(b.state(), s);
    assert!(b.set_state(&s[1..]).is_err());
}
