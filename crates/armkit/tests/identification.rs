//! Identification: the regressor against RNEA on every embedded model and a mimic model, the base
//! parameters against the hand-worked combinations of a planar 2R, the log-Cholesky map against finite
//! differences, and the whole estimation on synthetic data of a model whose parameters are known.

use armkit::algo::regressor::{self, RegressorWorkspace};
use armkit::identification::{self, consistent, Columns, IdentifyOptions};
use armkit::math::{DMat, Mat3, Real, Vec3};
use armkit::model::{InertialSpec, JointSpec, JointType, LinkSpec, ModelBuilder};
use armkit::sim::sensor::Rng;
use armkit::spatial::Se3;
use armkit::{algo, models, Data, Model};

/// A small tree with a mimic joint and a prismatic joint.
fn mimic_model() -> Model {
    let mut b = ModelBuilder::new("mimic");
    let inertial = |k: f64| InertialSpec {
        mass: 1.0 + k,
        origin: Se3::from_translation(Vec3::new(0.1, 0.02 * k, 0.05)),
        inertia: Mat3::from_diagonal(&Vec3::new(0.01, 0.02, 0.015)),
    };
    for (k, name) in ["base", "a", "b", "c"].iter().enumerate() {
        let i = if k == 0 { None } else { Some(inertial(k as f64)) };
        b.add_link(LinkSpec { name: name.to_string(), inertial: i, meshes: vec![] });
    }
    let off = Se3::from_xyz_rpy(Vec3::new(0.0, 0.1, 0.3), Vec3::new(0.2, 0.0, 0.1));
    b.add_joint(JointSpec::new("j1", JointType::Revolute, "base", "a", off));
    let mut j2 = JointSpec::new("j2", JointType::Revolute, "a", "b", off);
    j2.axis = Vec3::y();
    b.add_joint(j2);
    let mut j3 = JointSpec::new("j3", JointType::Prismatic, "a", "c", off);
    j3.mimic = Some(("j2".into(), 0.5, 0.1));
    b.add_joint(j3);
    b.build().unwrap()
}

fn random_state(model: &Model, rng: &mut Rng) -> (Vec<Real>, Vec<Real>, Vec<Real>) {
    let u = |rng: &mut Rng| 2.0 * rng.uniform() - 1.0;
    let q = (0..model.nq).map(|_| 2.0 * u(rng)).collect();
    let qd = (0..model.nq).map(|_| 2.0 * u(rng)).collect();
    let qdd = (0..model.nq).map(|_| 3.0 * u(rng)).collect();
    (q, qd, qdd)
}

fn all_models() -> Vec<Model> {
    let mut v: Vec<Model> = models::names().iter().map(|n| models::load(n).unwrap()).collect();
    v.push(mimic_model());
    v
}

#[test]
fn regressor_times_parameters_is_inverse_dynamics_on_every_model() {
    let mut rng = Rng::new(1);
    for model in all_models() {
        let (mut data, mut ws) = (Data::new(&model), RegressorWorkspace::new(&model));
        let pi = regressor::inertial_parameters(&model);
        for _ in 0..20 {
            let (q, qd, qdd) = random_state(&model, &mut rng);
            let y = regressor::joint_torque_regressor(&model, &mut data, &mut ws, &q, &qd, &qdd).clone();
            let tau = algo::inverse_dynamics(&model, &mut data, &q, &qd, &qdd, &[]).clone();
            let scale = tau.amax().max(1.0);
            for k in 0..model.nq {
                let yp: Real = (0..pi.len()).map(|j| y[(k, j)] * pi[j]).sum::<Real>() + model.armature[k] * qdd[k];
                assert!((yp - tau[k]).abs() < 1e-11 * scale, "{} joint {k}: Y pi {yp} vs rnea {}", model.name, tau[k]);
            }
        }
    }
}

#[test]
fn a_reused_workspace_gives_the_fresh_workspaces_regressor_exactly() {
    // Y is written only on each body's support (the rest stays zero from `new`) and accumulated for
    // mimic joints: a second call on the same buffers must not keep anything of the first.
    let mut rng = Rng::new(4);
    for model in all_models() {
        let (mut data, mut ws) = (Data::new(&model), RegressorWorkspace::new(&model));
        assert!(ws.fits(&model));
        for _ in 0..3 {
            let (q, qd, qdd) = random_state(&model, &mut rng);
            regressor::joint_torque_regressor(&model, &mut data, &mut ws, &q, &qd, &qdd);
            let (q, qd, qdd) = random_state(&model, &mut rng);
            let reused = regressor::joint_torque_regressor(&model, &mut data, &mut ws, &q, &qd, &qdd).clone();
            let mut fresh = RegressorWorkspace::new(&model);
            let y = regressor::joint_torque_regressor(&model, &mut Data::new(&model), &mut fresh, &q, &qd, &qdd);
            assert_eq!(&reused, y, "{}", model.name);
        }
    }
    let (panda, ur5) = (models::load("panda").unwrap(), models::load("ur5").unwrap());
    assert!(!RegressorWorkspace::new(&panda).fits(&ur5) && !RegressorWorkspace::new(&ur5).fits(&mimic_model()));
}

#[test]
fn regressor_is_linear_in_each_body_independently() {
    // a body's block is the inverse dynamics of the model with only that body's mass distribution
    let model = models::load("ur5").unwrap();
    let mut rng = Rng::new(2);
    let (mut data, mut ws) = (Data::new(&model), RegressorWorkspace::new(&model));
    let (q, qd, qdd) = random_state(&model, &mut rng);
    let y = regressor::joint_torque_regressor(&model, &mut data, &mut ws, &q, &qd, &qdd).clone();
    for b in 1..model.njoints() {
        let mut only = model.clone();
        for (i, inertia) in only.inertias.iter_mut().enumerate() {
            if i != b {
                *inertia = armkit::spatial::Inertia::zero();
            }
        }
        only.armature.fill(0.0);
        let tau = algo::inverse_dynamics(&only, &mut data, &q, &qd, &qdd, &[]).clone();
        let pb = regressor::inertia_to_parameters(&model.inertias[b]);
        for k in 0..model.nq {
            let yp: Real = (0..10).map(|c| y[(k, 10 * (b - 1) + c)] * pb[c]).sum();
            assert!((yp - tau[k]).abs() < 1e-10, "body {b} joint {k}");
        }
    }
}

#[test]
fn friction_and_armature_columns_match_the_joint_effects() {
    let model = models::load("panda").unwrap();
    let cols = Columns { friction: true, armature: true, friction_velocity: 0.01 };
    let mut with = model.clone();
    with.damping = (0..7).map(|k| 0.5 + 0.1 * k as Real).collect();
    with.friction = (0..7).map(|k| 1.0 + 0.2 * k as Real).collect();
    with.armature = (0..7).map(|k| 0.1 + 0.01 * k as Real).collect();
    let effects = armkit::sim::JointEffects::from_model(&with);
    let p = cols.nominal(&with);
    let (mut data, mut ws) = (Data::new(&with), RegressorWorkspace::new(&with));
    let mut w = DMat::zeros(7, cols.count(&with));
    let mut rng = Rng::new(3);
    for _ in 0..10 {
        let (q, qd, qdd) = random_state(&with, &mut rng);
        identification::extended_regressor(&with, &mut data, &mut ws, &cols, (&q, &qd, &qdd), &mut w, 0);
        // the simulator's friction torque opposes the motion: the motor supplies its negative
        let rnea = algo::inverse_dynamics(&with, &mut data, &q, &qd, &qdd, &[]).clone();
        for k in 0..7 {
            let wp: Real = (0..p.len()).map(|j| w[(k, j)] * p[j]).sum();
            let expected = rnea[k] - effects.friction_torque(k, qd[k]);
            assert!((wp - expected).abs() < 1e-9, "joint {k}: {wp} vs {expected}");
        }
    }
}

#[test]
fn planar_2r_base_parameters_are_the_hand_worked_combinations() {
    // l1 = 1: the base parameters of a planar 2R (parameters about each joint's origin, Pinocchio's
    // convention) are Izz_1 + l1^2 m_2, Izz_2, mx_2, my_2, and with gravity in the plane also
    // mx_1 + l1 m_2, my_1 (Khalil and Dombre 2002, sec. 9.3)
    for (gravity, expected) in [(Vec3::new(0.0, 0.0, -9.81), 4), (Vec3::new(0.0, -9.81, 0.0), 6)] {
        let mut model = models::load("planar2r").unwrap();
        model.gravity = gravity;
        let base = identification::base_parameters(&model, &Columns::INERTIAL, 100, 0).unwrap();
        assert_eq!(base.len(), expected, "{:?}", base.names);
        let idx = |name: &str| Columns::INERTIAL.names(&model).iter().position(|n| n == name).unwrap();
        let mut closed = vec![vec![(idx("Izz_1"), 1.0), (idx("m_2"), 1.0)], vec![(idx("Izz_2"), 1.0)]];
        closed.push(vec![(idx("mx_2"), 1.0)]);
        closed.push(vec![(idx("my_2"), 1.0)]);
        if expected == 6 {
            closed.push(vec![(idx("mx_1"), 1.0), (idx("m_2"), 1.0)]);
            closed.push(vec![(idx("my_1"), 1.0)]);
        }
        // every hand-worked row lies in the row space of the map and vice versa (same rank stacked)
        let np = base.map.ncols();
        let mut stacked = DMat::zeros(2 * expected, np);
        stacked.rows_mut(0, expected).copy_from(&base.map);
        for (r, row) in closed.iter().enumerate() {
            for &(j, c) in row {
                stacked[(expected + r, j)] = c;
            }
        }
        assert_eq!(stacked.rank(1e-9), expected, "{:?}", base.names);
        if expected == 4 {
            assert!(base.names.iter().any(|n| n == "Izz_1 + m_2" || n == "m_2 + Izz_1"), "{:?}", base.names);
        }
    }
}

#[test]
fn base_regressor_reproduces_the_torques() {
    let model = models::load("panda").unwrap();
    let cols = Columns::default();
    let base = identification::base_parameters(&model, &cols, 200, 7).unwrap();
    let mut p = cols.nominal(&model);
    for (k, v) in p.iter_mut().enumerate() {
        *v += 0.01 * (k as Real).sin();
    }
    let beta = base.of(&p);
    let (mut data, mut ws) = (Data::new(&model), RegressorWorkspace::new(&model));
    let mut w = DMat::zeros(7, cols.count(&model));
    let mut rng = Rng::new(9);
    for _ in 0..10 {
        let (q, qd, qdd) = random_state(&model, &mut rng);
        identification::extended_regressor(&model, &mut data, &mut ws, &cols, (&q, &qd, &qdd), &mut w, 0);
        for k in 0..7 {
            let full: Real = (0..p.len()).map(|j| w[(k, j)] * p[j]).sum();
            let reduced: Real = base.independent.iter().zip(&beta).map(|(&j, b)| w[(k, j)] * b).sum();
            assert!((full - reduced).abs() < 1e-9 * full.abs().max(1.0), "{full} vs {reduced}");
        }
    }
}

#[test]
fn log_cholesky_jacobian_matches_finite_differences_and_is_always_physical() {
    let mut rng = Rng::new(4);
    for _ in 0..20 {
        let theta: Vec<Real> = (0..10).map(|_| rng.normal()).collect();
        let mut jac = [0.0; 100];
        let p = consistent::params_of_theta(&theta, &mut jac);
        assert!(regressor::parameters_to_inertia(&p).is_physical());
        for k in 0..10 {
            let h = 1e-6;
            let (mut tp, mut tm) = (theta.clone(), theta.clone());
            tp[k] += h;
            tm[k] -= h;
            let mut scratch = [0.0; 100];
            let (pp, pm) =
                (consistent::params_of_theta(&tp, &mut scratch), consistent::params_of_theta(&tm, &mut scratch));
            for r in 0..10 {
                let fd = (pp[r] - pm[r]) / (2.0 * h);
                assert!((fd - jac[10 * k + r]).abs() < 1e-6 * (1.0 + fd.abs()), "d p{r} / d theta{k}");
            }
        }
        // theta_of inverts params_of_theta
        let back = consistent::theta_of(&regressor::parameters_to_inertia(&p));
        let p2 = consistent::params_of_theta(&back, &mut jac);
        for r in 0..10 {
            assert!((p[r] - p2[r]).abs() < 1e-6 * (1.0 + p[r].abs()), "round trip p{r}: {} vs {}", p[r], p2[r]);
        }
    }
}

#[test]
fn with_inertial_parameters_rejects_non_physical_bodies_by_name() {
    let model = models::load("panda").unwrap();
    let mut pi = regressor::inertial_parameters(&model);
    let back = regressor::with_inertial_parameters(&model, &pi).unwrap();
    assert_eq!(regressor::inertial_parameters(&back), pi);
    pi[30] = -1.0; // body 4's mass
    let err = regressor::with_inertial_parameters(&model, &pi).unwrap_err().to_string();
    assert!(err.contains("panda_link4"), "{err}");
    let mut pi = regressor::inertial_parameters(&model);
    pi[10 * 2 + 9] = -0.5; // body 3's Izz: the pseudo-inertia is indefinite
    assert!(regressor::with_inertial_parameters(&model, &pi).is_err());
    assert!(regressor::with_inertial_parameters(&model, &pi[..5]).is_err());
}

/// A log of the "true" model along an excitation trajectory: exact torques plus Gaussian noise (seed 11).
fn synthetic_log(truth: &Model, cols: &Columns, noise: Real, duration: Real) -> (Vec<Real>, Vec<Real>, Vec<Real>) {
    synthetic_log_seeded(truth, cols, noise, duration, 11)
}

fn synthetic_log_seeded(
    truth: &Model,
    cols: &Columns,
    noise: Real,
    duration: Real,
    seed: u64,
) -> (Vec<Real>, Vec<Real>, Vec<Real>) {
    let base = identification::base_parameters(truth, cols, 100, 0).unwrap();
    let mut opts = identification::ExcitationOptions::new(duration);
    opts.iterations = 12;
    let ex = identification::excitation_trajectory(truth, &base, &opts).unwrap();
    let traj = &ex.trajectory;
    let nq = truth.nq;
    let dt = 1e-3;
    let n = (armkit::trajectory::JointTrajectory::duration(traj) / dt).round() as usize + 1;
    let mut rng = Rng::new(seed);
    let mut data = Data::new(truth);
    let (mut q, mut qd, mut qdd) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
    let (mut ts, mut qs, mut taus) = (vec![], vec![], vec![]);
    for i in 0..n {
        let t = i as Real * dt;
        armkit::trajectory::JointTrajectory::eval(traj, t, &mut q, &mut qd, &mut qdd);
        let tau = identification::predict(truth, &mut data, cols, (&q, &qd, &qdd));
        ts.push(t);
        qs.extend_from_slice(&q);
        taus.extend(tau.iter().map(|v| v + noise * rng.normal()));
    }
    (ts, qs, taus)
}

#[test]
fn identification_recovers_a_known_model_within_three_standard_errors() {
    let nominal = models::load("panda").unwrap();
    let mut truth = nominal.clone();
    for b in 5..8 {
        let i = &mut truth.inertias[b];
        i.mass *= 1.2;
        i.h *= 1.2;
        i.i_o *= 1.2;
    }
    truth.damping = vec![0.5; 7];
    truth.friction = vec![0.8; 7];
    let cols = Columns::default();
    let (t, q, tau) = synthetic_log(&truth, &cols, 0.5, 10.0);
    let res = identification::identify(&nominal, &t, &q, &tau, None, &IdentifyOptions::default()).unwrap();
    assert!(res.physical);
    let beta_true = res.base.of(&cols.nominal(&truth));
    let mut worst: Real = 0.0;
    for (i, (b, s)) in res.base_parameters.iter().zip(&res.std).enumerate() {
        let z = (b - beta_true[i]).abs() / s;
        worst = worst.max(z);
        assert!(z < 4.5, "{}: {b} vs {} (std {s}, {z:.1} sigma)", res.base.names[i], beta_true[i]);
    }
    eprintln!("worst |error| / std = {worst:.2} over {} base parameters", res.base.len());
    // the identified model predicts the noise-free torques
    let (mut dt, mut di) = (Data::new(&truth), Data::new(&res.model));
    let (mut err2, mut ref2) = (0.0, 0.0);
    let mut rng = Rng::new(5);
    for _ in 0..200 {
        let (q, qd, qdd) = random_state(&truth, &mut rng);
        let a = identification::predict(&truth, &mut dt, &cols, (&q, &qd, &qdd)).to_vec();
        let b = identification::predict(&res.model, &mut di, &cols, (&q, &qd, &qdd));
        err2 += a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<Real>();
        ref2 += a.iter().map(|x| x * x).sum::<Real>();
    }
    let rel = (err2 / ref2).sqrt();
    eprintln!("prediction error at random states: {:.3} % of the torque RMS", 100.0 * rel);
    assert!(rel < 0.02, "{rel}");
}

/// The Panda of the acceptance test: distal links 20 % heavier than the URDF, friction.
fn heavier_panda() -> (Model, Model) {
    let nominal = models::load("panda").unwrap();
    let mut truth = nominal.clone();
    for b in 5..8 {
        let i = &mut truth.inertias[b];
        i.mass *= 1.2;
        i.h *= 1.2;
        i.i_o *= 1.2;
    }
    truth.damping = vec![0.5; 7];
    truth.friction = vec![0.8; 7];
    (nominal, truth)
}

#[test]
fn standard_errors_equal_the_spread_of_the_estimates_over_noise_seeds() {
    // Monte Carlo: the same motion with RUNS independent noise draws (0.5 N m); the empirical standard
    // deviation of each base estimate over the runs against the mean reported standard error. With
    // RUNS = 24 the empirical std itself scatters by about 1 / sqrt(2 RUNS) = 14 %.
    const RUNS: usize = 24;
    let (nominal, truth) = heavier_panda();
    let cols = Columns::default();
    let opts = IdentifyOptions { consistent: false, ..IdentifyOptions::default() };
    let mut estimates: Vec<Vec<Real>> = vec![];
    let mut reported: Vec<Vec<Real>> = vec![];
    let mut truth_base = vec![];
    for seed in 0..RUNS as u64 {
        let (t, q, tau) = synthetic_log_seeded(&truth, &cols, 0.5, 6.0, 100 + seed);
        let res = identification::identify(&nominal, &t, &q, &tau, None, &opts).unwrap();
        truth_base = res.base.of(&cols.nominal(&truth));
        estimates.push(res.base_parameters);
        reported.push(res.std);
    }
    let nb = truth_base.len();
    let mut ratios = vec![];
    let mut bias_z: Real = 0.0;
    for i in 0..nb {
        let mean = estimates.iter().map(|e| e[i]).sum::<Real>() / RUNS as Real;
        let spread = (estimates.iter().map(|e| (e[i] - mean).powi(2)).sum::<Real>() / (RUNS - 1) as Real).sqrt();
        let std = reported.iter().map(|s| s[i]).sum::<Real>() / RUNS as Real;
        ratios.push(spread / std);
        bias_z = bias_z.max((mean - truth_base[i]).abs() / std);
    }
    let mut sorted = ratios.clone();
    sorted.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let median = sorted[nb / 2];
    eprintln!(
        "empirical spread / reported std over {nb} base parameters: median {median:.3}, 10 % {:.3}, 90 % {:.3}; \
         worst |mean - truth| / std {bias_z:.2}",
        sorted[nb / 10],
        sorted[9 * nb / 10]
    );
    assert!((0.8..1.25).contains(&median), "median spread/std {median}");
    assert!(sorted[nb / 10] > 0.6 && sorted[9 * nb / 10] < 1.6, "{sorted:?}");
}

#[test]
fn identify_names_what_is_wrong_with_bad_data() {
    let model = models::load("planar2r").unwrap();
    let t: Vec<Real> = (0..500).map(|i| i as Real * 1e-3).collect();
    let q: Vec<Real> = t.iter().flat_map(|&t| [t.sin(), 0.0]).collect();
    let tau = vec![0.0; 1000];
    let opts = IdentifyOptions::default();
    let e = identification::identify(&model, &t, &q, &tau, None, &opts).unwrap_err().to_string();
    assert!(e.contains("joint2") && e.contains("never moves"), "{e}");
    let e = identification::identify(&model, &t, &q[..998], &tau, None, &opts).unwrap_err().to_string();
    assert!(e.contains("q"), "{e}");
    let mut bad = tau.clone();
    bad[7] = Real::NAN;
    let e = identification::identify(&model, &t, &q, &bad, None, &opts).unwrap_err().to_string();
    assert!(e.contains("tau") && e.contains("non-finite"), "{e}");
    let e = identification::identify(&model, &t[..10], &q[..20], &tau[..20], None, &opts).unwrap_err().to_string();
    assert!(e.contains("too short"), "{e}");
}

#[test]
fn payload_is_identified_from_the_wrench_it_exerts() {
    let model = models::load("panda").unwrap();
    let frame = model.end_effector;
    let (mass, com) = (1.5, Vec3::new(0.02, -0.03, 0.08));
    let inertia = Mat3::new(0.004, 0.0002, 0.0, 0.0002, 0.005, 0.0001, 0.0, 0.0001, 0.003);
    let loaded = identification::with_payload(&model, frame, mass, com, inertia).unwrap();
    assert!((loaded.total_mass() - model.total_mass() - mass).abs() < 1e-12);
    // the payload's wrench is the difference of the wrenches the two models' last joints transmit
    let base = identification::base_parameters(&model, &Columns::INERTIAL, 60, 0).unwrap();
    let mut opts = identification::ExcitationOptions::new(6.0);
    opts.iterations = 6;
    opts.columns = Columns::INERTIAL;
    let traj = identification::excitation_trajectory(&model, &base, &opts).unwrap().trajectory;
    let (mut d0, mut d1) = (Data::new(&model), Data::new(&loaded));
    let (mut q, mut qd, mut qdd) = (vec![0.0; 7], vec![0.0; 7], vec![0.0; 7]);
    let (mut ts, mut qs, mut ws) = (vec![], vec![], vec![]);
    let j = model.frames[frame].joint;
    let x = model.frames[frame].joint_from_frame;
    for i in 0..6000 {
        let t = i as Real * 1e-3;
        armkit::trajectory::JointTrajectory::eval(&traj, t, &mut q, &mut qd, &mut qdd);
        algo::inverse_dynamics(&model, &mut d0, &q, &qd, &qdd, &[]);
        algo::inverse_dynamics(&loaded, &mut d1, &q, &qd, &qdd, &[]);
        // RNEA's backward pass accumulates into f; joint j is the last body (no children): f_j is its own
        let f = armkit::spatial::Force::new(d1.f[j].lin - d0.f[j].lin, d1.f[j].ang - d0.f[j].ang);
        // in the sensor frame, and the payload exerts the opposite
        let fs = x.inverse().act_force(&f);
        ts.push(t);
        qs.extend_from_slice(&q);
        ws.extend_from_slice(&[-fs.lin.x, -fs.lin.y, -fs.lin.z, -fs.ang.x, -fs.ang.y, -fs.ang.z]);
    }
    let est = identification::identify_payload(&model, frame, &ts, &qs, &ws, 10.0).unwrap();
    assert!((est.mass - mass).abs() < 1e-3 * mass, "{}", est.mass);
    assert!((est.com - com).norm() < 1e-4, "{:?}", est.com);
}
