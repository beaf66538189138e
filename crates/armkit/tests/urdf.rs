//! The URDF reader and the embedded models.
//!
//! Oracles: the published end-effector positions of the embedded robots (models/README.md), a hand
//! computation of merged inertias, and Pinocchio (`pin` from PyPI, run through `python3`) for the
//! forward kinematics of every frame of the embedded models and of example-robot-data's URDFs. Tests
//! that need Python, Pinocchio or example-robot-data print a message and return when they are missing,
//! and fail when `CI` is set (`ci::missing`). `ARMKIT_ERD_DIR` overrides the example-robot-data `robots/` directory.

use std::collections::{HashMap, HashSet};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;

use armkit::io::urdf::{model_from_urdf, parse_urdf};
use armkit::math::{Mat3, Real, Vec3};
use armkit::model::{DhConvention, DhRow, JointType, ModelBuilder};
use armkit::spatial::rotation::rpy_to_matrix;
use armkit::spatial::Se3;
use armkit::{algo, models, Data, Error, Model};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

mod ci;

// ---------------------------------------------------------------------------------------------------
// Helpers

/// example-robot-data's `robots/` directory, if installed.
fn erd_dir() -> Option<&'static Path> {
    static DIR: OnceLock<Option<PathBuf>> = OnceLock::new();
    DIR.get_or_init(|| {
        if let Ok(d) = std::env::var("ARMKIT_ERD_DIR") {
            return Some(PathBuf::from(d));
        }
        let out = Command::new("python3")
            .args(["-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"])
            .output()
            .ok()?;
        let purelib = String::from_utf8(out.stdout).ok()?;
        let dir = Path::new(purelib.trim()).join("cmeel.prefix/share/example-robot-data/robots");
        dir.is_dir().then_some(dir)
    })
    .as_deref()
}

/// The path of an example-robot-data file, or `None` (with a message) when it is not installed.
fn erd_file(rel: &str) -> Option<PathBuf> {
    let path = erd_dir().map(|d| d.join(rel)).filter(|p| p.is_file());
    if path.is_none() {
        ci::missing(&format!("example-robot-data file {rel} not found (set ARMKIT_ERD_DIR)"));
    }
    path
}

fn urdf_err(r: Result<impl std::fmt::Debug, Error>) -> (String, String) {
    match r {
        Err(Error::Urdf { element, message }) => (element, message),
        other => panic!("expected a URDF error, got {other:?}"),
    }
}

fn model_err(r: Result<impl std::fmt::Debug, Error>) -> (String, String) {
    match r {
        Err(Error::Model { element, message }) => (element, message),
        other => panic!("expected a model error, got {other:?}"),
    }
}

fn fk_all(model: &Model, q: &[Real]) -> Vec<Se3> {
    let mut data = Data::new(model);
    algo::forward_kinematics_frames(model, &mut data, q);
    data.world_from_frame.clone()
}

/// A random configuration: uniform within the limits, in `[-pi, pi]` where unbounded.
fn random_q(model: &Model, rng: &mut StdRng) -> Vec<Real> {
    (0..model.nq)
        .map(|k| {
            let lo = model.lower[k].max(-std::f64::consts::PI);
            let hi = model.upper[k].min(std::f64::consts::PI);
            if hi > lo {
                rng.gen_range(lo..hi)
            } else {
                lo
            }
        })
        .collect()
}

/// Runs Pinocchio on a URDF file for several configurations, each a list of joint positions by name
/// (joints not listed stay at 0; a continuous joint's (cos, sin) pair is set from its angle), and returns
/// `world_from_frame` of every link (BODY) frame for each. `None` when Python or Pinocchio is missing.
fn pinocchio_link_placements(path: &Path, configurations: &[Vec<(String, Real)>]) -> Option<Vec<HashMap<String, Se3>>> {
    const SCRIPT: &str = r#"
import sys
import numpy as np
try:
    import pinocchio as pin
except ImportError:
    sys.exit(3)
blocks = sys.stdin.read().split("---\n")
model = pin.buildModelFromUrdf(blocks[0].strip())
data = model.createData()
for block in blocks[1:]:
    q = pin.neutral(model)
    for line in block.split("\n"):
        if not line.strip():
            continue
        name, value = line.rsplit(" ", 1)
        j = model.getJointId(name)
        if j >= model.njoints:
            continue
        i, n = model.joints[j].idx_q, model.joints[j].nq
        v = float(value)
        if n == 1:
            q[i] = v
        elif n == 2:
            q[i], q[i + 1] = np.cos(v), np.sin(v)
    pin.framesForwardKinematics(model, data, q)
    for f, frame in enumerate(model.frames):
        if frame.type == pin.FrameType.BODY:
            M = data.oMf[f]
            vals = list(M.translation) + list(M.rotation.reshape(-1))
            print(frame.name, " ".join(repr(float(x)) for x in vals))
    print("---")
"#;
    let child = Command::new("python3")
        .args(["-c", SCRIPT])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn();
    let Ok(mut child) = child else {
        ci::missing("python3 not found: Pinocchio comparison");
        return None;
    };
    let mut input = format!("{}\n", path.display());
    for config in configurations {
        input.push_str("---\n");
        for (name, v) in config {
            input.push_str(&format!("{name} {v:e}\n"));
        }
    }
    child.stdin.take().unwrap().write_all(input.as_bytes()).unwrap();
    let out = child.wait_with_output().unwrap();
    if out.status.code() == Some(3) {
        ci::missing("Pinocchio (pin) is not installed");
        return None;
    }
    assert!(out.status.success(), "pinocchio script failed: {}", String::from_utf8_lossy(&out.stderr));
    let mut all = Vec::new();
    let mut frames = HashMap::new();
    for line in String::from_utf8(out.stdout).unwrap().lines() {
        if line == "---" {
            all.push(std::mem::take(&mut frames));
            continue;
        }
        let mut it = line.split(' ');
        let name = it.next().unwrap().to_string();
        let v: Vec<Real> = it.map(|s| s.parse().unwrap()).collect();
        assert_eq!(v.len(), 12);
        let rot = Mat3::from_row_slice(&v[3..12]);
        frames.insert(name, Se3::new(rot, Vec3::new(v[0], v[1], v[2])));
    }
    assert_eq!(all.len(), configurations.len());
    Some(all)
}

/// Every joint's position `q_joint = mult q[coord] + offset`, by name, for the model's moving joints.
fn joint_values(model: &Model, q: &[Real]) -> Vec<(String, Real)> {
    (1..model.njoints())
        .map(|i| (model.joint_names[i].clone(), model.coord_mult[i] * q[model.coord[i]] + model.coord_offset[i]))
        .collect()
}

/// Compares, at a few seeded random configurations, `base_from_frame` of the frames `names` (every
/// frame when `None`) with Pinocchio's. Returns false when Pinocchio is missing.
fn compare_with_pinocchio(model: &Model, path: &Path, base: &str, names: Option<&[String]>) -> bool {
    let mut rng = StdRng::seed_from_u64(7);
    let names: Vec<String> = match names {
        Some(n) => n.to_vec(),
        None => model.frame_names(),
    };
    let qs: Vec<Vec<Real>> =
        (0..4).map(|trial| if trial == 0 { vec![0.0; model.nq] } else { random_q(model, &mut rng) }).collect();
    let configurations: Vec<_> = qs.iter().map(|q| joint_values(model, q)).collect();
    let Some(pin_all) = pinocchio_link_placements(path, &configurations) else { return false };
    for (q, pin) in qs.iter().zip(&pin_all) {
        let ours = fk_all(model, q);
        let pin_world_from_base = pin[base];
        for name in &names {
            let f = model.frame_index(name).unwrap();
            let expected = pin_world_from_base.inverse() * pin[name.as_str()];
            let got = ours[f];
            let err = (got.rot - expected.rot).abs().max().max((got.trans - expected.trans).abs().max());
            assert!(err < 1e-9, "{}: frame '{name}' at q = {q:?} differs from Pinocchio by {err:e}", model.name);
        }
    }
    true
}

/// The link names on the path from `base` down to `tip` (both included), from the parsed joints.
fn path_links(b: &ModelBuilder, base: &str, tip: &str) -> Vec<String> {
    let parent_of: HashMap<&str, &str> = b.joints.iter().map(|j| (j.child.as_str(), j.parent.as_str())).collect();
    let mut path = vec![tip.to_string()];
    let mut l = tip;
    while l != base {
        l = parent_of[l];
        path.push(l.to_string());
    }
    path
}

/// The number of moving joints on the path from `base` to `tip` (mimic joints included).
fn moving_on_path(b: &ModelBuilder, base: &str, tip: &str) -> usize {
    let path: HashSet<String> = path_links(b, base, tip).into_iter().collect();
    b.joints
        .iter()
        .filter(|j| j.child != base && path.contains(&j.child))
        .filter(|j| matches!(j.kind, JointType::Revolute | JointType::Continuous | JointType::Prismatic))
        .count()
}

fn temp_urdf(name: &str, text: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!("armkit-test-{}-{name}.urdf", std::process::id()));
    std::fs::write(&path, text).unwrap();
    path
}

/// A one-joint robot whose joint element is `joint` (a revolute joint `j2` from `a` to `b` by default).
fn robot_with_joint(joint: &str) -> String {
    format!(r#"<robot name="r"><link name="a"/><link name="b"/>{joint}</robot>"#)
}

const J2_OK: &str = r#"<joint name="j2" type="revolute"><parent link="a"/><child link="b"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#;

// ---------------------------------------------------------------------------------------------------
// Embedded models

#[test]
fn embedded_models_load_with_their_nq_frames_and_end_effector() {
    let expected: [(&str, usize, &str, usize); 5] = [
        ("panda", 7, "panda_hand_tcp", 11),
        ("ur5", 6, "tool0", 9),
        ("iiwa14", 7, "iiwa_link_ee", 10),
        ("planar2r", 2, "tool", 4),
        ("planar3r", 3, "tool", 5),
    ];
    assert_eq!(models::names(), expected.map(|e| e.0));
    for (name, nq, ee, nframes) in expected {
        let model = models::load(name).unwrap();
        assert_eq!(model.nq, nq, "{name}");
        assert_eq!(model.njoints(), nq + 1, "{name}");
        assert_eq!(model.frames[model.end_effector].name, ee, "{name}");
        // one frame per link of the file, in a parents-first order
        let b = parse_urdf(models::urdf(name).unwrap()).unwrap();
        assert_eq!(model.frames.len(), nframes, "{name}");
        let mut names: Vec<String> = model.frame_names();
        let mut links: Vec<String> = b.links.iter().map(|l| l.name.clone()).collect();
        names.sort();
        links.sort();
        assert_eq!(names, links, "{name}");
        assert!(model.total_mass() > 0.0, "{name}");
    }
}

#[test]
fn embedded_end_effectors_at_zero_match_published_positions() {
    // models/README.md: positions at q = 0 from the published parameters
    for (name, frame, p) in [
        ("panda", "panda_hand_tcp", [0.088, 0.0, 0.8226]),
        ("panda", "panda_link8", [0.088, 0.0, 0.926]),
        ("ur5", "tool0", [-0.81725, -0.19145, -0.005491]),
        ("iiwa14", "iiwa_link_ee", [0.0, 0.0, 1.306]),
        ("planar2r", "tool", [1.8, 0.0, 0.0]),
        ("planar3r", "tool", [2.3, 0.0, 0.0]),
    ] {
        let model = models::load(name).unwrap();
        let x = fk_all(&model, &vec![0.0; model.nq])[model.frame_index(frame).unwrap()];
        assert!((x.trans - Vec3::from(p)).norm() < 1e-9, "{name} {frame}: {:?}", x.trans);
    }
}

#[test]
fn unknown_embedded_name_is_unknown_name() {
    assert!(matches!(models::load("pandaa"), Err(Error::UnknownName { kind: "robot", .. })));
    assert!(matches!(models::urdf("nope"), Err(Error::UnknownName { .. })));
}

#[test]
fn from_dh_planar2r_matches_the_urdf() {
    let rows = [DhRow::revolute(1.0, 0.0, 0.0, 0.0), DhRow::revolute(0.8, 0.0, 0.0, 0.0)];
    let dh = models::from_dh("dh2r", &rows, DhConvention::Standard).unwrap();
    let urdf = models::load("planar2r").unwrap();
    assert_eq!(dh.frames[dh.end_effector].name, "link2");
    let mut rng = StdRng::seed_from_u64(3);
    for _ in 0..5 {
        let q = random_q(&urdf, &mut rng);
        let a = fk_all(&dh, &q)[dh.end_effector];
        let b = fk_all(&urdf, &q)[urdf.end_effector];
        assert!(a.approx_eq(&b, 1e-12));
    }
    assert!(matches!(models::from_dh("x", &[], DhConvention::Modified), Err(Error::Model { .. })));
}

#[test]
fn embedded_models_match_pinocchio_on_every_frame() {
    for name in models::names() {
        let text = models::urdf(name).unwrap();
        let path = temp_urdf(name, text);
        let model = models::load(name).unwrap();
        let base = model.frames[0].name.clone();
        let ran = compare_with_pinocchio(&model, &path, &base, None);
        std::fs::remove_file(&path).ok();
        if !ran {
            return;
        }
    }
}

// ---------------------------------------------------------------------------------------------------
// example-robot-data

/// Loads a whole example-robot-data URDF, checks nq and compares every frame with Pinocchio.
fn erd_whole(rel: &str, nq: usize) -> Option<Model> {
    let path = erd_file(rel)?;
    let text = std::fs::read_to_string(&path).unwrap();
    let model = model_from_urdf(&text, None, None).unwrap();
    assert_eq!(model.nq, nq, "{rel}");
    let root = model.frames[0].name.clone();
    compare_with_pinocchio(&model, &path, &root, None);
    Some(model)
}

#[test]
fn erd_panda_fixed_joints_and_mimic_finger() {
    let Some(model) = erd_whole("panda_description/urdf/panda.urdf", 8) else { return };
    assert!(model.has_mimic());
    assert_eq!(model.njoints(), 10);
    let f1 = model.coord_index("panda_finger_joint1").unwrap();
    let j2 = model.joint_names.iter().position(|n| n == "panda_finger_joint2").unwrap();
    assert_eq!((model.coord[j2], model.coord_mult[j2], model.coord_offset[j2]), (f1, 1.0, 0.0));
    assert!(model.frame_index("panda_hand").is_ok());
}

#[test]
fn erd_ur_arms() {
    for rel in [
        "ur_description/urdf/ur5_robot.urdf",
        "ur_description/urdf/ur3_robot.urdf",
        "ur_description/urdf/ur10_robot.urdf",
    ] {
        if let Some(m) = erd_whole(rel, 6) {
            assert!(m.frame_index("tool0").is_ok());
        }
    }
}

#[test]
fn erd_ur5_joint_limited_has_its_limits() {
    let Some(path) = erd_file("ur_description/urdf/ur5_joint_limited_robot.urdf") else { return };
    let model = model_from_urdf(&std::fs::read_to_string(path).unwrap(), None, None).unwrap();
    let k = model.coord_index("shoulder_pan_joint").unwrap();
    assert!((model.upper[k] - std::f64::consts::PI).abs() < 1e-3 && model.lower[k] < 0.0);
}

#[test]
fn erd_other_fixed_base_arms() {
    for (rel, nq) in [
        ("kinova_description/robots/kinova.urdf", 6),
        ("z1_description/urdf/z1.urdf", 7),
        ("so_arm_description/urdf/so100.urdf", 6),
        ("so_arm_description/urdf/so101.urdf", 6),
        ("xarm_description/urdf/xarm7.urdf", 7),
    ] {
        erd_whole(rel, nq);
    }
}

#[test]
fn erd_kinova_continuous_joints_are_unbounded() {
    let Some(model) = erd_whole("kinova_description/robots/kinova.urdf", 6) else { return };
    let text = std::fs::read_to_string(erd_file("kinova_description/robots/kinova.urdf").unwrap()).unwrap();
    let b = parse_urdf(&text).unwrap();
    let mut continuous = 0;
    for j in b.joints.iter().filter(|j| j.kind == JointType::Continuous) {
        let k = model.coord_index(&j.name).unwrap();
        assert!(model.lower[k] == Real::NEG_INFINITY && model.upper[k] == Real::INFINITY);
        assert!(!model.is_bounded(k));
        continuous += 1;
    }
    assert_eq!(continuous, 3);
}

/// Chain extraction on a big tree: nq = the moving joints on the path; the path's links match Pinocchio.
fn erd_chain(rel: &str, base: &str, tip: &str) {
    let Some(path) = erd_file(rel) else { return };
    erd_chain_text(&std::fs::read_to_string(&path).unwrap(), &path, base, tip);
}

fn erd_chain_text(text: &str, path: &Path, base: &str, tip: &str) {
    let rel = path.display();
    let b = parse_urdf(text).unwrap();
    let model = b.build_chain(Some(base), Some(tip)).unwrap();
    let expected_nq = moving_on_path(&b, base, tip);
    assert!(expected_nq >= 6, "{rel}: the test chain should be an arm");
    assert_eq!(model.nq, expected_nq, "{rel} {base} -> {tip}");
    assert_eq!(model.frames[model.end_effector].name, tip);
    assert_eq!(model.frames[0].name, base);
    let links = path_links(&b, base, tip);
    compare_with_pinocchio(&model, path, base, Some(&links));
    // the whole tree loads too (more coordinates)
    let whole = b.build().unwrap();
    assert!(whole.nq > model.nq);
}

#[test]
fn erd_tiago_arm_chain() {
    let rel = "tiago_description/robots/tiago.urdf";
    let Some(path) = erd_file(rel) else { return };
    let text = std::fs::read_to_string(&path).unwrap();
    // tiago.urdf gives its 1 mg antenna links an indefinite inertia (|ixy| > ixx, eigenvalue -3.5e-8 kg m^2):
    // below model::builder::INERTIA_SLACK, so the file loads as it is (a real robot file must load)
    let whole = model_from_urdf(&text, None, None).unwrap();
    assert!(whole.frame_index("base_antenna_left_link").is_ok());
    // the same tensor scaled to a real link's size is rejected
    let bad = r#"<inertia ixx="0.00000002371" ixy="0.00000006119" ixz="0.00000001179" iyy="0.00000002833" iyz="0.00000000774" izz="0.00000003849"/>"#;
    assert_eq!(text.matches(bad).count(), 2, "the left and right antennas");
    let scaled = text.replace(
        bad,
        r#"<inertia ixx="0.02371" ixy="0.06119" ixz="0.01179" iyy="0.02833" iyz="0.00774" izz="0.03849"/>"#,
    );
    let (element, message) = model_err(model_from_urdf(&scaled, None, None));
    assert!(element.contains("base_antenna_left_link") && message.contains("positive semi-definite"));
    let fixed = text.clone();
    erd_chain_text(&fixed, &path, "base_footprint", "arm_tool_link");
}

#[test]
fn erd_talos_left_arm_chain() {
    erd_chain("talos_data/robots/talos_reduced.urdf", "base_link", "arm_left_7_link");
    erd_chain("talos_data/robots/talos_full_v2.urdf", "torso_2_link", "gripper_right_base_link");
}

#[test]
fn erd_baxter_arm_chain() {
    erd_chain("baxter_description/urdf/baxter.urdf", "base", "left_gripper");
}

// ---------------------------------------------------------------------------------------------------
// Chain extraction

#[test]
fn panda_chain_link0_to_tcp_has_seven_coordinates() {
    let text = models::urdf("panda").unwrap();
    let chain = model_from_urdf(text, Some("panda_link0"), Some("panda_hand_tcp")).unwrap();
    assert_eq!(chain.nq, 7);
    assert_eq!(chain.frames[chain.end_effector].name, "panda_hand_tcp");
    // a sub-chain: joints 3..5 move, the rest are locked at their neutral positions
    let sub = model_from_urdf(text, Some("panda_link2"), Some("panda_link5")).unwrap();
    assert_eq!(sub.nq, 3);
    assert_eq!(sub.coord_names, ["panda_joint3", "panda_joint4", "panda_joint5"]);
    assert!(sub.frame_index("panda_link1").is_err(), "links above the base are dropped");
    // ERD panda: the mimic finger is off the arm chain
    if let Some(path) = erd_file("panda_description/urdf/panda.urdf") {
        let erd = std::fs::read_to_string(path).unwrap();
        let m = model_from_urdf(&erd, Some("panda_link0"), Some("panda_hand")).unwrap();
        assert_eq!((m.nq, m.njoints()), (7, 8));
    }
}

#[test]
fn base_not_an_ancestor_of_tip_is_an_error() {
    let text = models::urdf("panda").unwrap();
    let (element, message) = model_err(model_from_urdf(text, Some("panda_link5"), Some("panda_link2")));
    assert!(element.contains("panda_link2") && message.contains("panda_link5"), "{element}: {message}");
}

#[test]
fn unknown_base_or_tip_is_unknown_name() {
    let text = models::urdf("ur5").unwrap();
    assert!(matches!(model_from_urdf(text, Some("nope"), None), Err(Error::UnknownName { kind: "link", .. })));
    assert!(matches!(model_from_urdf(text, None, Some("tool1")), Err(Error::UnknownName { kind: "link", .. })));
}

// ---------------------------------------------------------------------------------------------------
// Parsing details

#[test]
fn axis_defaults_to_x() {
    let m = model_from_urdf(&robot_with_joint(J2_OK), None, None).unwrap();
    assert_eq!(m.kinds[1], armkit::model::JointKind::Revolute { axis: Vec3::x() });
}

#[test]
fn axis_is_normalised() {
    let j = J2_OK.replace("<limit", r#"<axis xyz="0 0 -2"/><limit"#);
    let m = model_from_urdf(&robot_with_joint(&j), None, None).unwrap();
    assert_eq!(m.kinds[1], armkit::model::JointKind::Revolute { axis: -Vec3::z() });
}

#[test]
fn limits_effort_velocity_dynamics_are_read() {
    let j = r#"<joint name="j2" type="prismatic"><parent link="a"/><child link="b"/>
        <limit lower="-0.25" upper="0.5e0" effort="12" velocity="3"/><dynamics damping="0.5" friction="0.1"/></joint>"#;
    let m = model_from_urdf(&robot_with_joint(j), None, None).unwrap();
    assert_eq!((m.lower[0], m.upper[0], m.effort_limits[0], m.velocity_limits[0]), (-0.25, 0.5, 12.0, 3.0));
    assert_eq!((m.damping[0], m.friction[0]), (0.5, 0.1));
    assert!(matches!(m.kinds[1], armkit::model::JointKind::Prismatic { .. }));
}

#[test]
fn missing_lower_upper_default_to_zero() {
    let j = r#"<joint name="j2" type="revolute"><parent link="a"/><child link="b"/><limit effort="1" velocity="2"/></joint>"#;
    let m = model_from_urdf(&robot_with_joint(j), None, None).unwrap();
    assert_eq!((m.lower[0], m.upper[0]), (0.0, 0.0));
    let j = r#"<joint name="j2" type="revolute"><parent link="a"/><child link="b"/><limit upper="1"/></joint>"#;
    let m = model_from_urdf(&robot_with_joint(j), None, None).unwrap();
    assert_eq!(
        (m.lower[0], m.upper[0], m.effort_limits[0], m.velocity_limits[0]),
        (0.0, 1.0, Real::INFINITY, Real::INFINITY)
    );
}

#[test]
fn continuous_joints_have_infinite_limits() {
    for limit in ["", r#"<limit lower="-1" upper="1" effort="5" velocity="2"/>"#] {
        let j = format!(r#"<joint name="j2" type="continuous"><parent link="a"/><child link="b"/>{limit}</joint>"#);
        let m = model_from_urdf(&robot_with_joint(&j), None, None).unwrap();
        assert_eq!((m.lower[0], m.upper[0]), (Real::NEG_INFINITY, Real::INFINITY));
        assert!(!m.is_bounded(0));
    }
}

#[test]
fn mimic_defaults_and_values() {
    let text = r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/><link name="d"/>
      <joint name="j1" type="continuous"><parent link="a"/><child link="b"/></joint>
      <joint name="j2" type="continuous"><parent link="b"/><child link="c"/><mimic joint="j1"/></joint>
      <joint name="j3" type="continuous"><parent link="c"/><child link="d"/><mimic joint="j2" multiplier="-2" offset="0.5"/></joint>
    </robot>"#;
    let m = model_from_urdf(text, None, None).unwrap();
    assert_eq!((m.nq, m.njoints()), (1, 4));
    assert_eq!((m.coord_mult[2], m.coord_offset[2]), (1.0, 0.0));
    assert_eq!((m.coord_mult[3], m.coord_offset[3]), (-2.0, 0.5));
}

#[test]
fn visual_meshes_are_kept_collision_meshes_are_not() {
    let text = r#"<robot name="r"><material name="blue"><color rgba="0 0 1 1"/></material>
      <link name="a">
        <visual><origin xyz="0 0 1"/><geometry><mesh filename="package://r/a.dae" scale="1 1 1"/></geometry><material name="blue"/></visual>
        <visual><geometry><box size="1 1 1"/></geometry></visual>
        <visual><geometry><mesh filename="a2.stl"/></geometry></visual>
        <collision><geometry><mesh filename="a_collision.stl"/></geometry></collision>
      </link>
      <gazebo reference="a"><material>Gazebo/Blue</material></gazebo>
      <transmission name="t"><type>transmission_interface/SimpleTransmission</type><joint name="x"/></transmission>
      <unknown_element><link name="not_a_link"/></unknown_element>
    </robot>"#;
    let m = model_from_urdf(text, None, None).unwrap();
    assert_eq!(m.frames.len(), 1);
    assert_eq!(m.frames[0].meshes, ["package://r/a.dae", "a2.stl"]);
}

#[test]
fn inertial_with_origin_and_rpy_merges_correctly() {
    // Body of joint j: link b (inertial at xyz (0.1 0 0), rpy (0 0 pi/2), m = 2, diag(1, 2, 3)) and,
    // through a fixed joint at xyz (0 0 0.5) rpy (pi/2 0 0), link c (inertial at (0 0.2 0), m = 1,
    // diag(0.1, 0.2, 0.3)). A massless world link a.
    let text = r#"<robot name="r">
      <link name="a"/>
      <link name="b"><inertial><origin xyz="0.1 0 0" rpy="0 0 1.5707963267948966"/><mass value="2"/>
        <inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/></inertial></link>
      <link name="c"><inertial><origin xyz="0 0.2 0"/><mass value="1"/>
        <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/></inertial></link>
      <joint name="j" type="continuous"><origin xyz="1 2 3" rpy="0.3 0.2 0.1"/><parent link="a"/><child link="b"/></joint>
      <joint name="f" type="fixed"><origin xyz="0 0 0.5" rpy="1.5707963267948966 0 0"/><parent link="b"/><child link="c"/></joint>
    </robot>"#;
    let m = model_from_urdf(text, None, None).unwrap();
    assert_eq!(m.njoints(), 2);
    let body = &m.inertias[1];
    // hand computation in the joint frame (= link b's frame):
    // c_b = (0.1, 0, 0); c_c = Rx(pi/2) (0, 0.2, 0) + (0, 0, 0.5) = (0, 0, 0.7)
    // com = (2 c_b + 1 c_c) / 3 = (0.2/3, 0, 0.7/3)
    assert!((body.mass - 3.0).abs() < 1e-12);
    let com = body.com();
    assert!((com - Vec3::new(0.2 / 3.0, 0.0, 0.7 / 3.0)).norm() < 1e-12, "{com:?}");
    // rotated inertias: Rz(pi/2) diag(1,2,3) Rz^T = diag(2,1,3); Rx(pi/2) diag(.1,.2,.3) Rx^T = diag(.1,.3,.2)
    // then the parallel-axis theorem about the com: I += m (|d|^2 1 - d d^T), d = c_i - com
    let parallel = |m: Real, d: Vec3| (Mat3::identity() * d.norm_squared() - d * d.transpose()) * m;
    let c = Vec3::new(0.2 / 3.0, 0.0, 0.7 / 3.0);
    let expected = Mat3::from_diagonal(&Vec3::new(2.0, 1.0, 3.0))
        + Mat3::from_diagonal(&Vec3::new(0.1, 0.3, 0.2))
        + parallel(2.0, Vec3::new(0.1, 0.0, 0.0) - c)
        + parallel(1.0, Vec3::new(0.0, 0.0, 0.7) - c);
    assert!((body.inertia_about_com() - expected).abs().max() < 1e-12);
    // the joint frame sits at the origin of j
    let origin = Se3::from_xyz_rpy(Vec3::new(1.0, 2.0, 3.0), Vec3::new(0.3, 0.2, 0.1));
    assert!(m.parent_from_joint[1].approx_eq(&origin, 1e-15));
    assert!((m.parent_from_joint[1].rot - rpy_to_matrix(0.3, 0.2, 0.1)).abs().max() < 1e-15);
    // total mass and centre of mass against Pinocchio when available
    let path = temp_urdf("inertial", text);
    pinocchio_mass_and_com(&path, 3.0, m.parent_from_joint[1].act_point(&com));
    std::fs::remove_file(path).ok();
}

fn pinocchio_mass_and_com(path: &Path, mass: Real, com_world: Vec3) {
    let script = format!(
        "import sys\ntry:\n import pinocchio as pin\nexcept ImportError:\n sys.exit(3)\n\
         m = pin.buildModelFromUrdf({:?})\nd = m.createData()\nc = pin.centerOfMass(m, d, pin.neutral(m))\n\
         print(pin.computeTotalMass(m), *c)",
        path.display().to_string()
    );
    let Ok(out) = Command::new("python3").args(["-c", &script]).output() else {
        return ci::missing("python3 not found: Pinocchio comparison");
    };
    if !out.status.success() {
        return ci::missing(&format!("Pinocchio comparison ({})", String::from_utf8_lossy(&out.stderr)));
    }
    let v: Vec<Real> = String::from_utf8(out.stdout).unwrap().split_whitespace().map(|s| s.parse().unwrap()).collect();
    assert!((v[0] - mass).abs() < 1e-12);
    assert!((Vec3::new(v[1], v[2], v[3]) - com_world).norm() < 1e-12);
}

// ---------------------------------------------------------------------------------------------------
// Bad input: one test per case

#[test]
fn malformed_xml_reports_the_line() {
    let (element, message) = urdf_err(parse_urdf("<robot name=\"r\">\n<link name=\"a\">\n</robot>"));
    assert!(element.starts_with("line 3"), "{element}: {message}");
    assert!(message.contains("malformed XML"));
    let (element, _) = urdf_err(parse_urdf(""));
    assert!(element.starts_with("line 1"));
}

#[test]
fn bad_number_names_the_element_and_attribute() {
    let j = J2_OK.replace("<limit", r#"<origin xyz="a b c"/><limit"#);
    let (element, message) = urdf_err(parse_urdf(&robot_with_joint(&j)));
    assert!(element.contains("joint 'j2' <origin xyz>"), "{element}");
    assert!(message.contains("expected 3") && message.contains("got 'a b c'"), "{message}");
}

#[test]
fn wrong_count_of_numbers() {
    let j = J2_OK.replace("<limit", r#"<origin rpy="0 0"/><limit"#);
    let (element, message) = urdf_err(parse_urdf(&robot_with_joint(&j)));
    assert!(element.contains("<origin rpy>") && message.contains("got '0 0'"), "{element}: {message}");
}

#[test]
fn nan_is_rejected() {
    let j = J2_OK.replace(r#"upper="1""#, r#"upper="NaN""#);
    let (element, _) = urdf_err(parse_urdf(&robot_with_joint(&j)));
    assert!(element.contains("joint 'j2' <limit upper>"), "{element}");
}

#[test]
fn infinity_is_rejected() {
    for v in ["inf", "-infinity", "1e999"] {
        let text = format!(
            r#"<robot name="r"><link name="a"><inertial><mass value="{v}"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>"#
        );
        let (element, _) = urdf_err(parse_urdf(&text));
        assert!(element.contains("link 'a' <inertial> <mass value>"), "{element}");
    }
}

#[test]
fn text_instead_of_number_is_rejected() {
    let text = r#"<robot name="r"><link name="a"><inertial><mass value="1"/><inertia ixx="one" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>"#;
    let (element, message) = urdf_err(parse_urdf(text));
    assert!(element.contains("<inertia ixx>") && message.contains("'one'"), "{element}: {message}");
}

#[test]
fn unknown_joint_type() {
    let j = J2_OK.replace("revolute", "spherical");
    let (element, message) = urdf_err(parse_urdf(&robot_with_joint(&j)));
    assert!(element.contains("joint 'j2'") && message.contains("unknown joint type 'spherical'"));
}

#[test]
fn missing_joint_type() {
    let j = J2_OK.replace(r#" type="revolute""#, "");
    let (_, message) = urdf_err(parse_urdf(&robot_with_joint(&j)));
    assert!(message.contains("no type"));
}

#[test]
fn missing_parent() {
    let j = J2_OK.replace(r#"<parent link="a"/>"#, "");
    let (element, message) = urdf_err(parse_urdf(&robot_with_joint(&j)));
    assert!(element.contains("joint 'j2'") && message.contains("<parent>"), "{element}: {message}");
}

#[test]
fn missing_child() {
    let j = J2_OK.replace(r#"<child link="b"/>"#, "");
    let (_, message) = urdf_err(parse_urdf(&robot_with_joint(&j)));
    assert!(message.contains("<child>"));
}

#[test]
fn parent_without_link_attribute() {
    let j = J2_OK.replace(r#"<parent link="a"/>"#, "<parent/>");
    let (element, message) = urdf_err(parse_urdf(&robot_with_joint(&j)));
    assert!(element.contains("<parent>") && message.contains("no link attribute"));
}

#[test]
fn joint_names_an_undeclared_link() {
    let j = J2_OK.replace(r#"<child link="b"/>"#, r#"<child link="bb"/>"#);
    let (element, message) = urdf_err(parse_urdf(&robot_with_joint(&j)));
    assert!(element.contains("<child link>") && message.contains("'bb'") && message.contains("known: b"));
}

#[test]
fn wrong_root_element() {
    let (element, message) = urdf_err(parse_urdf(r#"<model name="r"><link name="a"/></model>"#));
    assert!(element.contains("root element") && message.contains("<model>"));
}

#[test]
fn missing_robot_name() {
    let (element, _) = urdf_err(parse_urdf(r#"<robot><link name="a"/></robot>"#));
    assert!(element.contains("<robot>"));
}

#[test]
fn missing_link_name() {
    let (element, message) = urdf_err(parse_urdf(r#"<robot name="r"><link/></robot>"#));
    assert!(element.contains("<link>") && message.contains("no name"));
    let (_, message) = urdf_err(parse_urdf(r#"<robot name="r"><link name=""/></robot>"#));
    assert!(message.contains("empty name"));
}

#[test]
fn missing_joint_name() {
    let j = J2_OK.replace(r#"name="j2" "#, "");
    let (element, _) = urdf_err(parse_urdf(&robot_with_joint(&j)));
    assert!(element.contains("<joint>"));
}

#[test]
fn duplicate_link_name() {
    let (element, message) = urdf_err(parse_urdf("<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"a\"/></robot>"));
    assert!(element.starts_with("line 3") && element.contains("link 'a'") && message.contains("first at line 2"));
}

#[test]
fn duplicate_joint_name() {
    let text = r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
      <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>
      <joint name="j" type="fixed"><parent link="b"/><child link="c"/></joint></robot>"#;
    let (element, message) = urdf_err(parse_urdf(text));
    assert!(element.contains("joint 'j'") && message.contains("twice"));
}

#[test]
fn robot_with_zero_links() {
    let (element, message) = urdf_err(parse_urdf(r#"<robot name="r"><material name="m"/></robot>"#));
    assert!(element.contains("robot 'r'") && message.contains("no <link>"));
}

#[test]
fn revolute_without_limit() {
    let j = r#"<joint name="j2" type="revolute"><parent link="a"/><child link="b"/></joint>"#;
    let (element, message) = urdf_err(parse_urdf(&robot_with_joint(j)));
    assert!(element.contains("joint 'j2'") && message.contains("no <limit>"));
}

#[test]
fn prismatic_without_limit() {
    let j = r#"<joint name="j2" type="prismatic"><parent link="a"/><child link="b"/></joint>"#;
    let (_, message) = urdf_err(parse_urdf(&robot_with_joint(j)));
    assert!(message.contains("prismatic") && message.contains("no <limit>"));
}

#[test]
fn inertial_without_mass() {
    let text = r#"<robot name="r"><link name="a"><inertial><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>"#;
    let (element, message) = urdf_err(parse_urdf(text));
    assert!(element.contains("link 'a' <inertial>") && message.contains("no <mass>"));
}

#[test]
fn inertia_without_attribute() {
    let text = r#"<robot name="r"><link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>"#;
    let (_, message) = urdf_err(parse_urdf(text));
    assert!(message.contains("no ixz attribute"));
}

#[test]
fn mimic_without_joint_attribute() {
    let j = J2_OK.replace("<limit", "<mimic multiplier=\"2\"/><limit");
    let (element, _) = urdf_err(parse_urdf(&robot_with_joint(&j)));
    assert!(element.contains("<mimic>"));
}

#[test]
fn mimic_of_unknown_joint() {
    let j = J2_OK.replace("<limit", "<mimic joint=\"nope\"/><limit");
    let (_, message) = model_err(model_from_urdf(&robot_with_joint(&j), None, None));
    assert!(message.contains("'nope'"));
}

#[test]
fn mimic_cycle() {
    let text = r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
      <joint name="j1" type="continuous"><parent link="a"/><child link="b"/><mimic joint="j2"/></joint>
      <joint name="j2" type="continuous"><parent link="b"/><child link="c"/><mimic joint="j1"/></joint></robot>"#;
    let (_, message) = model_err(model_from_urdf(text, None, None));
    assert!(message.contains("cycle"));
}

#[test]
fn lower_above_upper() {
    let j = J2_OK.replace(r#"lower="-1""#, r#"lower="2""#);
    model_err(model_from_urdf(&robot_with_joint(&j), None, None));
}

#[test]
fn negative_mass() {
    let text = r#"<robot name="r"><link name="a"><inertial><mass value="-1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>"#;
    model_err(model_from_urdf(text, None, None));
}

#[test]
fn zero_axis() {
    let j = J2_OK.replace("<limit", r#"<axis xyz="0 0 0"/><limit"#);
    let (_, message) = model_err(model_from_urdf(&robot_with_joint(&j), None, None));
    assert!(message.contains("axis"));
}

#[test]
fn joint_cycle() {
    let text = r#"<robot name="r"><link name="w"/><link name="a"/><link name="b"/>
      <joint name="j0" type="fixed"><parent link="w"/><child link="a"/></joint>
      <joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>
      <joint name="j2" type="fixed"><parent link="b"/><child link="a"/></joint></robot>"#;
    model_err(model_from_urdf(text, None, None));
    let pure = r#"<robot name="r"><link name="a"/><link name="b"/>
      <joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>
      <joint name="j2" type="fixed"><parent link="b"/><child link="a"/></joint></robot>"#;
    let (_, message) = model_err(model_from_urdf(pure, None, None));
    assert!(message.contains("cycle"));
}

#[test]
fn two_root_links() {
    let (_, message) =
        model_err(model_from_urdf(r#"<robot name="r"><link name="a"/><link name="b"/></robot>"#, None, None));
    assert!(message.contains("2 root links"));
}

#[test]
fn joint_is_its_own_parent() {
    let j = J2_OK.replace(r#"<child link="b"/>"#, r#"<child link="a"/>"#);
    model_err(model_from_urdf(&robot_with_joint(&j), None, None));
}

#[test]
fn floating_and_planar_joints_are_unsupported() {
    for kind in ["floating", "planar"] {
        let j = format!(r#"<joint name="j2" type="{kind}"><parent link="a"/><child link="b"/></joint>"#);
        assert!(matches!(model_from_urdf(&robot_with_joint(&j), None, None), Err(Error::Unsupported(_))));
    }
}

// ---------------------------------------------------------------------------------------------------
// Hostile input

#[test]
fn dtd_and_entity_expansion_are_rejected() {
    let laughs = r#"<?xml version="1.0"?><!DOCTYPE lolz [<!ENTITY lol "lol"><!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
      <!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">]>
      <robot name="&lol3;"><link name="a"/></robot>"#;
    urdf_err(parse_urdf(laughs));
    let external =
        r#"<!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/passwd">]><robot name="&x;"><link name="a"/></robot>"#;
    urdf_err(parse_urdf(external));
}

#[test]
fn deep_nesting_is_rejected_before_parsing() {
    // the XML parser recurses once per level: 200 000 levels overflowed the stack before the pre-check
    let depth = 200_000;
    let text = format!(r#"<robot name="r"><link name="a"/>{}{}</robot>"#, "<x>".repeat(depth), "</x>".repeat(depth));
    let (element, message) = urdf_err(parse_urdf(&text));
    assert!(element == "line 1" && message.contains("nest deeper"), "{element}: {message}");
    let inside_link = format!("<robot name=\"r\">\n<link name=\"a\">{}</link></robot>", "<visual>".repeat(depth));
    let (element, _) = urdf_err(parse_urdf(&inside_link));
    assert_eq!(element, "line 2");
}

#[test]
fn nesting_up_to_the_limit_parses_on_a_small_stack() {
    // MAX_NESTING levels (the robot element included), with comments, CDATA, quotes and self-closing
    // tags that the pre-check must not count, on a 512 KiB thread stack
    let inner = armkit::io::urdf::MAX_NESTING - 1;
    let text = format!(
        r#"<robot name="r"><!-- <a><b> --><link name="a"><![CDATA[<c><d>]]></link><?pi <e>?>{}<y q=">" r='/>'/>{}</robot>"#,
        "<x>".repeat(inner),
        "</x>".repeat(inner)
    );
    let handle = std::thread::Builder::new()
        .stack_size(512 * 1024)
        .spawn(move || model_from_urdf(&text, None, None).map(|m| m.frames.len()))
        .unwrap();
    assert_eq!(handle.join().unwrap(), Ok(1));
}

/// A chain of `n` continuous joints; with `mimic`, joint k mimics joint k-1.
fn long_chain(n: usize, mimic: bool) -> String {
    let mut s = String::from(r#"<robot name="long"><link name="l0"/>"#);
    for k in 1..=n {
        let m = if mimic && k > 1 { format!(r#"<mimic joint="j{}" multiplier="1"/>"#, k - 1) } else { String::new() };
        s.push_str(&format!(
            r#"<link name="l{k}"/><joint name="j{k}" type="continuous"><origin xyz="0 0 0.001"/><axis xyz="0 0 1"/><parent link="l{}"/><child link="l{k}"/>{m}</joint>"#,
            k - 1
        ));
    }
    s.push_str("</robot>");
    s
}

#[test]
fn big_documents_load() {
    // 20 000 joints deep (a linear-time builder handles this in milliseconds)
    let n = 20_000;
    let m = model_from_urdf(&long_chain(n, false), None, None).unwrap();
    assert_eq!((m.nq, m.frames.len()), (n, n + 1));
    assert_eq!(m.frames[m.end_effector].name, format!("l{n}"));
    let chain = model_from_urdf(&long_chain(n, false), Some("l100"), Some("l200")).unwrap();
    assert_eq!(chain.nq, 100);
}

#[test]
fn regression_long_mimic_chain_resolves_in_linear_time() {
    // each joint mimics the previous one: the old resolution walked every chain from its start (n^2 / 2 steps)
    let n = 20_000;
    let m = model_from_urdf(&long_chain(n, true), None, None).unwrap();
    assert_eq!((m.nq, m.njoints()), (1, n + 1));
    assert!(m.coord.iter().skip(1).all(|&c| c == 0));
}

#[test]
fn regression_base_below_the_master_of_a_mimic_joint() {
    // base = l1: j1 (above the base) is dropped, j2 mimics it; this panicked ("a moving mimic joint has a
    // moving master"). Now j1 is locked at its neutral position and j2 with it.
    let text = r#"<robot name="r"><link name="l0"/><link name="l1"/><link name="l2"/><link name="l3"/>
      <joint name="j1" type="revolute"><parent link="l0"/><child link="l1"/><limit lower="0.5" upper="1.5"/></joint>
      <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><limit lower="-3" upper="3"/><mimic joint="j1" multiplier="2"/></joint>
      <joint name="j3" type="continuous"><parent link="l2"/><child link="l3"/></joint></robot>"#;
    let m = model_from_urdf(text, Some("l1"), None).unwrap();
    assert_eq!(m.coord_names, ["j3"]);
    // j2 locked at 2 * neutral(j1) = 2 * 1.0 about x
    let l2 = fk_all(&m, &[0.0])[m.frame_index("l2").unwrap()];
    assert!(l2.approx_eq(&Se3::from_xyz_rpy(Vec3::zeros(), Vec3::new(2.0, 0.0, 0.0)), 1e-12));
}

#[test]
fn long_attribute_values_are_clipped_in_messages() {
    let j = J2_OK.replace("<limit", &format!(r#"<origin xyz="{}"/><limit"#, "9".repeat(100_000)));
    let (_, message) = urdf_err(parse_urdf(&robot_with_joint(&j)));
    assert!(message.len() < 120, "{}", message.len());
}

#[test]
fn every_erd_urdf_loads_or_gives_a_typed_error() {
    let Some(dir) = erd_dir() else { return ci::missing("example-robot-data not found") };
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "urdf") {
                files.push(p);
            }
        }
    }
    files.sort();
    let mut loaded = 0;
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        match model_from_urdf(&text, None, None) {
            Ok(m) => {
                loaded += 1;
                assert!(m.frames.len() > m.nq, "{}", f.display());
            }
            Err(e) => eprintln!("{}: {e}", f.strip_prefix(dir).unwrap().display()),
        }
    }
    eprintln!("{loaded} of {} example-robot-data URDFs load", files.len());
    assert!(loaded >= 20);
}

#[test]
fn indefinite_inertia_is_rejected() {
    // eigenvalues of [[1, 2, 0], [2, 1, 0], [0, 0, 1]] are 3, 1, -1
    let text = r#"<robot name="r"><link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>"#;
    let (element, message) = model_err(model_from_urdf(text, None, None));
    assert!(element.contains("link 'a'") && message.contains("positive semi-definite"), "{element}: {message}");
}
