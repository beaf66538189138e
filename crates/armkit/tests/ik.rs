//! Inverse kinematics: the numerical solver (convergence, limits, modes, errors, determinism, no
//! allocation), `solve_all`, and the closed forms checked against FK and against the numerical solver.

mod ci;
mod ik_common;

use armkit::algo;
use armkit::ik::analytic::{AnalyticIk, Geometry};
use armkit::ik::{self, ErrorFrame, IkMode, IkOptions, IkWorkspace, SplitMix64};
use armkit::math::Vec3;
use armkit::spatial::rotation::log_so3;
use armkit::spatial::Se3;
use armkit::{Data, Error, Model};
use std::time::Duration;

/// Counts heap allocations per thread, so that tests running in parallel threads do not count each
/// other's allocations (regression: a global counter made `solve_in_place_allocates_nothing` flaky).
struct Counting;
thread_local! {
    static ALLOCS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}
fn allocations() -> usize {
    ALLOCS.with(|c| c.get())
}
unsafe impl std::alloc::GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: std::alloc::Layout) -> *mut u8 {
        let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
        std::alloc::System.alloc(l)
    }
    unsafe fn dealloc(&self, p: *mut u8, l: std::alloc::Layout) {
        std::alloc::System.dealloc(p, l)
    }
}
#[global_allocator]
static GLOBAL: Counting = Counting;

fn fk(model: &Model, q: &[f64], frame: usize) -> Se3 {
    let mut data = Data::new(model);
    algo::forward_kinematics(model, &mut data, q);
    algo::frame_placement(model, &data, frame)
}

fn pose_errors(a: &Se3, b: &Se3) -> (f64, f64) {
    ((a.trans - b.trans).norm(), log_so3(&(a.rot.transpose() * b.rot)).norm())
}

fn within_limits(model: &Model, q: &[f64]) -> bool {
    (0..model.nq).all(|k| q[k] >= model.lower[k] && q[k] <= model.upper[k])
}

/// A generous budget so that timing noise on a loaded machine decides nothing.
fn opts() -> IkOptions {
    IkOptions { max_time: Some(Duration::from_secs(2)), ..IkOptions::default() }
}

#[test]
fn numerical_reaches_random_targets_within_limits() {
    for model in [ik_common::panda(), ik_common::iiwa14(), ik_common::ur5()] {
        let frame = model.end_effector;
        let mut ws = IkWorkspace::new(&model);
        let mut rng = SplitMix64::new(7);
        for i in 0..100 {
            let q_true = ik_common::random_q(&model, &mut rng);
            let target = fk(&model, &q_true, frame);
            let r = ik::solve(&model, &mut ws, &target, frame, None, &IkOptions { rng_seed: i, ..opts() }).unwrap();
            assert!(r.success, "{} target {i} not reached: {r:?}", model.name);
            assert!(within_limits(&model, &r.q));
            let (pe, re) = pose_errors(&fk(&model, &r.q, frame), &target);
            assert!(pe <= 1e-6 && re <= 1e-6, "{pe} {re}");
            assert!((pe - r.position_error).abs() < 1e-9 && (re - r.rotation_error).abs() < 1e-9);
        }
    }
}

#[test]
fn solution_at_an_active_bound_is_found_and_within_limits() {
    // targets generated with joints exactly on their bounds: the solver must reach them by sliding along the box
    let model = ik_common::panda();
    let frame = model.end_effector;
    let mut ws = IkWorkspace::new(&model);
    let mut rng = SplitMix64::new(11);
    for i in 0..30 {
        let mut q_true = ik_common::random_q(&model, &mut rng);
        let k = i % 7;
        q_true[k] = if i % 2 == 0 { model.lower[k] } else { model.upper[k] };
        let target = fk(&model, &q_true, frame);
        let r = ik::solve(&model, &mut ws, &target, frame, None, &IkOptions { rng_seed: i as u64, ..opts() }).unwrap();
        assert!(r.success && within_limits(&model, &r.q), "{r:?}");
    }
}

#[test]
fn continuous_joints_are_wrapped() {
    let model = ik_common::ur_family("ur5_continuous", [0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823], None);
    let frame = model.end_effector;
    let mut ws = IkWorkspace::new(&model);
    let mut rng = SplitMix64::new(3);
    for i in 0..30 {
        let q_true: Vec<f64> = (0..6).map(|_| rng.uniform(-6.0, 6.0)).collect();
        let target = fk(&model, &q_true, frame);
        let seed: Vec<f64> = (0..6).map(|_| rng.uniform(-9.0, 9.0)).collect();
        let r = ik::solve(&model, &mut ws, &target, frame, Some(&seed), &IkOptions { rng_seed: i, ..opts() }).unwrap();
        assert!(r.success);
        assert!(r.q.iter().all(|&t| t > -std::f64::consts::PI && t <= std::f64::consts::PI), "{:?}", r.q);
    }
}

#[test]
fn position_orientation_and_masked_modes() {
    let model = ik_common::panda();
    let frame = model.end_effector;
    let mut ws = IkWorkspace::new(&model);
    let mut rng = SplitMix64::new(5);
    for i in 0..20 {
        let target = fk(&model, &ik_common::random_q(&model, &mut rng), frame);
        // Position only: the origin matches, the orientation is free
        let o = IkOptions { mode: IkMode::Position, rng_seed: i, ..opts() };
        let r = ik::solve(&model, &mut ws, &target, frame, None, &o).unwrap();
        let x = fk(&model, &r.q, frame);
        assert!(r.success && (x.trans - target.trans).norm() <= 1e-6 && r.rotation_error == 0.0);
        // Orientation only
        let o = IkOptions { mode: IkMode::Orientation, rng_seed: i, ..opts() };
        let r = ik::solve(&model, &mut ws, &target, frame, None, &o).unwrap();
        let x = fk(&model, &r.q, frame);
        assert!(r.success && pose_errors(&x, &target).1 <= 1e-6);
        // free rotation about the tool's own z axis: position and the tool z axis match
        let o = IkOptions {
            weights: [1.0, 1.0, 1.0, 1.0, 1.0, 0.0],
            error_frame: ErrorFrame::Local,
            rng_seed: i,
            ..opts()
        };
        let r = ik::solve(&model, &mut ws, &target, frame, None, &o).unwrap();
        let x = fk(&model, &r.q, frame);
        assert!(r.success && (x.trans - target.trans).norm() <= 1e-6);
        assert!((x.rot.column(2) - target.rot.column(2)).norm() <= 1e-5);
    }
}

#[test]
fn unreachable_target_fails_within_limits_and_budget() {
    let model = ik_common::iiwa14();
    let frame = model.end_effector;
    let mut ws = IkWorkspace::new(&model);
    let target = Se3::from_translation(Vec3::new(3.0, 0.0, 0.5));
    let o = IkOptions { max_time: Some(Duration::from_millis(20)), ..IkOptions::default() };
    let r = ik::solve(&model, &mut ws, &target, frame, None, &o).unwrap();
    assert!(!r.success && within_limits(&model, &r.q) && r.position_error > 1.0);
}

#[test]
fn restarts_are_deterministic_for_a_seed() {
    // an unreachable target and an iteration budget (not a time budget) make the whole search reproducible
    let model = ik_common::panda();
    let frame = model.end_effector;
    let mut ws = IkWorkspace::new(&model);
    let target = Se3::from_translation(Vec3::new(1.5, 0.3, 0.2));
    let o = IkOptions {
        max_time: Some(Duration::from_secs(10)),
        max_iterations: 400,
        rng_seed: 99,
        ..IkOptions::default()
    };
    let a = ik::solve(&model, &mut ws, &target, frame, None, &o).unwrap();
    let b = ik::solve(&model, &mut ws, &target, frame, None, &o).unwrap();
    assert_eq!(a, b);
    assert!(a.restarts > 0);
    let c = ik::solve(&model, &mut ws, &target, frame, None, &IkOptions { rng_seed: 100, ..o }).unwrap();
    assert_ne!(a.q, c.q);
}

#[test]
fn bad_input_is_an_error() {
    let model = ik_common::panda();
    let frame = model.end_effector;
    let mut ws = IkWorkspace::new(&model);
    let good = fk(&model, &ik::mid_limits(&model), frame);
    let o = opts();
    let mut nan = good;
    nan.trans.x = f64::NAN;
    assert!(matches!(ik::solve(&model, &mut ws, &nan, frame, None, &o), Err(Error::Invalid { .. })));
    let mut skew = good;
    skew.rot[(0, 0)] += 0.1;
    assert!(matches!(ik::solve(&model, &mut ws, &skew, frame, None, &o), Err(Error::Invalid { .. })));
    assert!(matches!(ik::solve(&model, &mut ws, &good, frame, Some(&[0.0; 6]), &o), Err(Error::Shape { .. })));
    let mut outside = ik::mid_limits(&model);
    outside[3] = 0.5; // joint 4 of the Panda is limited to [-3.07, -0.07]
    assert!(matches!(ik::solve(&model, &mut ws, &good, frame, Some(&outside), &o), Err(Error::Invalid { .. })));
    assert!(matches!(ik::solve(&model, &mut ws, &good, 999, None, &o), Err(Error::UnknownName { .. })));
    let mut other = IkWorkspace::new(&ik_common::ur5());
    assert!(ik::solve(&model, &mut other, &good, frame, None, &o).is_err());
    let masked = IkOptions { weights: [0.0; 6], ..opts() };
    assert!(ik::solve(&model, &mut ws, &good, frame, None, &masked).is_err());
}

#[test]
fn solve_in_place_allocates_nothing() {
    let model = ik_common::panda();
    let frame = model.end_effector;
    let mut ws = IkWorkspace::new(&model);
    let mut rng = SplitMix64::new(1);
    let targets: Vec<Se3> = (0..20).map(|_| fk(&model, &ik_common::random_q(&model, &mut rng), frame)).collect();
    let seed = ik::mid_limits(&model);
    let o = opts();
    ik::solve_in_place(&model, &mut ws, &targets[0], frame, Some(&seed), &o).unwrap();
    let before = allocations();
    for t in &targets {
        ik::solve_in_place(&model, &mut ws, t, frame, Some(&seed), &o).unwrap();
    }
    assert_eq!(allocations() - before, 0);
    // every mode, masked and weighted axes, the local error frame, and the random-restart path: an
    // unreachable target (2 m beyond the reach) uses all its restarts
    let far = Se3::from_translation(Vec3::new(3.0, 0.0, 0.5));
    let variants = [
        IkOptions { mode: IkMode::Position, ..opts() },
        IkOptions { mode: IkMode::Orientation, ..opts() },
        IkOptions { weights: [1.0, 1.0, 1.0, 0.0, 0.0, 1.0], ..opts() },
        IkOptions { weights: [2.0, 0.5, 1.0, 0.3, 1.0, 4.0], error_frame: ErrorFrame::Local, ..opts() },
        IkOptions { max_restarts: 7, max_time: Some(Duration::from_secs(60)), ..opts() },
    ];
    for (k, o) in variants.iter().enumerate() {
        let target = if k == 4 { &far } else { &targets[k] };
        ik::solve_in_place(&model, &mut ws, target, frame, Some(&seed), o).unwrap();
        let before = allocations();
        let s = ik::solve_in_place(&model, &mut ws, target, frame, Some(&seed), o).unwrap();
        assert_eq!(allocations() - before, 0, "variant {k}");
        if k == 4 {
            assert!(!s.success && s.restarts == 7, "the unreachable target used {} restarts", s.restarts);
        }
    }
}

fn same_branch_tol(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.iter().zip(b).all(|(x, y)| ik::wrap_angle(x - y).abs() < tol)
}

fn same_branch(a: &[f64], b: &[f64]) -> bool {
    same_branch_tol(a, b, 1e-6)
}

fn check_analytic(model: &Model, geometry: Geometry, n: usize, expect_eight: bool) {
    let frame = model.end_effector;
    let solver = AnalyticIk::new(model, frame).unwrap();
    assert_eq!(solver.geometry(), geometry);
    let mut rng = SplitMix64::new(21);
    let mut eights = 0;
    for _ in 0..n {
        let q_true: Vec<f64> = ik_common::random_q(model, &mut rng);
        let target = fk(model, &q_true, frame);
        let branches = solver.branches(&target);
        assert!(branches.iter().any(|b| same_branch(b, &q_true)), "{q_true:?} not among {branches:?}");
        for b in &branches {
            // the PoE forward map agrees with the model's FK, and both reach the target
            let (pe, re) = pose_errors(&fk(model, b, frame), &target);
            assert!(pe < 1e-9 && re < 1e-9, "{pe} {re}");
        }
        eights += (branches.len() == 8) as usize;
        for s in solver.solve(&target).unwrap() {
            assert!(within_limits(model, &s));
            let (pe, re) = pose_errors(&fk(model, &s, frame), &target);
            assert!(pe < 1e-9 && re < 1e-9);
        }
    }
    if expect_eight {
        assert!(eights > n / 2, "only {eights}/{n} targets had 8 branches");
    }
}

#[test]
fn analytic_ur5_all_branches_match_fk() {
    check_analytic(&ik_common::ur5(), Geometry::ThreeParallel, 200, true);
    // other UR sizes (UR3, UR10 DH tables from the same Universal Robots page)
    let ur3 = ik_common::ur_family("ur3", [0.1519, -0.24365, -0.21325, 0.11235, 0.08535, 0.0819], None);
    check_analytic(&ur3, Geometry::ThreeParallel, 100, true);
    let ur10 = ik_common::ur_family("ur10", [0.1273, -0.612, -0.5723, 0.163941, 0.1157, 0.0922], None);
    check_analytic(&ur10, Geometry::ThreeParallel, 100, true);
}

#[test]
fn analytic_spherical_wrist_all_branches_match_fk() {
    check_analytic(&ik_common::puma560(), Geometry::SphericalWrist, 200, false);
    check_analytic(&ik_common::kuka_kr(), Geometry::SphericalWrist, 200, false);
}

#[test]
fn analytic_copies_respect_limits() {
    // UR5 limits are +-2 pi: every joint of every branch has exactly two copies in the box
    let model = ik_common::ur5();
    let frame = model.end_effector;
    let solver = AnalyticIk::new(&model, frame).unwrap();
    let target = fk(&model, &[0.3, -1.1, 1.4, -0.6, 1.2, 0.4], frame);
    let n = solver.branches(&target).len();
    assert_eq!(n, 8);
    assert_eq!(solver.solve(&target).unwrap().len(), n * 64);
}

#[test]
fn analytic_rejects_other_geometries() {
    assert!(matches!(AnalyticIk::new(&ik_common::panda(), 0), Err(Error::Unsupported(_))));
    let planar = armkit::models::load("planar2r").unwrap();
    assert!(matches!(AnalyticIk::new(&planar, planar.end_effector), Err(Error::Unsupported(_))));
    // a 6R arm with generic DH parameters has no closed form here
    use armkit::model::{dh::builder_from_dh, DhConvention, DhRow};
    let rows: Vec<DhRow> =
        (0..6).map(|i| DhRow::revolute(0.1 + 0.05 * i as f64, 0.3 + 0.2 * i as f64, 0.07 * i as f64, 0.0)).collect();
    let generic = builder_from_dh("generic", &rows, DhConvention::Standard).unwrap().build().unwrap();
    assert!(matches!(AnalyticIk::new(&generic, generic.end_effector), Err(Error::Unsupported(_))));
}

#[test]
fn solve_all_finds_the_eight_ur5_branches() {
    let model = ik_common::ur5();
    let frame = model.end_effector;
    let solver = AnalyticIk::new(&model, frame).unwrap();
    let mut ws = IkWorkspace::new(&model);
    let mut rng = SplitMix64::new(8);
    for i in 0..5 {
        let target = fk(&model, &ik_common::random_q(&model, &mut rng), frame);
        let branches = solver.branches(&target);
        let all =
            ik::solve_all(&model, &mut ws, &target, frame, &IkOptions { rng_seed: i, ..opts() }, 300, 1e-3).unwrap();
        // the numerical clusters and the closed-form branches are the same set (modulo 2 pi)
        assert_eq!(all.len(), branches.len(), "{all:?} vs {branches:?}");
        for b in &branches {
            assert!(all.iter().any(|s| same_branch_tol(s, b, 1e-3)), "branch {b:?} not found numerically");
        }
        for s in &all {
            assert!(within_limits(&model, s));
        }
    }
}

#[test]
fn numerical_and_analytic_agree_from_a_nearby_seed() {
    let model = ik_common::kuka_kr();
    let frame = model.end_effector;
    let solver = AnalyticIk::new(&model, frame).unwrap();
    let mut ws = IkWorkspace::new(&model);
    let mut rng = SplitMix64::new(4);
    for i in 0..50 {
        let target = fk(&model, &ik_common::random_q(&model, &mut rng), frame);
        for s in solver.solve(&target).unwrap() {
            // a seed 0.05 rad away converges back to the same closed-form solution
            let seed: Vec<f64> =
                (0..6).map(|k| (s[k] + 0.05 * (rng.next_f64() - 0.5)).clamp(model.lower[k], model.upper[k])).collect();
            let o = IkOptions {
                max_restarts: 0,
                rng_seed: i,
                position_tolerance: 1e-11,
                rotation_tolerance: 1e-11,
                ..opts()
            };
            let r = ik::solve(&model, &mut ws, &target, frame, Some(&seed), &o).unwrap();
            assert!(r.success);
            assert!(r.q.iter().zip(&s).all(|(a, b)| (a - b).abs() < 1e-5), "{:?} vs {s:?}", r.q);
        }
    }
}

/// example-robot-data's robots folder, when the Python package is installed.
fn erd_robots() -> Option<std::path::PathBuf> {
    let out = std::process::Command::new("python3")
        .args(["-c", "import sysconfig;print(sysconfig.get_paths()['purelib'])"])
        .output()
        .ok()?;
    let base = String::from_utf8(out.stdout).ok()?;
    let d = std::path::Path::new(base.trim()).join("cmeel.prefix/share/example-robot-data/robots");
    d.is_dir().then_some(d)
}

#[test]
fn analytic_on_embedded_and_example_robot_data_ur_urdfs() {
    let ur5 = armkit::models::load("ur5").unwrap();
    check_analytic(&ur5, Geometry::ThreeParallel, 200, true);
    let Some(dir) = erd_robots() else {
        return ci::missing("example-robot-data not installed: URDF part");
    };
    for name in ["ur3_robot", "ur5_robot", "ur10_robot"] {
        let text = std::fs::read_to_string(dir.join(format!("ur_description/urdf/{name}.urdf"))).unwrap();
        let mut model = armkit::io::urdf::parse_urdf(&text).unwrap().build_chain(None, Some("tool0")).unwrap();
        model.set_end_effector("tool0").unwrap();
        check_analytic(&model, Geometry::ThreeParallel, 100, true);
        // and the numerical solver reaches each closed-form branch's pose from a nearby seed
        let frame = model.end_effector;
        let solver = AnalyticIk::new(&model, frame).unwrap();
        let mut ws = IkWorkspace::new(&model);
        let mut rng = SplitMix64::new(31);
        let target = fk(&model, &ik_common::random_q(&model, &mut rng), frame);
        for b in solver.solve(&target).unwrap().iter().step_by(17) {
            let seed: Vec<f64> = (0..6).map(|k| (b[k] + 0.02).clamp(model.lower[k], model.upper[k])).collect();
            let o = IkOptions { max_restarts: 0, position_tolerance: 1e-11, rotation_tolerance: 1e-11, ..opts() };
            let r = ik::solve(&model, &mut ws, &target, frame, Some(&seed), &o).unwrap();
            assert!(r.success && r.q.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-5), "{name}: {:?} vs {b:?}", r.q);
        }
    }
}
