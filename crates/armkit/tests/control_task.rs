//! Task-space motion control in simulation (test-local RK4 over `algo::forward_dynamics`, see
//! `control_task_sim`): the claims of the course notes on operational-space control, the Jacobian-
//! transpose PD, the null-space projectors, the orientation errors and IK + computed torque. Every oracle
//! is independent of the controller: the straight line between start and target, the closed-form
//! response of the designed second-order error dynamics, the rotation angle of `rd r^T`.

mod control_task_sim;

use std::sync::Arc;

use armkit::control::orientation::{orientation_error, OrientationError};
use armkit::control::task::{Bias, Needs, WrenchUse};
use armkit::control::IKComputedTorque;
use armkit::control::{ControlInput, Controller, PoseReference, Sensors};
use armkit::control::{OperationalSpace, TaskSpacePD};
use armkit::control::{Posture, Projector, TaskConfig};
use armkit::math::{DMat, DVec, Mat3, Mat6, Real, Vec3, Vec6};
use armkit::spatial::rotation::{axis_angle_to_matrix, log_so3, matrix_to_rpy, matrix_to_zyz, rpy_to_matrix};
use armkit::spatial::Se3;
use armkit::trajectory::{CartesianSample, CartesianTrajectory};
use control_task_sim::{panda, Sim, PANDA_Q0};

fn posture(q0: &[Real], kp: Real, kd: Real, projector: Projector) -> Posture {
    let n = q0.len();
    Posture {
        q0: DVec::from_column_slice(q0),
        kp: DMat::from_diagonal_element(n, n, kp),
        kd: DMat::from_diagonal_element(n, n, kd),
        projector,
    }
}

fn start_pose() -> Se3 {
    let (model, frame) = panda();
    let mut sim = Sim::new(&model, frame, &PANDA_Q0);
    let _ = frame;
    sim.pose()
}

/// Largest distance of the recorded tool positions from the segment `a -> b`.
fn deviation_from_line(recs: &[control_task_sim::Rec], a: &Vec3, b: &Vec3) -> Real {
    let u = (b - a).normalize();
    recs.iter().map(|r| (r.pose.trans - a - u * (r.pose.trans - a).dot(&u)).norm()).fold(0.0, Real::max)
}

#[test]
fn osc_moves_along_a_straight_line_to_a_30cm_step_and_pd_does_not() {
    let (model, frame) = panda();
    let p0 = start_pose();
    // a 30 cm step along -x (towards the base; +x would end at the edge of the workspace)
    let step = -0.3;
    let target = Se3::new(p0.rot, p0.trans + Vec3::new(step, 0.0, 0.0));
    let mut cfg = TaskConfig::new(frame, PoseReference::Constant(target));
    cfg.posture = Some(posture(&PANDA_Q0, 10.0, 5.0, Projector::Dynamic));
    // critically damped, w_n = 10 rad/s
    let mut osc =
        OperationalSpace::new(model.clone(), cfg.clone(), Mat6::identity() * 100.0, Mat6::identity() * 20.0).unwrap();
    let mut sim = Sim::new(&model, frame, &PANDA_Q0);
    let recs = sim.run(&mut osc, 2.0, 1);
    let dev = deviation_from_line(&recs, &p0.trans, &target.trans);
    let end = recs.last().unwrap();
    eprintln!(
        "OSC: start {:?}, end error {:.2e} m, deviation {dev:.2e} m, damping {}",
        p0.trans,
        (end.pose.trans - target.trans).norm(),
        osc.core.state().damping_applied
    );
    assert!((end.pose.trans - target.trans).norm() < 1e-3, "OSC did not reach the target");
    // measured 2.75e-5 m (README "2.8e-5 m"); the bound is 10x
    assert!(dev <= 3e-4, "OSC deviates from the line by {dev} m");
    // the step along x disturbs y and z by < 1e-3 of the step
    let yz = recs
        .iter()
        .map(|r| (r.pose.trans.y - p0.trans.y).abs().max((r.pose.trans.z - p0.trans.z).abs()))
        .fold(0.0, Real::max);
    eprintln!("OSC: y/z disturbed by {yz:.2e} m");
    assert!(yz < 1e-3 * 0.3, "y/z disturbed by {yz} m");
    // and x follows the designed critically damped response x(t) = 0.3 (1 - (1 + w t) e^{-w t})
    for r in &recs {
        let w = 10.0;
        let x = step * (1.0 - (1.0 + w * r.t) * (-w * r.t).exp());
        assert!((r.pose.trans.x - p0.trans.x - x).abs() < 0.01 * 0.3, "x(t) off the design at t = {}", r.t);
    }

    // Jacobian-transpose PD: the same stiffness seen through Lambda(q) gives a curved path
    let lambda = {
        let needs = Needs { bias: Bias::Gravity, inertia: true, wrench: WrenchUse::Ignore };
        let input = ControlInput { t: 0.0, q: &PANDA_Q0, qd: &[0.0; 7], sensors: &Sensors::default() };
        osc.core.evaluate("test", &input, needs).unwrap();
        osc.core.state().lambda
    };
    let m = lambda[(0, 0)];
    let kp = Mat6::from_diagonal(&Vec6::new(100.0 * m, 100.0 * m, 100.0 * m, 60.0, 60.0, 60.0));
    let kd = Mat6::from_diagonal(&Vec6::new(20.0 * m, 20.0 * m, 20.0 * m, 4.0, 4.0, 4.0));
    let mut pd = TaskSpacePD::new(model.clone(), cfg, kp, kd).unwrap();
    let mut sim = Sim::new(&model, frame, &PANDA_Q0);
    let recs = sim.run(&mut pd, 3.0, 1);
    let dev_pd = deviation_from_line(&recs, &p0.trans, &target.trans);
    eprintln!("largest deviation from the line: OSC {dev:.2e} m, TaskSpacePD {dev_pd:.2e} m");
    assert!((recs.last().unwrap().pose.trans - target.trans).norm() < 5e-3, "PD did not converge");
    assert!(dev_pd > 10.0 * dev.max(1e-4), "TaskSpacePD's path is not curved: {dev_pd} m");
}

fn elbow_frame(model: &armkit::Model) -> usize {
    model.frame_index("panda_link4").unwrap()
}

#[test]
fn dynamically_consistent_posture_moves_the_elbow_not_the_tool_and_the_kinematic_projector_disturbs_it() {
    let (model, frame) = panda();
    let p0 = start_pose();
    let elbow = elbow_frame(&model);
    // the posture: a step along the self-motion (the null space of J at the start)
    let mut d = armkit::Data::new(&model);
    armkit::algo::frame_jacobian(&model, &mut d, &PANDA_Q0, frame, armkit::algo::Reference::World);
    let j = DMat::from_fn(6, 7, |r, c| d.jacobian[(r, c)]);
    // the eigenvector of J^T J of eigenvalue 0 spans the null space of the 6x7 Jacobian
    let full = j.transpose() * &j;
    let eig = full.symmetric_eigen();
    let k0 = (0..7).min_by(|&a, &b| eig.eigenvalues[a].partial_cmp(&eig.eigenvalues[b]).unwrap()).unwrap();
    assert!(eig.eigenvalues[k0].abs() < 1e-10);
    let n = eig.eigenvectors.column(k0).into_owned();
    let mut q_post = PANDA_Q0;
    for k in 0..7 {
        q_post[k] += 0.5 * n[k] / n.norm();
    }
    let mut moved = [0.0; 2];
    let mut elbow_moved = [0.0; 2];
    for (i, proj) in [Projector::Dynamic, Projector::Kinematic].into_iter().enumerate() {
        let mut cfg = TaskConfig::new(frame, PoseReference::Constant(p0));
        cfg.posture = Some(posture(&q_post, 30.0, 10.0, proj));
        let mut osc =
            OperationalSpace::new(model.clone(), cfg, Mat6::identity() * 100.0, Mat6::identity() * 20.0).unwrap();
        let mut sim = Sim::new(&model, frame, &PANDA_Q0);
        // the continuous-time law (controller at every RK4 stage): the identity J H^-1 N^T = 0 holds exactly
        sim.zoh = false;
        let recs = sim.run(&mut osc, 1.5, 1);
        moved[i] = recs.iter().map(|r| (r.pose.trans - p0.trans).norm()).fold(0.0, Real::max);
        let mut d = armkit::Data::new(&model);
        armkit::algo::forward_kinematics(&model, &mut d, &PANDA_Q0);
        let e0 = armkit::algo::frame_placement(&model, &d, elbow).trans;
        armkit::algo::forward_kinematics(&model, &mut d, &recs.last().unwrap().q);
        elbow_moved[i] = (armkit::algo::frame_placement(&model, &d, elbow).trans - e0).norm();
    }
    eprintln!(
        "tool moved: dynamic {:.2e} m, kinematic {:.2e} m; elbow moved {:.3} / {:.3} m",
        moved[0], moved[1], elbow_moved[0], elbow_moved[1]
    );
    assert!(elbow_moved[0] > 0.02, "the posture task did not move the elbow");
    // measured 1.55e-9 m with the law at every RK4 stage (in `armkit.Simulation`, the torque held over each
    // step, the tool moves O(dt): python/tests/test_claims_posture_sim.py)
    assert!(moved[0] < 1.5e-8, "dynamic projector: tool moved {} m", moved[0]);
    assert!(moved[1] > 1e-4, "kinematic projector: tool moved only {} m", moved[1]);
}

/// The angle of the rotation still to go.
fn angle(rd: &Mat3, r: &Mat3) -> Real {
    log_so3(&(rd * r.transpose())).norm()
}

#[test]
fn every_orientation_error_converges_from_120_degrees() {
    let (model, frame) = panda();
    // a start with the tool tilted, where neither RPY nor ZYZ angles are near their singularity
    let mut q0 = PANDA_Q0;
    q0[5] = 1.2;
    q0[6] = 0.3;
    let mut sim = Sim::new(&model, frame, &q0);
    let p0 = sim.pose();
    // pick the axis whose straight path in both Euler spaces stays away from the singularities
    let axes = [
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(1.0, 1.0, 0.0).normalize(),
        Vec3::new(1.0, 0.0, 1.0).normalize(),
        Vec3::new(0.0, 1.0, 1.0).normalize(),
    ];
    let margin = |a: &Vec3| -> Real {
        let rd = axis_angle_to_matrix(a, 120f64.to_radians()) * p0.rot;
        let (r0, r1) = (matrix_to_rpy(&p0.rot), matrix_to_rpy(&rd));
        let (z0, z1) = (matrix_to_zyz(&p0.rot), matrix_to_zyz(&rd));
        let e_rpy = orientation_error(OrientationError::EulerRpy, &rd, &p0.rot);
        let e_zyz = orientation_error(OrientationError::EulerZyz, &rd, &p0.rot);
        (0..=20)
            .map(|k| {
                let s = k as Real / 20.0;
                let p = r0.1 + s * e_rpy.y;
                let b = z0.1 + s * e_zyz.y;
                p.cos().abs().min(b.sin().abs())
            })
            .fold(Real::INFINITY, Real::min)
            .min(r1.1.cos().abs())
            .min(z1.1.sin().abs())
    };
    let axis = axes.iter().copied().max_by(|a, b| margin(a).partial_cmp(&margin(b)).unwrap()).unwrap();
    assert!(margin(&axis) > 0.2);
    let rd = axis_angle_to_matrix(&axis, 120f64.to_radians()) * p0.rot;
    let target = Se3::new(rd, p0.trans);
    assert!((angle(&rd, &p0.rot) - 120f64.to_radians()).abs() < 1e-9);
    for kind in ["rotation_matrix", "angle_axis", "euler_rpy", "euler_zyz", "quaternion"] {
        let mut cfg = TaskConfig::new(frame, PoseReference::Constant(target));
        cfg.orientation = kind.parse().unwrap();
        cfg.posture = Some(posture(&q0, 5.0, 3.0, Projector::Dynamic));
        let mut osc =
            OperationalSpace::new(model.clone(), cfg, Mat6::identity() * 36.0, Mat6::identity() * 12.0).unwrap();
        let mut sim = Sim::new(&model, frame, &q0);
        let recs = sim.run(&mut osc, 4.0, 10);
        let last = recs.last().unwrap();
        let th = angle(&rd, &last.pose.rot);
        eprintln!("{kind}: final angle {th:.2e} rad, position error {:.2e} m", (last.pose.trans - p0.trans).norm());
        assert!(th < 1e-3, "{kind}: did not converge ({th} rad left)");
        assert!((last.pose.trans - p0.trans).norm() < 1e-3, "{kind}: position drifted");
    }
}

#[test]
fn euler_angles_near_their_singularity_are_detected() {
    let (model, frame) = panda();
    let p0 = start_pose();
    for (kind, rot) in [
        ("euler_rpy", rpy_to_matrix(0.3, std::f64::consts::FRAC_PI_2 - 0.005, 0.2)),
        ("euler_zyz", axis_angle_to_matrix(&Vec3::z(), 0.4) * axis_angle_to_matrix(&Vec3::y(), 0.004)),
    ] {
        let mut cfg = TaskConfig::new(frame, PoseReference::Constant(Se3::new(rot, p0.trans)));
        cfg.orientation = kind.parse().unwrap();
        let mut osc =
            OperationalSpace::new(model.clone(), cfg.clone(), Mat6::identity() * 36.0, Mat6::identity() * 12.0)
                .unwrap();
        let mut tau = [0.0; 7];
        let s = Sensors::default();
        let err =
            osc.compute(&ControlInput { t: 0.0, q: &PANDA_Q0, qd: &[0.0; 7], sensors: &s }, &mut tau).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("representation singularity") && msg.contains(kind), "{msg}");
        // the same target is fine with the quaternion error
        cfg.orientation = OrientationError::Quaternion;
        let mut osc =
            OperationalSpace::new(model.clone(), cfg, Mat6::identity() * 36.0, Mat6::identity() * 12.0).unwrap();
        osc.compute(&ControlInput { t: 0.0, q: &PANDA_Q0, qd: &[0.0; 7], sensors: &s }, &mut tau).unwrap();
    }
}

#[test]
fn quaternion_error_takes_the_short_way_from_an_antipodal_start() {
    let (model, frame) = panda();
    let p0 = start_pose();
    // the same orientation given by -q: no error, no motion
    let q = p0.quat();
    let flipped = Se3::from_trans_quat(p0.trans, [-q[0], -q[1], -q[2], -q[3]]).unwrap();
    assert!(orientation_error(OrientationError::Quaternion, &flipped.rot, &p0.rot).norm() < 1e-12);
    // 170 degrees away: the error rotates the 170 degrees, never the 190 of the long way
    let rd = axis_angle_to_matrix(&Vec3::new(0.0, 0.0, 1.0), 170f64.to_radians()) * p0.rot;
    let target = Se3::from_trans_quat(p0.trans, {
        let qd = Se3::new(rd, p0.trans).quat();
        // hand the controller the sign that is antipodal to the current quaternion's hemisphere
        let dot = qd.iter().zip(q.iter()).map(|(a, b)| a * b).sum::<Real>();
        if dot > 0.0 {
            [-qd[0], -qd[1], -qd[2], -qd[3]]
        } else {
            qd
        }
    })
    .unwrap();
    let mut cfg = TaskConfig::new(frame, PoseReference::Constant(target));
    cfg.posture = Some(posture(&PANDA_Q0, 5.0, 3.0, Projector::Dynamic));
    let mut osc = OperationalSpace::new(model.clone(), cfg, Mat6::identity() * 36.0, Mat6::identity() * 12.0).unwrap();
    let mut sim = Sim::new(&model, frame, &PANDA_Q0);
    let recs = sim.run(&mut osc, 3.0, 5);
    let mut prev = angle(&rd, &p0.rot);
    for r in &recs {
        let th = angle(&rd, &r.pose.rot);
        assert!(th <= prev + 1e-6, "the angle to go grew at t = {} ({} -> {})", r.t, prev, th);
        prev = th;
    }
    assert!(prev < 1e-3, "did not converge: {prev} rad left");
}

/// A straight line from `a` to `b` with a quintic time law over `duration`, constant orientation.
#[derive(Debug)]
struct Line {
    a: Se3,
    b: Vec3,
    duration: Real,
}

impl CartesianTrajectory for Line {
    fn duration(&self) -> Real {
        self.duration
    }
    fn eval(&self, t: Real) -> CartesianSample {
        let tau = (t / self.duration).clamp(0.0, 1.0);
        let s = 10.0 * tau.powi(3) - 15.0 * tau.powi(4) + 6.0 * tau.powi(5);
        let inside = t > 0.0 && t < self.duration;
        let sd =
            if inside { (30.0 * tau.powi(2) - 60.0 * tau.powi(3) + 30.0 * tau.powi(4)) / self.duration } else { 0.0 };
        let sdd =
            if inside { (60.0 * tau - 180.0 * tau.powi(2) + 120.0 * tau.powi(3)) / self.duration.powi(2) } else { 0.0 };
        let d = self.b - self.a.trans;
        let mut twist = Vec6::zeros();
        let mut acc = Vec6::zeros();
        for r in 0..3 {
            twist[r] = d[r] * sd;
            acc[r] = d[r] * sdd;
        }
        CartesianSample { pose: Se3::new(self.a.rot, self.a.trans + d * s), twist, acc }
    }
}

#[test]
fn ik_computed_torque_tracks_a_line_with_the_designed_second_order_error() {
    let (model, frame) = panda();
    let p0 = start_pose();
    // the line starts 2 cm beside the tool: the error must decay as e(t) = e0 (1 + w t) e^{-w t}
    let e0 = Vec3::new(0.0, 0.02, 0.0);
    let a = Se3::new(p0.rot, p0.trans + e0);
    let line = Line { a, b: a.trans + Vec3::new(0.25, 0.0, -0.1), duration: 1.5 };
    let w = 12.0;
    for proj in [Projector::Dynamic, Projector::Kinematic] {
        let mut cfg = TaskConfig::new(frame, PoseReference::Trajectory(Arc::new(Line { ..line_clone(&line) })));
        cfg.posture = Some(posture(&PANDA_Q0, 25.0, 10.0, proj));
        let mut ctrl =
            IKComputedTorque::new(model.clone(), cfg, Mat6::identity() * (w * w), Mat6::identity() * (2.0 * w))
                .unwrap();
        let mut sim = Sim::new(&model, frame, &PANDA_Q0);
        let recs = sim.run(&mut ctrl, 2.0, 1);
        let mut worst: Real = 0.0;
        for r in &recs {
            let x_d = line.eval(r.t).pose.trans;
            let e = x_d - r.pose.trans;
            let pred = e0 * (1.0 + w * r.t) * (-w * r.t).exp();
            worst = worst.max((e - pred).norm());
        }
        eprintln!("{proj:?}: largest |e - e_designed| = {worst:.2e} m (e0 = 2 cm)");
        assert!(worst < 0.02 * e0.norm(), "{proj:?}: the tracking error left the designed dynamics by {worst} m");
    }
}

fn line_clone(l: &Line) -> Line {
    Line { a: l.a, b: l.b, duration: l.duration }
}

#[test]
fn bad_settings_are_typed_errors() {
    let (model, frame) = panda();
    assert!("euler_xyz".parse::<OrientationError>().is_err());
    assert!("dynamicc".parse::<Projector>().is_err());
    let mut cfg = TaskConfig::new(frame, PoseReference::Constant(Se3::identity()));
    cfg.mask = [false; 6];
    assert!(OperationalSpace::new(model.clone(), cfg, Mat6::identity(), Mat6::identity()).is_err());
    let mut cfg = TaskConfig::new(frame, PoseReference::Constant(Se3::identity()));
    cfg.orientation = OrientationError::EulerRpy;
    cfg.mask = [true, true, true, true, false, false];
    assert!(OperationalSpace::new(model.clone(), cfg, Mat6::identity(), Mat6::identity()).is_err());
    let cfg = TaskConfig::new(frame + 100, PoseReference::Constant(Se3::identity()));
    assert!(OperationalSpace::new(model.clone(), cfg, Mat6::identity(), Mat6::identity()).is_err());
    let cfg = TaskConfig::new(frame, PoseReference::Constant(Se3::identity()));
    assert!(OperationalSpace::new(model.clone(), cfg, Mat6::identity() * Real::NAN, Mat6::identity()).is_err());
    let mut cfg = TaskConfig::new(frame, PoseReference::Constant(Se3::identity()));
    cfg.posture = Some(posture(&[0.0; 3], 1.0, 1.0, Projector::Dynamic));
    assert!(OperationalSpace::new(model, cfg, Mat6::identity(), Mat6::identity()).is_err());
}

#[test]
fn position_only_mask_leaves_the_orientation_free() {
    let (model, frame) = panda();
    let p0 = start_pose();
    let target = Se3::new(axis_angle_to_matrix(&Vec3::x(), 1.0) * p0.rot, p0.trans + Vec3::new(0.1, 0.05, 0.0));
    let mut cfg = TaskConfig::new(frame, PoseReference::Constant(target));
    cfg.mask = [true, true, true, false, false, false];
    cfg.posture = Some(posture(&PANDA_Q0, 10.0, 5.0, Projector::Dynamic));
    let mut osc = OperationalSpace::new(model.clone(), cfg, Mat6::identity() * 100.0, Mat6::identity() * 20.0).unwrap();
    let mut sim = Sim::new(&model, frame, &PANDA_Q0);
    let recs = sim.run(&mut osc, 2.0, 10);
    let last = recs.last().unwrap();
    assert!((last.pose.trans - target.trans).norm() < 1e-3);
    // the orientation target (1 rad away) is ignored
    assert!(angle(&target.rot, &last.pose.rot) > 0.5);
    assert!(last.error[3..].iter().all(|&x| x == 0.0));
}
