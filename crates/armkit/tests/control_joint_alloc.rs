//! The joint-space controllers' `compute` allocates nothing (a counting global allocator), with a
//! constant reference and with a trajectory reference, on every embedded model.

mod common;

use common::alloc::{allocations, Counting};

use std::sync::Arc;

use armkit::control::{
    AntiWindup, ComputedTorque, ControlInput, Controller, Decentralized, InverseDynamicsFeedForward, JointGains,
    JointReference, Pd, PdGravity, Pid, PidOptions, Sensors,
};
use armkit::math::{DMat, Real};
use armkit::trajectory::JointTrajectory;
use armkit::Model;

#[global_allocator]
static GLOBAL: Counting = Counting;

/// A sine per joint (test-local trajectory).
#[derive(Debug)]
struct Sine(usize);

impl JointTrajectory for Sine {
    fn dof(&self) -> usize {
        self.0
    }
    fn duration(&self) -> Real {
        10.0
    }
    fn eval(&self, t: Real, q: &mut [Real], qd: &mut [Real], qdd: &mut [Real]) {
        for k in 0..self.0 {
            q[k] = 0.3 * (t + k as Real).sin();
            qd[k] = 0.3 * (t + k as Real).cos();
            qdd[k] = -0.3 * (t + k as Real).sin();
        }
    }
}

fn controllers(model: &Arc<Model>, reference: Option<JointReference>) -> Vec<Box<dyn Controller>> {
    let nq = model.nq;
    let k = |v: Real| DMat::from_diagonal_element(nq, nq, v);
    let opts = |a: AntiWindup| PidOptions {
        anti_windup: a,
        tau_max: Some(vec![50.0; nq]),
        integral_limit: Some(vec![1.0; nq]),
        derivative_filter: 0.01,
    };
    let gains = JointGains { kp: vec![100.0; nq], kd: vec![20.0; nq], ki: vec![10.0; nq] };
    vec![
        Box::new(Pd::new(model.clone(), k(100.0), k(20.0), reference.clone()).unwrap()),
        Box::new(PdGravity::new(model.clone(), k(100.0), k(20.0), reference.clone()).unwrap()),
        Box::new(ComputedTorque::new(model.clone(), k(100.0), k(20.0), reference.clone()).unwrap()),
        Box::new(InverseDynamicsFeedForward::new(model.clone(), k(100.0), k(20.0), reference.clone()).unwrap()),
        Box::new(
            Pid::new(model.clone(), k(100.0), k(10.0), k(20.0), reference.clone(), opts(AntiWindup::None)).unwrap(),
        ),
        Box::new(
            Pid::new(model.clone(), k(100.0), k(10.0), k(20.0), reference.clone(), opts(AntiWindup::Clamping)).unwrap(),
        ),
        Box::new(
            Pid::new(
                model.clone(),
                k(100.0),
                k(10.0),
                k(20.0),
                reference.clone(),
                opts(AntiWindup::BackCalculation { tracking_time: None }),
            )
            .unwrap(),
        ),
        Box::new(
            Decentralized::new(model.clone(), gains, reference, None, true, true, opts(AntiWindup::Clamping)).unwrap(),
        ),
    ]
}

#[test]
fn joint_controllers_allocate_nothing_in_compute() {
    // the counter sees allocations
    let before = allocations();
    std::hint::black_box(vec![0u8; 16]);
    assert!(allocations() > before);
    for name in armkit::models::names() {
        let model = Arc::new(armkit::models::load(name).unwrap());
        let nq = model.nq;
        let refs = [None, Some(JointReference::Trajectory(Arc::new(Sine(nq))))];
        for reference in refs {
            let mut ctrls = controllers(&model, reference);
            let q: Vec<Real> = (0..nq).map(|k| 0.2 + 0.1 * k as Real).collect();
            let qd: Vec<Real> = (0..nq).map(|k| 0.3 - 0.1 * k as Real).collect();
            let mut tau = vec![0.0; nq];
            let sensors = Sensors::default();
            for c in ctrls.iter_mut() {
                let before = allocations();
                for s in 0..5 {
                    let input = ControlInput { t: 0.01 * s as Real, q: &q, qd: &qd, sensors: &sensors };
                    c.compute(&input, &mut tau).unwrap();
                }
                std::hint::black_box(&tau);
                let n = allocations() - before;
                assert_eq!(n, 0, "{name}: {} allocated {n} times in compute", c.name());
            }
        }
    }
}
