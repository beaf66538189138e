//! Dynamics: closed forms (planar 2R), identities between the algorithms (H from RNEA columns, ABA
//! inverts RNEA, Hdot - 2C skew, energy balance, external wrenches as -J^T F, mimic = G^T (.) G) and
//! finite differences, on seeded random trees and the embedded robots.

use armkit::algo::{self, ExternalWrench, Reference, TaskSelection};
use armkit::math::{DMat, DVec, Mat3, Real, Vec3};
use armkit::model::{InertialSpec, JointSpec, JointType, LinkSpec, ModelBuilder};
use armkit::spatial::Se3;
use armkit::{Data, Model};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

mod common;

use common::random_model::*;

/// The planar 2R arm of models/planar2r.urdf (thin rods), built with the builder.
fn planar2r() -> Model {
    let mut b = ModelBuilder::new("planar2r");
    let rod = |m: Real, l: Real| InertialSpec {
        mass: m,
        origin: Se3::from_translation(Vec3::new(l / 2.0, 0.0, 0.0)),
        inertia: Mat3::from_diagonal(&Vec3::new(1e-6, 1e-6, m * l * l / 12.0)),
    };
    b.add_link(LinkSpec { name: "base_link".into(), ..Default::default() });
    b.add_link(LinkSpec { name: "link1".into(), inertial: Some(rod(1.0, 1.0)), meshes: vec![] });
    b.add_link(LinkSpec { name: "link2".into(), inertial: Some(rod(0.7, 0.8)), meshes: vec![] });
    b.add_link(LinkSpec { name: "tool".into(), ..Default::default() });
    b.add_joint(JointSpec::new("joint1", JointType::Revolute, "base_link", "link1", Se3::identity()));
    b.add_joint(JointSpec::new(
        "joint2",
        JointType::Revolute,
        "link1",
        "link2",
        Se3::from_translation(Vec3::new(1.0, 0.0, 0.0)),
    ));
    b.add_joint(JointSpec::new(
        "tool_joint",
        JointType::Fixed,
        "link2",
        "tool",
        Se3::from_translation(Vec3::new(0.8, 0.0, 0.0)),
    ));
    b.build().unwrap()
}

#[test]
fn planar2r_closed_form() {
    let mut model = planar2r();
    let g0 = 9.81;
    // gravity in the plane of motion (-y), so that g(q) is not zero
    model.gravity = Vec3::new(0.0, -g0, 0.0);
    let mut data = Data::new(&model);
    let (m1, m2, l1, lc1, lc2) = (1.0, 0.7, 1.0, 0.5, 0.4);
    let (i1, i2) = (m1 * 1.0 / 12.0, m2 * 0.64 / 12.0);
    let mut rng = StdRng::seed_from_u64(7);
    for _ in 0..20 {
        let q = rand_q(&mut rng, 2, 3.0);
        let qd = rand_q(&mut rng, 2, 2.0);
        let qdd = rand_q(&mut rng, 2, 2.0);
        let (c1, c2, c12) = (q[0].cos(), q[1].cos(), (q[0] + q[1]).cos());
        let s2 = q[1].sin();
        // H, the Christoffel C and g of the two-link arm (Spong, Hutchinson & Vidyasagar, ch. 7.3)
        let h11 = m1 * lc1 * lc1 + i1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i2;
        let h12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
        let h22 = m2 * lc2 * lc2 + i2;
        let h = -m2 * l1 * lc2 * s2;
        let c = DMat::from_row_slice(2, 2, &[h * qd[1], h * (qd[0] + qd[1]), -h * qd[0], 0.0]);
        let g = DVec::from_vec(vec![(m1 * lc1 + m2 * l1) * g0 * c1 + m2 * lc2 * g0 * c12, m2 * lc2 * g0 * c12]);
        let hm = DMat::from_row_slice(2, 2, &[h11, h12, h12, h22]);

        assert!(max_abs(&(algo::mass_matrix(&model, &mut data, &q) - &hm)) < 1e-12);
        assert!(max_abs(&(algo::coriolis_matrix(&model, &mut data, &q, &qd) - &c)) < 1e-12);
        assert!((algo::gravity_torques(&model, &mut data, &q) - &g).abs().max() < 1e-12);
        let qd_v = DVec::from_column_slice(&qd);
        let qdd_v = DVec::from_column_slice(&qdd);
        let tau = &hm * &qdd_v + &c * &qd_v + &g;
        assert!((algo::inverse_dynamics(&model, &mut data, &q, &qd, &qdd, &[]) - &tau).abs().max() < 1e-12);
        assert!((algo::forward_dynamics(&model, &mut data, &q, &qd, tau.as_slice(), &[]) - &qdd_v).abs().max() < 1e-10);
        // T = 1/2 qd^T H qd, V = g0 (m1 lc1 s1 + m2 (l1 s1 + lc2 s12)) for gravity along -y
        let t = 0.5 * qd_v.dot(&(&hm * &qd_v));
        assert!((algo::kinetic_energy(&model, &mut data, &q, &qd) - t).abs() < 1e-12);
        let (s1, s12) = (q[0].sin(), (q[0] + q[1]).sin());
        let v = g0 * (m1 * lc1 * s1 + m2 * (l1 * s1 + lc2 * s12));
        assert!((algo::potential_energy(&model, &mut data, &q) - v).abs() < 1e-12);
        let (com, mass) = algo::center_of_mass(&model, &mut data, &q);
        let com_x = (m1 * lc1 * c1 + m2 * (l1 * c1 + lc2 * c12)) / (m1 + m2);
        assert!((mass - 1.7).abs() < 1e-12 && (com.x - com_x).abs() < 1e-12 && com.z.abs() < 1e-12);
    }
}

/// `H e_k = RNEA(q, 0, e_k) - RNEA(q, 0, 0)`, with the armature on the diagonal.
#[test]
fn mass_matrix_columns_are_rnea() {
    let mut rng = StdRng::seed_from_u64(11);
    for model in test_models() {
        let mut data = Data::new(&model);
        let nq = model.nq;
        let zero = vec![0.0; nq];
        for _ in 0..5 {
            let q = rand_q(&mut rng, nq, 3.0);
            let h = algo::mass_matrix(&model, &mut data, &q).clone();
            assert!(max_abs(&(&h - h.transpose())) < 1e-14 * (1.0 + max_abs(&h)), "{}: H symmetric", model.name);
            let g = algo::inverse_dynamics(&model, &mut data, &q, &zero, &zero, &[]).clone();
            for k in 0..nq {
                let mut e = zero.clone();
                e[k] = 1.0;
                let col = algo::inverse_dynamics(&model, &mut data, &q, &zero, &e, &[]) - &g;
                assert!((col - h.column(k)).abs().max() < 1e-11, "{}: column {k}", model.name);
            }
            // positive definite (every random tree has mass on each body)
            assert!(h.clone().cholesky().is_some(), "{}: H positive definite", model.name);
        }
    }
}

/// `RNEA(q, qd, 0) = C qd + g = nonlinear_effects`, `RNEA(q, 0, 0) = gravity_torques`, and
/// `RNEA = H qdd + C qd + g`.
#[test]
fn rnea_splits_into_h_c_g() {
    let mut rng = StdRng::seed_from_u64(12);
    for model in test_models() {
        let mut data = Data::new(&model);
        let nq = model.nq;
        let zero = vec![0.0; nq];
        for _ in 0..5 {
            let q = rand_q(&mut rng, nq, 3.0);
            let qd = rand_q(&mut rng, nq, 2.0);
            let qdd = rand_q(&mut rng, nq, 2.0);
            let g = algo::gravity_torques(&model, &mut data, &q).clone();
            let g_rnea = algo::rnea(&model, &mut data, &q, &zero, &zero, &[]).clone();
            assert!((&g - &g_rnea).abs().max() < 1e-11, "{}: g", model.name);
            let c = algo::coriolis_matrix(&model, &mut data, &q, &qd).clone();
            let qd_v = DVec::from_column_slice(&qd);
            let nle = algo::nonlinear_effects(&model, &mut data, &q, &qd).clone();
            let rnea0 = algo::inverse_dynamics(&model, &mut data, &q, &qd, &zero, &[]).clone();
            assert!((&nle - &rnea0).abs().max() < 1e-12, "{}: nle", model.name);
            assert!((&c * &qd_v + &g - &nle).abs().max() < 1e-10, "{}: C qd + g", model.name);
            let h = algo::crba(&model, &mut data, &q).clone();
            let tau = algo::inverse_dynamics(&model, &mut data, &q, &qd, &qdd, &[]).clone();
            let expect = &h * DVec::from_column_slice(&qdd) + &c * &qd_v + &g;
            assert!((tau - expect).abs().max() < 1e-10, "{}: H qdd + C qd + g", model.name);
        }
    }
}

/// `ABA(q, qd, RNEA(q, qd, qdd, F), F) = qdd`, and `H^-1 H = I`.
#[test]
fn forward_dynamics_inverts_inverse_dynamics() {
    let mut rng = StdRng::seed_from_u64(13);
    for model in test_models() {
        let mut data = Data::new(&model);
        let nq = model.nq;
        for trial in 0..5 {
            let q = rand_q(&mut rng, nq, 3.0);
            let qd = rand_q(&mut rng, nq, 2.0);
            let qdd = rand_q(&mut rng, nq, 2.0);
            let f_ext: Vec<ExternalWrench> = if trial % 2 == 0 {
                vec![]
            } else {
                let f = rng.gen_range(0..model.frames.len());
                vec![ExternalWrench::new(f, rand_vec3(&mut rng, 10.0), rand_vec3(&mut rng, 2.0))]
            };
            let tau = algo::inverse_dynamics(&model, &mut data, &q, &qd, &qdd, &f_ext).clone();
            let got = algo::aba(&model, &mut data, &q, &qd, tau.as_slice(), &f_ext).clone();
            let err = (got - DVec::from_column_slice(&qdd)).abs().max();
            assert!(err < 1e-9, "{}: ABA(RNEA(qdd)) = qdd, err {err:.2e}", model.name);
            let h = algo::mass_matrix(&model, &mut data, &q).clone();
            let hinv = algo::inverse_mass_matrix(&model, &mut data, &q).clone();
            let err = max_abs(&(&hinv * &h - DMat::identity(nq, nq)));
            assert!(err < 1e-9, "{}: H^-1 H = I, err {err:.2e}", model.name);
        }
    }
}

/// `Hdot = C + C^T` (equivalently `Hdot - 2C` skew), with `Hdot` a central difference along `qd`.
#[test]
fn hdot_minus_two_c_is_skew() {
    let mut rng = StdRng::seed_from_u64(14);
    let eps = 1e-5;
    for model in test_models() {
        let mut data = Data::new(&model);
        let nq = model.nq;
        for _ in 0..5 {
            let q = rand_q(&mut rng, nq, 3.0);
            let qd = rand_q(&mut rng, nq, 2.0);
            let qp: Vec<Real> = (0..nq).map(|k| q[k] + eps * qd[k]).collect();
            let qm: Vec<Real> = (0..nq).map(|k| q[k] - eps * qd[k]).collect();
            let hp = algo::mass_matrix(&model, &mut data, &qp).clone();
            let hm = algo::mass_matrix(&model, &mut data, &qm).clone();
            let hdot = (hp - hm) / (2.0 * eps);
            let c = algo::coriolis_matrix(&model, &mut data, &q, &qd).clone();
            let n = &hdot - &c * 2.0;
            let err = max_abs(&(&n + n.transpose()));
            // central differences, eps = 1e-6: rounding ~ 1e-16 |H| / eps ~ 1e-10 |H|, truncation ~ eps^2
            assert!(err < 2e-9 * (1.0 + max_abs(&hdot)), "{}: Hdot - 2C skew, err {err:.2e}", model.name);
        }
    }
}

/// The Christoffel symbols from finite differences of H: `C_ij = sum_k Gamma_ijk qd_k`,
/// `Gamma_ijk = 1/2 (dH_ij/dq_k + dH_ik/dq_j - dH_jk/dq_i)`.
#[test]
fn coriolis_matches_christoffel_symbols() {
    let mut rng = StdRng::seed_from_u64(15);
    let eps = 1e-6;
    for model in test_models() {
        let mut data = Data::new(&model);
        let nq = model.nq;
        let q = rand_q(&mut rng, nq, 3.0);
        let qd = rand_q(&mut rng, nq, 2.0);
        let dh: Vec<DMat> = (0..nq)
            .map(|k| {
                let mut qp = q.clone();
                let mut qm = q.clone();
                qp[k] += eps;
                qm[k] -= eps;
                let hp = algo::mass_matrix(&model, &mut data, &qp).clone();
                let hm = algo::mass_matrix(&model, &mut data, &qm).clone();
                (hp - hm) / (2.0 * eps)
            })
            .collect();
        let c = algo::coriolis_matrix(&model, &mut data, &q, &qd).clone();
        for i in 0..nq {
            for j in 0..nq {
                let cij: Real = (0..nq).map(|k| 0.5 * (dh[k][(i, j)] + dh[j][(i, k)] - dh[i][(j, k)]) * qd[k]).sum();
                assert!(
                    (c[(i, j)] - cij).abs() < 2e-8 * (1.0 + cij.abs()),
                    "{}: C[{i},{j}] = {} vs {cij}",
                    model.name,
                    c[(i, j)]
                );
            }
        }
    }
}

/// Along the motion `qdd = ABA(q, qd, tau)`, `d/dt (T + V) = qd^T tau` (central differences of the
/// energies on the second-order Taylor trajectory), and `dV/dq = g(q)`.
#[test]
fn energy_balance() {
    let mut rng = StdRng::seed_from_u64(16);
    let h = 1e-5;
    for model in test_models() {
        let mut data = Data::new(&model);
        let nq = model.nq;
        for _ in 0..5 {
            let q = rand_q(&mut rng, nq, 3.0);
            let qd = rand_q(&mut rng, nq, 2.0);
            // tau from a bounded qdd (a random tau on a light wrist gives huge accelerations)
            let qdd = rand_q(&mut rng, nq, 2.0);
            let tau = algo::inverse_dynamics(&model, &mut data, &q, &qd, &qdd, &[]).clone();
            let back = algo::forward_dynamics(&model, &mut data, &q, &qd, tau.as_slice(), &[]);
            assert!((back - DVec::from_column_slice(&qdd)).abs().max() < 1e-9);
            let mut energy = |s: Real| {
                let qs: Vec<Real> = (0..nq).map(|k| q[k] + s * qd[k] + 0.5 * s * s * qdd[k]).collect();
                let qds: Vec<Real> = (0..nq).map(|k| qd[k] + s * qdd[k]).collect();
                algo::kinetic_energy(&model, &mut data, &qs, &qds) + algo::potential_energy(&model, &mut data, &qs)
            };
            let de = (energy(h) - energy(-h)) / (2.0 * h);
            let power: Real = (0..nq).map(|k| qd[k] * tau[k]).sum();
            // h = 1e-5: rounding ~ 1e-16 |E| / h, truncation ~ h^2 |E'''|
            assert!((de - power).abs() < 1e-8 * (1.0 + power.abs()), "{}: dE/dt {de} vs {power}", model.name);
            let g = algo::gravity_torques(&model, &mut data, &q).clone();
            for k in 0..nq {
                let mut qp = q.clone();
                let mut qm = q.clone();
                qp[k] += h;
                qm[k] -= h;
                let dv = (algo::potential_energy(&model, &mut data, &qp)
                    - algo::potential_energy(&model, &mut data, &qm))
                    / (2.0 * h);
                assert!((dv - g[k]).abs() < 1e-8 * (1.0 + g[k].abs()), "{}: dV/dq_{k}", model.name);
            }
        }
    }
}

/// An external wrench at a frame changes RNEA by `-J^T F` (world-reference Jacobian), and wrenches add.
#[test]
fn external_wrenches_are_minus_jacobian_transpose() {
    let mut rng = StdRng::seed_from_u64(17);
    for model in test_models() {
        let mut data = Data::new(&model);
        let nq = model.nq;
        let q = rand_q(&mut rng, nq, 3.0);
        let qd = rand_q(&mut rng, nq, 2.0);
        let qdd = rand_q(&mut rng, nq, 2.0);
        let base = algo::inverse_dynamics(&model, &mut data, &q, &qd, &qdd, &[]).clone();
        let mut expect = base.clone();
        let mut wrenches = Vec::new();
        for _ in 0..3 {
            let frame = rng.gen_range(0..model.frames.len());
            let w = ExternalWrench::new(frame, rand_vec3(&mut rng, 10.0), rand_vec3(&mut rng, 3.0));
            algo::frame_jacobian(&model, &mut data, &q, frame, Reference::World);
            expect -= data.jacobian.transpose() * w.wrench.to_vec();
            wrenches.push(w);
        }
        let got = algo::inverse_dynamics(&model, &mut data, &q, &qd, &qdd, &wrenches).clone();
        assert!((got - expect).abs().max() < 1e-10, "{}: RNEA with f_ext", model.name);
    }
}

/// A model with mimic joints equals the unmimicked tree seen through the coordinate map `G`:
/// `tau = G^T RNEA_all(G q + o, G qd, G qdd)`, `H = G^T H_all G`, `C = G^T C_all G`, and ABA's
/// Cholesky path inverts RNEA.
#[test]
fn mimic_models_are_g_transpose_of_the_free_tree() {
    let mut rng = StdRng::seed_from_u64(18);
    for seed in [5, 6, 21, 22] {
        let b = random_builder(seed, MIMIC);
        let model = b.build().unwrap();
        let free = without_mimic(&b).build().unwrap();
        assert!(model.has_mimic() && !free.has_mimic());
        assert_eq!(model.njoints(), free.njoints());
        let (nq, na) = (model.nq, free.nq);
        // G: free coordinate i-1 = mult_i q[coord_i] + offset_i (same joint order in both models)
        let mut g = DMat::zeros(na, nq);
        let mut off = DVec::zeros(na);
        for i in 1..model.njoints() {
            assert_eq!(model.joint_names[i], free.joint_names[i]);
            g[(free.coord[i], model.coord[i])] = model.coord_mult[i];
            off[free.coord[i]] = model.coord_offset[i];
        }
        // armature: the free model's joints carry the mimic model's coordinates' armature only on masters
        let mut free = free;
        for i in 1..model.njoints() {
            let master = model.coord_joint[model.coord[i]] == i;
            free.armature[free.coord[i]] = if master { model.armature[model.coord[i]] } else { 0.0 };
        }
        let mut data = Data::new(&model);
        let mut data_all = Data::new(&free);
        for _ in 0..5 {
            let q = DVec::from_vec(rand_q(&mut rng, nq, 2.0));
            let qd = DVec::from_vec(rand_q(&mut rng, nq, 2.0));
            let qdd = DVec::from_vec(rand_q(&mut rng, nq, 2.0));
            let (qa, qda, qdda) = (&g * &q + &off, &g * &qd, &g * &qdd);
            let tau = algo::rnea(&model, &mut data, q.as_slice(), qd.as_slice(), qdd.as_slice(), &[]).clone();
            let tau_all = algo::rnea(&free, &mut data_all, qa.as_slice(), qda.as_slice(), qdda.as_slice(), &[]);
            assert!((&tau - g.transpose() * tau_all).abs().max() < 1e-10, "{seed}: tau");
            let h = algo::crba(&model, &mut data, q.as_slice()).clone();
            let h_all = algo::crba(&free, &mut data_all, qa.as_slice());
            assert!(max_abs(&(&h - g.transpose() * h_all * &g)) < 1e-10, "{seed}: H");
            let c = algo::coriolis_matrix(&model, &mut data, q.as_slice(), qd.as_slice()).clone();
            let c_all = algo::coriolis_matrix(&free, &mut data_all, qa.as_slice(), qda.as_slice());
            assert!(max_abs(&(&c - g.transpose() * c_all * &g)) < 1e-10, "{seed}: C");
            let back = algo::aba(&model, &mut data, q.as_slice(), qd.as_slice(), tau.as_slice(), &[]);
            assert!((back - &qdd).abs().max() < 1e-9, "{seed}: ABA (Cholesky path)");
        }
    }
}

/// The centre-of-mass Jacobian against finite differences of the centre of mass, and the total mass.
#[test]
fn center_of_mass_jacobian_matches_finite_differences() {
    let mut rng = StdRng::seed_from_u64(19);
    let eps = 1e-6;
    for model in test_models() {
        let mut data = Data::new(&model);
        let nq = model.nq;
        let q = rand_q(&mut rng, nq, 3.0);
        let (_, mass) = algo::center_of_mass_jacobian(&model, &mut data, &q);
        assert!((mass - model.total_mass()).abs() < 1e-12);
        let jc = data.com_jacobian.clone();
        for k in 0..nq {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[k] += eps;
            qm[k] -= eps;
            let (cp, _) = algo::center_of_mass(&model, &mut data, &qp);
            let (cm, _) = algo::center_of_mass(&model, &mut data, &qm);
            let fd = (cp - cm) / (2.0 * eps);
            assert!((fd - jc.column(k)).abs().max() < 1e-9, "{}: J_com column {k}", model.name);
        }
    }
}

/// `Lambda^-1 = J_s H^-1 J_s^T` for full and sub-tasks, `J_s J-bar = I`, and a damped inverse that
/// stays finite at a singularity.
#[test]
fn task_space_inertia_inverts_the_task_mobility() {
    let mut rng = StdRng::seed_from_u64(20);
    let mut checked = 0;
    for model in test_models() {
        let mut data = Data::new(&model);
        let nq = model.nq;
        let q = rand_q(&mut rng, nq, 3.0);
        let frame = model.frames.len() - 1;
        for (sel, rows) in [
            (TaskSelection::FULL, vec![0, 1, 2, 3, 4, 5]),
            (TaskSelection::POSITION, vec![0, 1, 2]),
            (TaskSelection([false, true, false, false, false, true]), vec![1, 5]),
        ] {
            if rows.len() > nq {
                continue;
            }
            algo::frame_jacobian(&model, &mut data, &q, frame, Reference::World);
            let js = DMat::from_fn(rows.len(), nq, |r, k| data.jacobian[(rows[r], k)]);
            if js.clone().svd(false, false).singular_values.min() < 1e-3 {
                continue; // a rank-deficient task (a short branch): only the damped inverse applies
            }
            let m = algo::task_space_inertia(&model, &mut data, &q, frame, Reference::World, sel, 0.0);
            assert_eq!(m, rows.len());
            let lambda = data.task_inertia.view((0, 0), (m, m)).into_owned();
            let jbar = data.jacobian_bar.columns(0, m).into_owned();
            let hinv = algo::inverse_mass_matrix(&model, &mut data, &q).clone();
            let mobility = &js * &hinv * js.transpose();
            let err = max_abs(&(&lambda * &mobility - DMat::identity(m, m)));
            assert!(err < 1e-8, "{}: Lambda A = I ({m} rows), err {err:.2e}", model.name);
            let err = max_abs(&(&js * &jbar - DMat::identity(m, m)));
            assert!(err < 1e-8, "{}: J J-bar = I ({m} rows), err {err:.2e}", model.name);
            let err = max_abs(&(&jbar - &hinv * js.transpose() * &lambda));
            assert!(err < 1e-8 * (1.0 + max_abs(&jbar)), "{}: J-bar", model.name);
            checked += 1;
        }
    }
    assert!(checked >= 6, "only {checked} full-rank tasks checked");
    // the planar arm's 6-D task is rank 2: damped, Lambda stays finite and J-bar still maps the task
    let model = planar2r();
    let mut data = Data::new(&model);
    let tool = model.frame_index("tool").unwrap();
    algo::task_space_inertia(&model, &mut data, &[0.4, 0.3], tool, Reference::World, TaskSelection::FULL, 1e-3);
    assert!(data.task_inertia.iter().all(|v| v.is_finite()));
    assert!(data.jacobian_bar.iter().all(|v| v.is_finite()));
}

/// A wrench given at one frame acts exactly like the same physical wrench given at another frame of
/// the same body: `[f; n]` at `p` equals `[f; n + (p - p2) x f]` at `p2`.
#[test]
fn external_wrench_reference_point() {
    let model = random_builder(3, TREE).build().unwrap();
    let mut data = Data::new(&model);
    let mut rng = StdRng::seed_from_u64(23);
    let nq = model.nq;
    let q = rand_q(&mut rng, nq, 3.0);
    let zero = vec![0.0; nq];
    let frame = model.frames.len() - 1;
    let j = model.frames[frame].joint;
    let other = (0..model.frames.len()).find(|&f| f != frame && model.frames[f].joint == j).unwrap();
    let (f, n) = (rand_vec3(&mut rng, 5.0), rand_vec3(&mut rng, 1.0));
    algo::forward_kinematics_frames(&model, &mut data, &q);
    let (p, p2) = (data.world_from_frame[frame].trans, data.world_from_frame[other].trans);
    assert!((p - p2).norm() > 1e-3);
    let a = algo::rnea(&model, &mut data, &q, &zero, &zero, &[ExternalWrench::new(frame, f, n)]).clone();
    let b = algo::rnea(&model, &mut data, &q, &zero, &zero, &[ExternalWrench::new(other, f, n + (p - p2).cross(&f))]);
    assert!((&a - b).abs().max() < 1e-10);
}
