//! Redundancy resolution, singularity analysis and statics: projector identities, secondary tasks,
//! singular configurations with directions predicted by hand, and virtual work against FK.

mod ik_common;

use armkit::algo::redundancy::{
    diff_ik, joint_limit_gradient, joint_limit_measure, manipulability_gradient, posture_gradient,
};
use armkit::algo::singularity::{self as sing, task_jacobian};
use armkit::algo::{self, Reference};
use armkit::ik::SplitMix64;
use armkit::math::{DMat, DVec, Vec3, Vec6};
use armkit::spatial::rotation::log_so3;
use armkit::spatial::Force;
use armkit::{Data, Model};

fn jac(model: &Model, q: &[f64], frame: usize, reference: Reference) -> DMat {
    let mut data = Data::new(model);
    task_jacobian(model, &mut data, q, frame, reference, None)
}

fn rand_vec6(rng: &mut SplitMix64) -> Vec6 {
    Vec6::from_fn(|_, _| rng.uniform(-1.0, 1.0))
}

fn arms() -> Vec<Model> {
    vec![ik_common::panda(), ik_common::iiwa14(), armkit::models::load("panda").unwrap()]
}

#[test]
fn nullspace_motion_does_not_move_the_frame() {
    let mut rng = SplitMix64::new(1);
    for model in arms() {
        let frame = model.end_effector;
        let mut data = Data::new(&model);
        for _ in 0..20 {
            let q = ik_common::random_q(&model, &mut rng);
            let v = rand_vec6(&mut rng);
            let qd0: Vec<f64> = (0..model.nq).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let w: Vec<f64> = (0..model.nq).map(|_| rng.uniform(0.5, 3.0)).collect();
            for reference in [Reference::World, Reference::Local] {
                let j = jac(&model, &q, frame, reference);
                for (damping, weights) in [(0.0, None), (0.05, Some(w.as_slice()))] {
                    let a = diff_ik(&model, &mut data, &q, &v, frame, reference, damping, weights, None).unwrap();
                    let b = diff_ik(&model, &mut data, &q, &v, frame, reference, damping, weights, Some(&qd0)).unwrap();
                    // J (I - J+ J) qd0 = 0
                    assert!((&j * (&b - &a)).norm() < 1e-10);
                    assert!((&b - &a).norm() > 1e-3);
                    if damping == 0.0 {
                        assert!((&j * &a - DVec::from_column_slice(v.as_slice())).norm() < 1e-10);
                    }
                }
            }
        }
    }
}

#[test]
fn weighted_pseudo_inverse_is_the_weighted_minimum_norm_solution() {
    let model = ik_common::iiwa14();
    let frame = model.end_effector;
    let mut data = Data::new(&model);
    let mut rng = SplitMix64::new(2);
    for _ in 0..20 {
        let q = ik_common::random_q(&model, &mut rng);
        let v = rand_vec6(&mut rng);
        let w: Vec<f64> = (0..7).map(|_| rng.uniform(0.2, 5.0)).collect();
        let qd = diff_ik(&model, &mut data, &q, &v, frame, Reference::World, 0.0, Some(&w), None).unwrap();
        let ns = sing::null_space_of(&jac(&model, &q, frame, Reference::World), 1e-9).unwrap();
        assert_eq!(ns.ncols(), 1);
        // stationarity of qd^T W qd along the null space: qd^T W n = 0
        let wq = DVec::from_fn(7, |k, _| w[k] * qd[k]);
        assert!(wq.dot(&ns.column(0)).abs() < 1e-10 * (1.0 + wq.norm()));
    }
}

#[test]
fn secondary_tasks_improve_their_objective_without_moving_the_frame() {
    let model = ik_common::panda();
    let frame = model.end_effector;
    let mut data = Data::new(&model);
    let mut rng = SplitMix64::new(3);
    let q_ref = armkit::ik::mid_limits(&model);
    let dt = 1e-3;
    for _ in 0..20 {
        let q = ik_common::random_q(&model, &mut rng);
        let v = rand_vec6(&mut rng);
        let j = jac(&model, &q, frame, Reference::World);
        let base = diff_ik(&model, &mut data, &q, &v, frame, Reference::World, 0.0, None, None).unwrap();
        let step = |qd: &DVec| -> Vec<f64> { (0..7).map(|k| q[k] + dt * qd[k]).collect() };
        let posture = |x: &[f64]| x.iter().zip(&q_ref).map(|(a, b)| (a - b).powi(2)).sum::<f64>();
        let manip = |x: &[f64]| sing::manipulability_of(&jac(&model, x, frame, Reference::World)).unwrap();
        let tasks: [(DVec, f64); 3] = [
            (-posture_gradient(&q, &q_ref), -1.0),
            (-joint_limit_gradient(&model, &q) * 100.0, -1.0),
            (manipulability_gradient(&model, &mut data, &q, frame, None).unwrap() * 10.0, 1.0),
        ];
        for (i, (qd0, sign)) in tasks.iter().enumerate() {
            let qd =
                diff_ik(&model, &mut data, &q, &v, frame, Reference::World, 0.0, None, Some(qd0.as_slice())).unwrap();
            assert!((&j * (&qd - &base)).norm() < 1e-10);
            let (qa, qb) = (step(&base), step(&qd));
            let (fa, fb) = match i {
                0 => (posture(&qa), posture(&qb)),
                1 => (joint_limit_measure(&model, &qa), joint_limit_measure(&model, &qb)),
                _ => (manip(&qa), manip(&qb)),
            };
            // the objective moves in the wanted direction relative to the primary-only motion
            assert!(sign * (fb - fa) > 0.0, "task {i}: {fa} -> {fb}");
        }
    }
}

#[test]
fn manipulability_gradient_matches_the_planar_closed_form() {
    // planar 2R, rows (x, y): w = l1 l2 |sin q2|, dw/dq1 = 0, dw/dq2 = l1 l2 cos q2 sign(sin q2)
    let model = armkit::models::load("planar2r").unwrap();
    let frame = model.end_effector;
    let mut data = Data::new(&model);
    for &(q1, q2) in &[(0.3, 0.9), (-1.0, -2.0), (2.0, 0.4)] {
        let g = manipulability_gradient(&model, &mut data, &[q1, q2], frame, Some(&[0, 1])).unwrap();
        let j = task_jacobian(&model, &mut data, &[q1, q2], frame, Reference::World, Some(&[0, 1]));
        assert!((sing::manipulability_of(&j).unwrap() - 0.8 * f64::sin(q2).abs()).abs() < 1e-12);
        assert!(g[0].abs() < 1e-9);
        assert!((g[1] - 0.8 * q2.cos() * q2.sin().signum()).abs() < 1e-9);
    }
}

fn unit(v: &[f64]) -> DVec {
    let v = DVec::from_column_slice(v);
    let n = v.norm();
    v / n
}

/// `v` lies in the column space of the orthonormal `basis`.
fn in_span(basis: &DMat, v: &DVec) -> bool {
    (basis * (basis.transpose() * v) - v).norm() < 1e-6
}

#[test]
fn planar_outstretched_singularities() {
    // planar 2R at q = 0 (tool at (1.8, 0)), rows (x, y): J = [0 0; 1.8 0.8]
    let model = armkit::models::load("planar2r").unwrap();
    let mut data = Data::new(&model);
    let j = task_jacobian(&model, &mut data, &[0.0, 0.0], model.end_effector, Reference::World, Some(&[0, 1]));
    assert!(sing::is_singular_of(&j, 1e-9).unwrap());
    assert!(sing::manipulability_of(&j).unwrap() < 1e-12 && sing::condition_number_of(&j).unwrap() > 1e12);
    let d = sing::singular_directions_of(&j, 1e-9).unwrap();
    // the radial direction x is lost; the null motion is (0.8, -1.8)
    assert!(d.task.ncols() == 1 && in_span(&d.task, &unit(&[1.0, 0.0])));
    assert!(d.joint.ncols() == 1 && in_span(&d.joint, &unit(&[0.8, -1.8])));
    let fe = sing::force_ellipsoid_of(&j).unwrap();
    assert!(fe.lengths[1].is_infinite() || fe.lengths[1] > 1e9);
    // planar 3R (1.0, 0.8, 0.5) at q = 0, rows (x, y, wz): J = [0 0 0; 2.3 1.3 0.5; 1 1 1]
    let model = armkit::models::load("planar3r").unwrap();
    let j =
        task_jacobian(&model, &mut data_for(&model), &[0.0; 3], model.end_effector, Reference::World, Some(&[0, 1, 5]));
    let d = sing::singular_directions_of(&j, 1e-9).unwrap();
    assert!(d.task.ncols() == 1 && in_span(&d.task, &unit(&[1.0, 0.0, 0.0])));
    // (2.3, 1.3, 0.5) x (1, 1, 1)
    assert!(d.joint.ncols() == 1 && in_span(&d.joint, &unit(&[0.8, -1.8, 1.0])));
    let ve = sing::velocity_ellipsoid_of(&j).unwrap();
    let s = sing::singular_values_of(&j).unwrap();
    assert!((ve.lengths[0] - s[0]).abs() < 1e-9 && ve.lengths[2].abs() < 1e-7);
}

fn data_for(model: &Model) -> Data {
    Data::new(model)
}

#[test]
fn ur5_manipulability_matches_the_closed_form_determinant() {
    // |det J| = |a2 a3 s3 s5 (a2 c2 + a3 c23 + d5 s234)| for the UR geometry (standard DH)
    let (a2, a3, d5) = (-0.425, -0.39225, 0.09465);
    let mut rng = SplitMix64::new(9);
    for model in [ik_common::ur5(), armkit::models::load("ur5").unwrap()] {
        let frame = model.end_effector;
        for _ in 0..50 {
            let q = ik_common::random_q(&model, &mut rng);
            let expected = (a2
                * a3
                * q[2].sin()
                * q[4].sin()
                * (a2 * q[1].cos() + a3 * (q[1] + q[2]).cos() + d5 * (q[1] + q[2] + q[3]).sin()))
            .abs();
            let w = sing::manipulability_of(&jac(&model, &q, frame, Reference::World)).unwrap();
            assert!((w - expected).abs() < 1e-12, "{w} vs {expected}");
        }
    }
}

#[test]
fn ur5_singular_configurations_and_directions() {
    let model = ik_common::ur5();
    let frame = model.end_effector;
    let mut data = Data::new(&model);
    let (s3, s4) = (0.425, 0.425 + 0.39225);
    // elbow outstretched (q3 = 0): axes 2, 3, 4 through collinear points at 0, s3, s4 along the arm;
    // the null motion is (0, s4/s3 - 1, -s4/s3, 1, 0, 0)
    let q = [0.4, -0.9, 0.0, -1.1, 0.8, 0.3];
    assert!(sing::is_singular(&model, &mut data, &q, frame, 1e-9).unwrap());
    let d = sing::singular_directions(&model, &mut data, &q, frame, Reference::World, 1e-9).unwrap();
    assert!(d.joint.ncols() == 1 && in_span(&d.joint, &unit(&[0.0, s4 / s3 - 1.0, -s4 / s3, 1.0, 0.0, 0.0])));
    assert_eq!(d.task.ncols(), 1);
    let j = jac(&model, &q, frame, Reference::World);
    assert!((j.transpose() * d.task.column(0)).norm() < 1e-9);
    // wrist (q5 = 0): axis 6 aligns with axes 2, 3, 4; joints 1 and 5 take no part in the null motion
    let q = [0.4, -0.9, 1.2, -1.1, 0.0, 0.3];
    let d = sing::singular_directions(&model, &mut data, &q, frame, Reference::World, 1e-9).unwrap();
    assert_eq!(d.joint.ncols(), 1);
    let v = d.joint.column(0);
    let j = jac(&model, &q, frame, Reference::World);
    let parallel = (0..3).map(|r| j[(3 + r, 5)] * j[(3 + r, 1)]).sum::<f64>().signum();
    assert!(v[0].abs() < 1e-9 && v[4].abs() < 1e-9);
    assert!((v[1] + v[2] + v[3] + parallel * v[5]).abs() < 1e-9);
    // shoulder: a2 c2 + a3 c23 + d5 s234 = 0 with q3, q5 away from 0
    let (a2, a3, d5) = (-0.425, -0.39225, 0.09465);
    let (q2, q3) = (-1.4, -0.4);
    let s234 = -(a2 * f64::cos(q2) + a3 * f64::cos(q2 + q3)) / d5;
    let q4 = s234.asin() - q2 - q3;
    let q = [0.2, q2, q3, q4, 0.9, -0.5];
    assert!(sing::is_singular(&model, &mut data, &q, frame, 1e-9).unwrap());
    assert!(!sing::is_singular(&model, &mut data, &[0.2, q2, q3, q4 + 0.3, 0.9, -0.5], frame, 1e-3).unwrap());
    let s = sing::singular_values(&model, &mut data, &q, frame, Reference::World).unwrap();
    assert!(s[5] < 1e-9 && s[4] > 1e-3);
}

#[test]
fn panda_collinear_axes_singularity() {
    // q2 = 0 makes axes 1 and 3 collinear, q4 = 0 makes axis 5 collinear with them: null motions
    // e1 - e3 and e3 - e5, rank 5
    let model = ik_common::panda();
    let frame = model.end_effector;
    let mut data = Data::new(&model);
    let q = [0.0, 0.0, 0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2, 0.0];
    assert!(sing::is_singular(&model, &mut data, &q, frame, 1e-9).unwrap());
    let ns = sing::null_space(&model, &mut data, &q, frame, 1e-9).unwrap();
    assert_eq!(ns.ncols(), 2);
    assert!(in_span(&ns, &unit(&[1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0])));
    assert!(in_span(&ns, &unit(&[0.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0])));
    let d = sing::singular_directions(&model, &mut data, &q, frame, Reference::World, 1e-9).unwrap();
    assert_eq!(d.task.ncols(), 1);
    // a generic configuration is regular with a 1-D (redundancy) null space
    let q = [0.3, -0.5, 0.2, -1.8, 0.4, 1.6, 0.1];
    assert!(!sing::is_singular(&model, &mut data, &q, frame, 1e-3).unwrap());
    assert_eq!(sing::null_space(&model, &mut data, &q, frame, 1e-9).unwrap().ncols(), 1);
    let j = jac(&model, &q, frame, Reference::World);
    let fe = sing::force_ellipsoid_of(&j).unwrap();
    let ve = sing::velocity_ellipsoid_of(&j).unwrap();
    for i in 0..6 {
        assert!((fe.lengths[i] * ve.lengths[i] - 1.0).abs() < 1e-9);
        // J J^T u = sigma^2 u
        let u = ve.axes.column(i);
        assert!((&j * j.transpose() * u - u * ve.lengths[i].powi(2)).norm() < 1e-9);
    }
}

/// The displacement of the frame between `q` and `q + h dq`, divided by `h`, in `reference`.
fn fd_twist(model: &Model, q: &[f64], dq: &[f64], frame: usize, reference: Reference) -> Vec6 {
    let h = 1e-7;
    let mut data = Data::new(model);
    algo::forward_kinematics(model, &mut data, q);
    let x0 = algo::frame_placement(model, &data, frame);
    let q1: Vec<f64> = q.iter().zip(dq).map(|(a, b)| a + h * b).collect();
    algo::forward_kinematics(model, &mut data, &q1);
    let x1 = algo::frame_placement(model, &data, frame);
    let dp = (x1.trans - x0.trans) / h;
    let dw = log_so3(&(x1.rot * x0.rot.transpose())) / h;
    let (lin, ang) = match reference {
        Reference::World => (dp, dw),
        Reference::Local => (x0.rot.transpose() * dp, x0.rot.transpose() * dw),
        Reference::Spatial => (dp - dw.cross(&x0.trans), dw),
    };
    Vec6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
}

#[test]
fn virtual_work_matches_finite_differences_of_fk() {
    let mut rng = SplitMix64::new(4);
    for model in [ik_common::ur5(), ik_common::panda(), armkit::models::load("iiwa14").unwrap()] {
        let frame = model.end_effector;
        let mut data = Data::new(&model);
        for _ in 0..20 {
            let q = ik_common::random_q(&model, &mut rng);
            let dq: Vec<f64> = (0..model.nq).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let f =
                Force::new(Vec3::new(rng.uniform(-5.0, 5.0), 3.0, -1.0), Vec3::new(0.5, rng.uniform(-1.0, 1.0), 2.0));
            for reference in [Reference::World, Reference::Local, Reference::Spatial] {
                let tau = algo::joint_torques_from_wrench(&model, &mut data, &q, &f, frame, reference).unwrap();
                let work_joint: f64 = tau.iter().zip(&dq).map(|(t, d)| t * d).sum();
                let work_task = f.to_vec().dot(&fd_twist(&model, &q, &dq, frame, reference));
                assert!((work_joint - work_task).abs() < 1e-5 * (1.0 + work_joint.abs()), "{work_joint} {work_task}");
            }
        }
    }
}

#[test]
fn statics_at_a_singularity() {
    // UR5 elbow outstretched: the wrench along the lost task direction needs no torque, a null-space
    // joint motion does no work against any wrench, and rank J^T = 6 - (number of lost directions)
    let model = ik_common::ur5();
    let frame = model.end_effector;
    let mut data = Data::new(&model);
    let q = [0.4, -0.9, 0.0, -1.1, 0.8, 0.3];
    let d = sing::singular_directions(&model, &mut data, &q, frame, Reference::World, 1e-9).unwrap();
    let u = d.task.column(0);
    let f = Force::from_vec(&Vec6::from_fn(|i, _| u[i] * 10.0));
    let tau = algo::joint_torques_from_wrench(&model, &mut data, &q, &f, frame, Reference::World).unwrap();
    assert!(tau.iter().all(|t| t.abs() < 1e-8), "{tau:?}");
    let mut rng = SplitMix64::new(6);
    let n = d.joint.column(0);
    for _ in 0..10 {
        let f = Force::from_vec(&rand_vec6(&mut rng));
        let tau = algo::joint_torques_from_wrench(&model, &mut data, &q, &f, frame, Reference::World).unwrap();
        assert!(tau.iter().zip(n.iter()).map(|(t, v)| t * v).sum::<f64>().abs() < 1e-9);
    }
    let jt = jac(&model, &q, frame, Reference::World).transpose();
    let rank = sing::singular_values_of(&jt).unwrap().iter().filter(|&&s| s > 1e-9).count();
    assert_eq!(rank, 6 - d.task.ncols());
    // bad input
    assert!(algo::joint_torques_from_wrench(&model, &mut data, &q[..5], &f, frame, Reference::World).is_err());
    assert!(algo::joint_torques_from_wrench(&model, &mut data, &q, &f, 999, Reference::World).is_err());
}
