//! Control-limited DDP (issue 18): the box QP against its KKT conditions, the cost terms' gradients
//! against central differences, and the solver's result against first-order optimality of the total cost
//! (finite differences of the rolled-out cost in every control: zero where a control is free, pushing
//! outwards where it sits on a bound), on the embedded Panda.

use std::sync::Arc;

use armkit::algo;
use armkit::math::{DMat, Mat3, Real, Vec3};
use armkit::optimize::boxqp::BoxQp;
use armkit::optimize::costs::{knot_cost, CostDerivatives};
use armkit::optimize::{Cost, CostKind, Ddp, DdpOptions, DdpProblem, StopReason};
use armkit::spatial::rotation::exp_so3;
use armkit::{Data, Model};

/// A seeded linear congruential generator in [-1, 1).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> Real {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 11) as Real / (1u64 << 53) as Real) * 2.0 - 1.0
    }
}

#[test]
fn box_qp_satisfies_kkt() {
    let mut rng = Lcg(7);
    for n in [1usize, 3, 7] {
        for _ in 0..20 {
            let a = DMat::from_fn(n, n, |_, _| rng.next());
            let h = &a * a.transpose() + DMat::identity(n, n) * 0.1;
            let g: Vec<Real> = (0..n).map(|_| 3.0 * rng.next()).collect();
            let lo: Vec<Real> = (0..n).map(|_| -0.5 - 0.5 * rng.next().abs()).collect();
            let hi: Vec<Real> = (0..n).map(|_| 0.5 + 0.5 * rng.next().abs()).collect();
            let mut qp = BoxQp::new(n);
            assert!(qp.solve(&h, &g, &lo, &hi, &vec![0.0; n]));
            // KKT: grad_i = 0 inside, >= 0 at the lower bound, <= 0 at the upper bound
            for i in 0..n {
                let x = qp.x[i];
                let grad: Real = g[i] + (0..n).map(|j| h[(i, j)] * qp.x[j]).sum::<Real>();
                assert!(x >= lo[i] && x <= hi[i]);
                if x > lo[i] + 1e-12 && x < hi[i] - 1e-12 {
                    assert!(grad.abs() < 1e-7, "free gradient {grad}");
                } else if x <= lo[i] + 1e-12 {
                    assert!(grad > -1e-7, "lower bound gradient {grad}");
                } else {
                    assert!(grad < 1e-7, "upper bound gradient {grad}");
                }
            }
        }
    }
}

fn panda() -> Arc<Model> {
    Arc::new(armkit::models::load("panda").unwrap())
}

fn all_costs(model: &Model, q0: &[Real]) -> Vec<Cost> {
    let nq = model.nq;
    let tool = model.end_effector;
    let target_rot = exp_so3(&Vec3::new(0.4, -0.3, 0.9));
    vec![
        Cost {
            kind: CostKind::FramePosition {
                frame: tool,
                target: Vec3::new(0.4, 0.3, 0.4),
                weights: Vec3::new(1.0, 2.0, 3.0),
            },
            weight: 10.0,
            terminal_weight: 1e3,
        },
        Cost {
            kind: CostKind::FrameOrientation { frame: tool, target: target_rot, weights: Vec3::new(1.0, 0.5, 2.0) },
            weight: 1.0,
            terminal_weight: 1e2,
        },
        Cost {
            kind: CostKind::State {
                q_ref: q0.to_vec(),
                qd_ref: vec![0.1; nq],
                weights: (0..2 * nq).map(|i| 0.01 + 0.01 * i as Real).collect(),
            },
            weight: 1.0,
            terminal_weight: 10.0,
        },
        Cost {
            kind: CostKind::Control { u_ref: vec![0.5; nq], weights: vec![1.0; nq] },
            weight: 1e-3,
            terminal_weight: 0.0,
        },
        Cost {
            kind: CostKind::JointLimits {
                lower: q0.iter().map(|q| q - 0.05).collect(),
                upper: q0.iter().map(|q| q + 0.05).collect(),
                weights: vec![1.0; nq],
            },
            weight: 100.0,
            terminal_weight: 100.0,
        },
    ]
}

#[test]
fn cost_gradients_match_central_differences() {
    let model = panda();
    let nq = model.nq;
    let mut data = Data::new(&model);
    let q0: Vec<Real> = (0..nq).map(|k| 0.3 - 0.1 * k as Real).collect();
    let costs = all_costs(&model, &q0);
    let mut rng = Lcg(3);
    let x: Vec<Real> = (0..2 * nq).map(|i| if i < nq { q0[i] + 0.2 * rng.next() } else { rng.next() }).collect();
    let u: Vec<Real> = (0..nq).map(|_| 5.0 * rng.next()).collect();
    let mut d = CostDerivatives::new(nq);
    knot_cost(&model, &mut data, &costs, &x, Some(&u), 0.01, Some(&mut d));
    let h = 1e-6;
    let mut xp = x.clone();
    for i in 0..2 * nq {
        xp[i] = x[i] + h;
        let fp = knot_cost(&model, &mut data, &costs, &xp, Some(&u), 0.01, None);
        xp[i] = x[i] - h;
        let fm = knot_cost(&model, &mut data, &costs, &xp, Some(&u), 0.01, None);
        xp[i] = x[i];
        let fd = (fp - fm) / (2.0 * h);
        assert!((fd - d.lx[i]).abs() < 1e-7 * (1.0 + fd.abs()), "l_x[{i}]: {} vs {fd}", d.lx[i]);
    }
    let mut up = u.clone();
    for i in 0..nq {
        up[i] = u[i] + h;
        let fp = knot_cost(&model, &mut data, &costs, &x, Some(&up), 0.01, None);
        up[i] = u[i] - h;
        let fm = knot_cost(&model, &mut data, &costs, &x, Some(&up), 0.01, None);
        up[i] = u[i];
        let fd = (fp - fm) / (2.0 * h);
        assert!((fd - d.lu[i]).abs() < 1e-8 * (1.0 + fd.abs()), "l_u[{i}]: {} vs {fd}", d.lu[i]);
    }
    // at a zero residual the Gauss-Newton Hessian is the exact one: the position term at its target
    let tool_p = {
        algo::forward_kinematics(&model, &mut data, &x[..nq]);
        algo::frame_placement(&model, &data, model.end_effector).trans
    };
    let pos_only = [Cost {
        kind: CostKind::FramePosition { frame: model.end_effector, target: tool_p, weights: Vec3::new(1.0, 1.0, 1.0) },
        weight: 1.0,
        terminal_weight: 0.0,
    }];
    knot_cost(&model, &mut data, &pos_only, &x, Some(&u), 1.0, Some(&mut d));
    let mut lx_p = CostDerivatives::new(nq);
    for j in 0..nq {
        xp[j] = x[j] + h;
        knot_cost(&model, &mut data, &pos_only, &xp, Some(&u), 1.0, Some(&mut lx_p));
        let plus = lx_p.lx.clone();
        xp[j] = x[j] - h;
        knot_cost(&model, &mut data, &pos_only, &xp, Some(&u), 1.0, Some(&mut lx_p));
        xp[j] = x[j];
        for i in 0..nq {
            let fd = (plus[i] - lx_p.lx[i]) / (2.0 * h);
            assert!((fd - d.lxx[(i, j)]).abs() < 1e-6 * (1.0 + fd.abs()), "l_xx[{i},{j}]: {} vs {fd}", d.lxx[(i, j)]);
        }
    }
    let _ = Mat3::identity();
}

/// The total cost of the rollout of `us` (a `T x nq` row-major array) from `x0`.
fn rollout_cost(ddp: &Ddp, x0: &[Real], us: &[Real]) -> Real {
    let mut probe = ddp.clone();
    probe.warm_start(x0, us, None, None).unwrap();
    probe.cost()
}

fn reach_problem(limits: Option<Real>) -> (Ddp, Vec<Real>) {
    let model = panda();
    let nq = model.nq;
    let q0: Vec<Real> = vec![0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    let mut costs = all_costs(&model, &q0);
    costs.truncate(4);
    let lim = limits.map(|l| (vec![-l; nq], vec![l; nq]));
    let problem = DdpProblem { model, costs, horizon: 20, dt: 0.02, limits: lim };
    let mut x0 = q0.clone();
    x0.extend(vec![0.0; nq]);
    let ddp = Ddp::new(problem, DdpOptions { max_iterations: 200, tolerance: 1e-13 }, &x0).unwrap();
    (ddp, x0)
}

#[test]
fn ddp_solution_is_a_kkt_point_of_the_total_cost() {
    for limits in [None, Some(15.0)] {
        let (mut ddp, x0) = reach_problem(limits);
        let first = ddp.cost();
        let reason = ddp.solve();
        assert_eq!(reason, StopReason::Converged, "{limits:?}: {reason:?}");
        let history = ddp.cost_history();
        assert!(history.windows(2).all(|w| w[1] <= w[0] + 1e-12), "the cost never rises");
        assert!(ddp.cost() < 0.5 * first);
        let nq = 7;
        let us: Vec<Real> = ddp.controls().iter().flat_map(|u| u.iter().copied()).collect();
        let mut active = 0;
        let h = 1e-5;
        for i in 0..us.len() {
            let (mut up, mut um) = (us.clone(), us.clone());
            up[i] += h;
            um[i] -= h;
            let l = limits.unwrap_or(Real::INFINITY);
            let at_upper = us[i] >= l - 1e-9;
            let at_lower = us[i] <= -l + 1e-9;
            // a bounded rollout clamps: differentiate on the inside only
            let g = if at_upper {
                (rollout_cost(&ddp, &x0, &us) - rollout_cost(&ddp, &x0, &um)) / h
            } else if at_lower {
                (rollout_cost(&ddp, &x0, &up) - rollout_cost(&ddp, &x0, &us)) / h
            } else {
                (rollout_cost(&ddp, &x0, &up) - rollout_cost(&ddp, &x0, &um)) / (2.0 * h)
            };
            if at_upper {
                active += 1;
                assert!(g < 1e-6, "u[{}][{}] at the upper bound: gradient {g}", i / nq, i % nq);
            } else if at_lower {
                active += 1;
                assert!(g > -1e-6, "u[{}][{}] at the lower bound: gradient {g}", i / nq, i % nq);
            } else {
                assert!(g.abs() < 1e-6, "u[{}][{}] free: gradient {g}", i / nq, i % nq);
            }
        }
        if limits.is_some() {
            assert!(active > 0, "the limits are active in this problem");
        }
    }
}
