//! The controllers' fuzz target: every law with fuzzed gains, references, options and state, called
//! with fuzzed times, states and force/torque readings.

use std::sync::Arc;

use armkit::control::{
    Admittance, AntiWindup, ComputedTorque, ControlInput, Controller, Damping, Decentralized, ForceMotion,
    ForceTorqueReading, IKComputedTorque, Impedance, InverseDynamicsFeedForward, JointGains, JointReference, Lqr,
    OperationalSpace, OrientationError, Pd, PdGravity, Pid, PidOptions, PoseReference, Posture, Projector, Sensors,
    TaskConfig, TaskSpacePD,
};
use armkit::math::{DMat, DVec, Mat3, Real};
use armkit::Model;

use crate::gen::{assert_finite, configuration, frame, robot, Gen};

/// The number of laws [`controller`] builds (the last index selects a random law).
pub const LAWS: usize = 17;

const ORIENTATIONS: [OrientationError; 5] = [
    OrientationError::Quaternion,
    OrientationError::AngleAxis,
    OrientationError::RotationMatrix,
    OrientationError::EulerRpy,
    OrientationError::EulerZyz,
];

fn joint_gain(g: &mut Gen<'_>, nq: usize, hi: Real) -> DMat {
    // mostly the right shape; now and then one too small or a full matrix
    match g.below(16) {
        0 => DMat::from_diagonal_element(nq.saturating_sub(1).max(1), nq.saturating_sub(1).max(1), 1.0),
        1 => DMat::from_iterator(nq, nq, (0..nq * nq).map(|_| g.real(-hi, hi))),
        _ => DMat::from_diagonal(&DVec::from_vec(g.reals(nq, 0.0, hi))),
    }
}

fn joint_reference(g: &mut Gen<'_>, model: &Model) -> Option<JointReference> {
    match g.below(3) {
        0 => None,
        _ => Some(JointReference::Constant(configuration(g, model, 1.0))),
    }
}

fn pid_options(g: &mut Gen<'_>, nq: usize) -> PidOptions {
    let anti_windup = match g.below(3) {
        0 => AntiWindup::None,
        1 => AntiWindup::Clamping,
        _ => AntiWindup::BackCalculation { tracking_time: g.flag().then(|| g.reals(nq, 0.0, 1.0)) },
    };
    PidOptions {
        anti_windup,
        tau_max: g.flag().then(|| g.reals(nq, 0.0, 100.0)),
        integral_limit: g.flag().then(|| g.reals(nq, 0.0, 2.0)),
        derivative_filter: g.real(0.0, 0.05),
    }
}

fn task_config(g: &mut Gen<'_>, model: &Arc<Model>) -> TaskConfig {
    let mut cfg = TaskConfig::new(frame(g, model), PoseReference::Constant(g.pose()));
    cfg.orientation = ORIENTATIONS[g.below(ORIENTATIONS.len())];
    if g.below(4) == 0 {
        for m in cfg.mask.iter_mut() {
            *m = g.flag();
        }
    }
    if g.below(4) == 0 {
        cfg.damping = Damping { max: g.real(0.0, 0.1), threshold: g.real(0.0, 0.1) };
    }
    cfg.euler_tolerance = if g.below(8) == 0 { g.real(0.0, 1.0) } else { 0.02 };
    if g.flag() {
        let nq = model.nq;
        cfg.posture = Some(Posture {
            q0: DVec::from_vec(configuration(g, model, 1.0)),
            kp: joint_gain(g, nq, 50.0),
            kd: joint_gain(g, nq, 10.0),
            projector: if g.flag() { Projector::Dynamic } else { Projector::Kinematic },
        });
    }
    cfg.filter.cutoff = if g.flag() { g.real(0.0, 100.0) } else { 0.0 };
    if g.below(4) == 0 {
        cfg.filter.bias = g.vec6(-5.0, 5.0);
    }
    cfg
}

/// Law number `law` (see [`LAWS`]) on `model` with fuzzed parameters; `None` when the constructor
/// refuses them (an `Err` is a correct answer to bad parameters).
pub fn controller(g: &mut Gen<'_>, model: &Arc<Model>, law: usize) -> Option<Box<dyn Controller>> {
    let nq = model.nq;
    let m = model.clone();
    let c: Box<dyn Controller> = match law % LAWS {
        0 => Box::new(Pd::new(m, joint_gain(g, nq, 500.0), joint_gain(g, nq, 50.0), joint_reference(g, model)).ok()?),
        1 => Box::new(
            PdGravity::new(m, joint_gain(g, nq, 500.0), joint_gain(g, nq, 50.0), joint_reference(g, model)).ok()?,
        ),
        2 => Box::new(
            ComputedTorque::new(m, joint_gain(g, nq, 500.0), joint_gain(g, nq, 50.0), joint_reference(g, model))
                .ok()?,
        ),
        3 => Box::new(
            InverseDynamicsFeedForward::new(
                m,
                joint_gain(g, nq, 500.0),
                joint_gain(g, nq, 50.0),
                joint_reference(g, model),
            )
            .ok()?,
        ),
        4 => {
            let (kp, ki, kd) = (joint_gain(g, nq, 500.0), joint_gain(g, nq, 50.0), joint_gain(g, nq, 50.0));
            let r = joint_reference(g, model);
            Box::new(Pid::new(m, kp, ki, kd, r, pid_options(g, nq)).ok()?)
        }
        5 => {
            let gains =
                JointGains { kp: g.reals(nq, 0.0, 500.0), kd: g.reals(nq, 0.0, 50.0), ki: g.reals(nq, 0.0, 20.0) };
            let r = joint_reference(g, model);
            let q_nominal = g.flag().then(|| configuration(g, model, 1.0));
            let (v, a) = (g.flag(), g.flag());
            Box::new(Decentralized::new(m, gains, r, q_nominal.as_deref(), v, a, pid_options(g, nq)).ok()?)
        }
        6 => {
            let q_ref = configuration(g, model, 0.5);
            let qw = DMat::from_diagonal(&DVec::from_vec(g.reals(2 * nq, 0.0, 100.0)));
            let rw = DMat::from_diagonal(&DVec::from_vec(g.reals(nq, 0.0, 1.0)));
            let dt = g.flag().then(|| g.real(0.0, 0.01));
            Box::new(Lqr::new(m, q_ref, &qw, &rw, dt).ok()?)
        }
        7 => {
            let cfg = task_config(g, model);
            Box::new(TaskSpacePD::new(m, cfg, g.gain6(0.0, 500.0), g.gain6(0.0, 50.0)).ok()?)
        }
        8 => {
            let cfg = task_config(g, model);
            Box::new(OperationalSpace::new(m, cfg, g.gain6(0.0, 500.0), g.gain6(0.0, 50.0)).ok()?)
        }
        9 => {
            let cfg = task_config(g, model);
            Box::new(IKComputedTorque::new(m, cfg, g.gain6(0.0, 500.0), g.gain6(0.0, 50.0)).ok()?)
        }
        10 | 11 => {
            let cfg = task_config(g, model);
            let (k, d) = (g.gain6(0.0, 500.0), g.gain6(0.0, 50.0));
            let inertia = (law % LAWS == 11).then(|| g.gain6(0.0, 10.0));
            Box::new(Impedance::new(m, cfg, k, d, inertia).ok()?)
        }
        12 => {
            let cfg = task_config(g, model);
            let (k, d, i) = (g.gain6(0.0, 500.0), g.gain6(0.0, 50.0), g.gain6(0.0, 10.0));
            let (kp, kd) = (g.gain6(0.0, 500.0), g.gain6(0.0, 50.0));
            Box::new(Admittance::new(m, cfg, k, d, i, kp, kd, g.flag()).ok()?)
        }
        13 | 14 => {
            let cfg = task_config(g, model);
            let (kp, kd) = (g.gain6(0.0, 500.0), g.gain6(0.0, 50.0));
            let (selection, force) = if law % LAWS == 13 {
                ForceMotion::direction(&g.vec3(-1.0, 1.0), g.real(-20.0, 20.0)).ok()?
            } else {
                let axes = [g.flag(), g.flag(), g.flag()];
                let rot = g.pose().rot;
                ForceMotion::task_frame(&rot, axes, &g.vec3(-20.0, 20.0))
            };
            let selection =
                if g.below(16) == 0 { Mat3::from_iterator((0..9).map(|_| g.real(-1.0, 1.0))) } else { selection };
            let name = if law % LAWS == 13 { "DirectForce" } else { "HybridForceMotion" };
            let gains = [g.real(0.0, 1.0), g.real(0.0, 50.0), g.real(0.0, 500.0), g.real(0.0, 20.0)];
            let mut c = ForceMotion::new(name, m, cfg, kp, kd, selection, force, gains).ok()?;
            c.decouple = g.flag();
            Box::new(c)
        }
        15 => Box::new(Pd::new(m, DMat::identity(nq, nq) * g.real(0.0, 1e3), DMat::identity(nq, nq), None).ok()?),
        _ => {
            let law = g.below(LAWS - 1);
            return controller(g, model, law);
        }
    };
    Some(c)
}

/// One fuzz input: a robot, a law, then up to 8 calls of `compute` (fuzzed `t`, `q`, `qd`, force/torque
/// reading), `set_state` with a fuzzed vector, `reset`, a clone, `diagnostics`. The contract: no panic;
/// `compute` on finite inputs returns `Err` or finite torques.
pub fn run(bytes: &[u8]) {
    let mut g = Gen::new(bytes);
    let Some(model) = robot(&mut g) else { return };
    let law = g.below(LAWS);
    let Some(mut c) = controller(&mut g, &model, law) else { return };
    let nq = model.nq;
    let trace = crate::gen::tracing();
    if trace {
        eprintln!("robot {} (nq {nq}), law {law}: {c:?}", model.name);
    }
    assert_eq!(c.nq(), nq);
    let mut tau = vec![0.0; nq];
    let mut t = 0.0;
    let calls = 1 + g.below(8);
    for _ in 0..calls {
        g.plausible = true;
        match g.below(10) {
            0 => {
                let n = c.state().len() + g.below(2);
                let _ = c.set_state(&g.reals(n, -10.0, 10.0));
            }
            1 => c.reset(),
            2 => c = dyn_clone::clone_box(&*c),
            _ => {}
        }
        t += g.real(0.0, 0.01);
        let q = configuration(&mut g, &model, 2.0);
        let qd = g.reals(nq, -3.0, 3.0);
        let ft = g.flag().then(|| ForceTorqueReading { frame: frame(&mut g, &model), wrench: g.vec6(-50.0, 50.0) });
        let sensors = Sensors { ft };
        let finite_state = c.state().iter().all(|x| x.is_finite());
        let finite = g.plausible && t.is_finite() && finite_state;
        let out = c.compute(&ControlInput { t, q: &q, qd: &qd, sensors: &sensors }, &mut tau);
        if trace {
            eprintln!("compute(t {t}, q {q:?}, qd {qd:?}, {sensors:?}) -> {out:?}, tau {tau:?}");
        }
        if out.is_ok() && finite {
            assert_finite(c.name(), &tau);
        }
        let d = c.diagnostics();
        let _ = (d.reference.len(), d.error.len(), d.lambda_damping, d.sigma_min, d.wrench);
        let _ = c.needs_ft_sensor();
    }
}
