//! Analytical dynamics derivatives (issue 18) against fourth-order central differences of inverse and
//! forward dynamics, on seeded random trees (chains, branches, prismatic, fixed and mimic joints,
//! armature), the embedded robots and example-robot-data's Panda and UR5, with and without external
//! wrenches; the identities `d qdd/d tau = H^-1` and `d qdd/dx = -H^-1 d tau/dx`, and a pendulum's closed
//! form.

use armkit::algo::{self, ExternalWrench};
use armkit::math::{DMat, DVec, Real, Vec3};
use armkit::{Data, Model};
use rand::rngs::StdRng;
use rand::SeedableRng;

mod common;

use common::random_model::*;

/// Fourth-order central difference step (truncation `O(h^4)` ~ 1e-13, round-off `O(eps/h)` ~ 1e-12 of
/// the torque scale).
const H: Real = 1e-3;

/// `d f / dx` by the five-point stencil `(-f(x+2h) + 8 f(x+h) - 8 f(x-h) + f(x-2h)) / 12h`, column by
/// column, for `f: R^n -> R^n`.
fn fd_jacobian(x: &[Real], mut f: impl FnMut(&[Real]) -> Vec<Real>) -> DMat {
    let n = x.len();
    let mut out = DMat::zeros(n, n);
    let mut y = x.to_vec();
    for k in 0..n {
        let mut eval = |d: Real| {
            y[k] = x[k] + d;
            let r = f(&y);
            y[k] = x[k];
            r
        };
        let (p2, p1, m1, m2) = (eval(2.0 * H), eval(H), eval(-H), eval(-2.0 * H));
        for i in 0..n {
            out[(i, k)] = (-p2[i] + 8.0 * p1[i] - 8.0 * m1[i] + m2[i]) / (12.0 * H);
        }
    }
    out
}

/// A wrench on the model's end effector and one on a middle frame (world axes).
fn wrenches(model: &Model) -> Vec<ExternalWrench> {
    let mid = model.frames.iter().position(|f| f.joint == model.njoints() / 2).unwrap_or(0);
    vec![
        ExternalWrench::new(model.end_effector, Vec3::new(3.0, -2.0, 5.0), Vec3::new(0.4, 0.1, -0.3)),
        ExternalWrench::new(mid, Vec3::new(-1.0, 4.0, 2.0), Vec3::new(-0.2, 0.5, 0.1)),
    ]
}

fn rel_err(got: &DMat, want: &DMat) -> Real {
    max_abs(&(got - want)) / (1.0 + max_abs(want))
}

/// d tau/dq and d tau/dqd equal finite differences of inverse dynamics on every test model, with and
/// without external wrenches.
#[test]
fn inverse_dynamics_derivatives_match_finite_differences() {
    let mut rng = StdRng::seed_from_u64(18);
    for model in test_models() {
        let nq = model.nq;
        let mut data = Data::new(&model);
        for with_ext in [false, true] {
            let f_ext = if with_ext { wrenches(&model) } else { Vec::new() };
            for _ in 0..2 {
                let (q, qd, qdd) = (rand_q(&mut rng, nq, 1.5), rand_q(&mut rng, nq, 2.0), rand_q(&mut rng, nq, 3.0));
                let (dq, dqd) = algo::inverse_dynamics_derivatives(&model, &mut data, &q, &qd, &qdd, &f_ext);
                let (dq, dqd) = (dq.clone(), dqd.clone());
                let mut d2 = Data::new(&model);
                let fd_q = fd_jacobian(&q, |x| {
                    algo::inverse_dynamics(&model, &mut d2, x, &qd, &qdd, &f_ext).as_slice().to_vec()
                });
                let fd_qd = fd_jacobian(&qd, |x| {
                    algo::inverse_dynamics(&model, &mut d2, &q, x, &qdd, &f_ext).as_slice().to_vec()
                });
                let (eq, eqd) = (rel_err(&dq, &fd_q), rel_err(&dqd, &fd_qd));
                assert!(eq < 1e-9 && eqd < 1e-9, "{} ext={with_ext}: dq {eq:.1e} dqd {eqd:.1e}", model.name);
                // the torque itself is left in data.tau
                let tau = algo::inverse_dynamics(&model, &mut d2, &q, &qd, &qdd, &f_ext).clone();
                algo::inverse_dynamics_derivatives(&model, &mut data, &q, &qd, &qdd, &f_ext);
                assert!((&data.tau - &tau).amax() < 1e-12 * (1.0 + tau.amax()), "{}", model.name);
            }
        }
    }
}

/// d qdd/dq, d qdd/dqd equal finite differences of forward dynamics; d qdd/d tau = H^-1 (H times it is
/// the identity) and equals finite differences in tau.
#[test]
fn forward_dynamics_derivatives_match_finite_differences() {
    let mut rng = StdRng::seed_from_u64(180);
    for model in test_models() {
        let nq = model.nq;
        let mut data = Data::new(&model);
        let mut d2 = Data::new(&model);
        for with_ext in [false, true] {
            let f_ext = if with_ext { wrenches(&model) } else { Vec::new() };
            let (q, qd, tau) = (rand_q(&mut rng, nq, 1.5), rand_q(&mut rng, nq, 2.0), rand_q(&mut rng, nq, 5.0));
            let (a, b, c) = algo::forward_dynamics_derivatives(&model, &mut data, &q, &qd, &tau, &f_ext);
            let (a, b, c) = (a.clone(), b.clone(), c.clone());
            let fd = |which: usize, d2: &mut Data| {
                let x0 = [&q, &qd, &tau][which].clone();
                fd_jacobian(&x0, |x| {
                    let (qq, vv, tt) = match which {
                        0 => (x, &qd[..], &tau[..]),
                        1 => (&q[..], x, &tau[..]),
                        _ => (&q[..], &qd[..], x),
                    };
                    algo::forward_dynamics(&model, d2, qq, vv, tt, &f_ext).as_slice().to_vec()
                })
            };
            let (ea, eb, ec) =
                (rel_err(&a, &fd(0, &mut d2)), rel_err(&b, &fd(1, &mut d2)), rel_err(&c, &fd(2, &mut d2)));
            assert!(ea < 1e-8 && eb < 1e-8 && ec < 1e-8, "{} ext={with_ext}: {ea:.1e} {eb:.1e} {ec:.1e}", model.name);
            let h = algo::mass_matrix(&model, &mut d2, &q).clone();
            let eye = DMat::identity(nq, nq);
            assert!(max_abs(&(&h * &c - &eye)) < 1e-9, "{}: H H^-1 != I", model.name);
            // the accelerations are left in data.derivatives.qdd
            let qdd = algo::forward_dynamics(&model, &mut d2, &q, &qd, &tau, &f_ext).clone();
            assert!((&data.derivatives.qdd - &qdd).amax() < 1e-10 * (1.0 + qdd.amax()));
        }
    }
}

/// A point-mass pendulum about z with gravity along -y: `tau = m l^2 qdd + m g l cos q`, so
/// `d tau/dq = -m g l sin q`, `d tau/dqd = 0`, `d qdd/dq = g sin q / l`, `d qdd/d tau = 1/(m l^2)`.
#[test]
fn pendulum_closed_form() {
    use armkit::model::{InertialSpec, JointSpec, JointType, LinkSpec, ModelBuilder};
    use armkit::spatial::Se3;
    let (m, l, g) = (1.7, 0.6, 9.81);
    let mut b = ModelBuilder::new("pendulum");
    b.add_link(LinkSpec { name: "base".into(), ..Default::default() });
    let inertial = InertialSpec {
        mass: m,
        origin: Se3::from_translation(Vec3::new(l, 0.0, 0.0)),
        inertia: armkit::math::Mat3::zeros(),
    };
    b.add_link(LinkSpec { name: "bob".into(), inertial: Some(inertial), meshes: vec![] });
    let mut j = JointSpec::new("hinge", JointType::Revolute, "base", "bob", Se3::identity());
    j.axis = Vec3::z();
    b.add_joint(j);
    let mut model = b.build().unwrap();
    model.gravity = Vec3::new(0.0, -g, 0.0);
    let mut data = Data::new(&model);
    for &q in &[0.0, 0.4, 1.3, -2.2] {
        let (dq, dqd) = algo::inverse_dynamics_derivatives(&model, &mut data, &[q], &[0.8], &[0.3], &[]);
        assert!((dq[(0, 0)] + m * g * l * q.sin()).abs() < 1e-12, "q={q}: {}", dq[(0, 0)]);
        assert!(dqd[(0, 0)].abs() < 1e-12);
        let (a, b, c) = algo::forward_dynamics_derivatives(&model, &mut data, &[q], &[0.8], &[0.2], &[]);
        assert!((a[(0, 0)] - g * q.sin() / l).abs() < 1e-12);
        assert!(b[(0, 0)].abs() < 1e-12);
        assert!((c[(0, 0)] - 1.0 / (m * l * l)).abs() < 1e-12);
    }
}

/// A seeded random matrix with entries in `[-s, s)`.
fn rand_mat(rng: &mut StdRng, r: usize, c: usize, s: Real) -> DMat {
    use rand::Rng;
    DMat::from_fn(r, c, |_, _| rng.gen_range(-s..s))
}

/// The continuous Riccati solution satisfies its equation, is symmetric, and stabilises `A - B K`; the
/// scalar case matches its closed form `p = r (a + sqrt(a^2 + b^2 q / r)) / b^2`.
#[test]
fn care_residual_and_closed_form() {
    use armkit::optimize::{lqr_gain, solve_care};
    let (a, b, q, r) = (0.7, 1.3, 2.0, 0.5);
    let p = solve_care(
        &DMat::from_element(1, 1, a),
        &DMat::from_element(1, 1, b),
        &DMat::from_element(1, 1, q),
        &DMat::from_element(1, 1, r),
    )
    .unwrap();
    let want = r * (a + (a * a + b * b * q / r).sqrt()) / (b * b);
    assert!((p[(0, 0)] - want).abs() < 1e-12 * want, "{} vs {want}", p[(0, 0)]);
    let mut rng = StdRng::seed_from_u64(7);
    for n in [2, 6, 14] {
        let m = n / 2;
        let a = rand_mat(&mut rng, n, n, 1.0);
        let b = rand_mat(&mut rng, n, m, 1.0);
        let lq = rand_mat(&mut rng, n, n, 1.0);
        let q = &lq * lq.transpose() + DMat::identity(n, n) * 0.1;
        let r = DMat::identity(m, m) * 0.3;
        let (k, p) = lqr_gain(&a, &b, &q, &r).unwrap();
        let res = a.transpose() * &p + &p * &a - &p * &b * r.clone().try_inverse().unwrap() * b.transpose() * &p + &q;
        assert!(max_abs(&res) < 1e-10 * (1.0 + max_abs(&p)), "n={n}: residual {:.1e}", max_abs(&res));
        assert!(max_abs(&(&p - p.transpose())) == 0.0);
        let acl = &a - &b * &k;
        assert!(acl.complex_eigenvalues().iter().all(|z| z.re < 0.0), "n={n}: not stabilising");
    }
}

/// The discrete Riccati solution satisfies its equation and puts the poles of `A - B K` inside the unit
/// circle; the scalar case matches the positive root of `b^2 p^2 + (r (1 - a^2) - q b^2) p - q r = 0`.
#[test]
fn dare_residual_and_closed_form() {
    use armkit::optimize::{dlqr_gain, solve_dare};
    let (a, b, q, r) = (1.2, 0.8, 1.5, 0.4);
    let p = solve_dare(
        &DMat::from_element(1, 1, a),
        &DMat::from_element(1, 1, b),
        &DMat::from_element(1, 1, q),
        &DMat::from_element(1, 1, r),
    )
    .unwrap();
    let (qa, qb, qc) = (b * b, r * (1.0 - a * a) - q * b * b, -q * r);
    let want = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
    assert!((p[(0, 0)] - want).abs() < 1e-12 * want, "{} vs {want}", p[(0, 0)]);
    let mut rng = StdRng::seed_from_u64(8);
    for n in [2, 6, 14] {
        let m = n / 2;
        let a = rand_mat(&mut rng, n, n, 0.6) + DMat::identity(n, n);
        let b = rand_mat(&mut rng, n, m, 1.0);
        let q = DMat::identity(n, n);
        let r = DMat::identity(m, m) * 0.2;
        let (k, p) = dlqr_gain(&a, &b, &q, &r).unwrap();
        let s = &r + b.transpose() * &p * &b;
        let res =
            a.transpose() * &p * &a - a.transpose() * &p * &b * s.try_inverse().unwrap() * b.transpose() * &p * &a + &q
                - &p;
        assert!(max_abs(&res) < 1e-9 * (1.0 + max_abs(&p)), "n={n}: residual {:.1e}", max_abs(&res));
        let acl = &a - &b * &k;
        assert!(acl.complex_eigenvalues().iter().all(|z| z.norm() < 1.0), "n={n}: not stabilising");
    }
}

/// An unstabilisable pair is an error, not a panic or a wrong answer.
#[test]
fn riccati_without_a_solution_is_an_error() {
    use armkit::optimize::{solve_care, solve_dare};
    // x1' = x1 (unstable), not actuated
    let a = DMat::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
    let b = DMat::from_row_slice(2, 1, &[0.0, 1.0]);
    let (q, r) = (DMat::identity(2, 2), DMat::identity(1, 1));
    assert!(solve_care(&a, &b, &q, &r).is_err());
    let ad = DMat::from_row_slice(2, 2, &[1.5, 0.0, 0.0, 0.5]);
    assert!(solve_dare(&ad, &b, &q, &r).is_err());
    assert!(solve_care(&a, &b, &q, &DMat::from_element(1, 1, -1.0)).is_err());
}

/// The LQR about the Panda's equilibrium: `K` solves the Riccati equation of the exact linearisation,
/// `u(q_ref, 0) = g(q_ref)`, and its law is `u_eq - K (x - x_ref)` (checked at a perturbed state).
#[test]
fn lqr_controller_law() {
    use armkit::control::{ControlInput, Controller, Lqr, Sensors};
    use std::sync::Arc;
    let model = Arc::new(armkit::models::load("panda").unwrap());
    let nq = model.nq;
    let q_ref: Vec<Real> = (0..nq).map(|k| 0.2 - 0.1 * k as Real).collect();
    let qw = DMat::from_diagonal_element(2 * nq, 2 * nq, 10.0);
    let rw = DMat::from_diagonal_element(nq, nq, 0.1);
    let mut lqr = Lqr::new(model.clone(), q_ref.clone(), &qw, &rw, None).unwrap();
    assert!(lqr.closed_loop_poles().iter().all(|p| p.0 < 0.0));
    let mut data = Data::new(&model);
    let g = algo::gravity_torques(&model, &mut data, &q_ref).clone();
    let s = Sensors::default();
    let mut tau = vec![0.0; nq];
    lqr.compute(&ControlInput { t: 0.0, q: &q_ref, qd: &vec![0.0; nq], sensors: &s }, &mut tau).unwrap();
    assert!((DVec::from_column_slice(&tau) - &g).amax() < 1e-12);
    let q: Vec<Real> = q_ref.iter().map(|x| x + 0.01).collect();
    let qd = vec![0.02; nq];
    lqr.compute(&ControlInput { t: 0.0, q: &q, qd: &qd, sensors: &s }, &mut tau).unwrap();
    let mut x = DVec::zeros(2 * nq);
    for k in 0..nq {
        x[k] = 0.01;
        x[nq + k] = 0.02;
    }
    let want = &g - lqr.gain() * x;
    assert!((DVec::from_column_slice(&tau) - want).amax() < 1e-10);
    let discrete = Lqr::new(model, q_ref, &qw, &rw, Some(0.001)).unwrap();
    assert!(discrete.closed_loop_poles().iter().all(|p| (p.0 * p.0 + p.1 * p.1).sqrt() < 1.0));
}
