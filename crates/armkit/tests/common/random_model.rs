//! Seeded random trees (chains, branched trees with prismatic, fixed and mimic joints) and the models the
//! dynamics identities run on (the random trees, the embedded robots, example-robot-data's Panda and UR5).

use armkit::math::{DMat, Mat3, Real, Vec3};
use armkit::model::{InertialSpec, JointSpec, JointType, LinkSpec, ModelBuilder};
use armkit::spatial::rotation::rpy_to_matrix;
use armkit::spatial::Se3;
use armkit::Model;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

#[path = "../ci/mod.rs"]
mod ci;

pub fn rand_vec3(rng: &mut StdRng, s: Real) -> Vec3 {
    Vec3::new(rng.gen_range(-s..s), rng.gen_range(-s..s), rng.gen_range(-s..s))
}

pub fn rand_q(rng: &mut StdRng, n: usize, s: Real) -> Vec<Real> {
    (0..n).map(|_| rng.gen_range(-s..s)).collect()
}

pub fn max_abs(m: &DMat) -> Real {
    m.abs().max()
}

/// A random inertial: positive mass, off-centre and rotated, principal moments obeying the triangle
/// inequality.
pub fn rand_inertial(rng: &mut StdRng) -> InertialSpec {
    let r = rpy_to_matrix(rng.gen_range(-3.0..3.0), rng.gen_range(-1.5..1.5), rng.gen_range(-3.0..3.0));
    let (a, b) = (rng.gen_range(0.01..0.1), rng.gen_range(0.01..0.1));
    let c = rng.gen_range((a - b as Real).abs() + 0.005..a + b);
    let d = Mat3::from_diagonal(&Vec3::new(a, b, c));
    InertialSpec {
        mass: rng.gen_range(0.3..3.0),
        origin: Se3::from_xyz_rpy(rand_vec3(rng, 0.2), rand_vec3(rng, 3.0)),
        inertia: r * d * r.transpose(),
    }
}

#[derive(Clone, Copy)]
pub struct Shape {
    pub moving: usize,
    pub branched: bool,
    pub prismatic: bool,
    pub fixed: bool,
    pub mimic: bool,
}

/// A seeded random tree: random placements and axes, off-centre rotated inertials, armature, and
/// optionally branches, prismatic joints, fixed joints (merged by the builder) and mimic joints.
pub fn random_builder(seed: u64, shape: Shape) -> ModelBuilder {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut b = ModelBuilder::new(&format!("random{seed}"));
    b.add_link(LinkSpec { name: "base".into(), ..Default::default() });
    let mut links = vec!["base".to_string()];
    let mut moving: Vec<String> = Vec::new();
    let mut k = 0;
    while moving.len() < shape.moving {
        let parent = if shape.branched && links.len() > 2 {
            links[rng.gen_range(1..links.len())].clone()
        } else {
            links.last().unwrap().clone()
        };
        let name = format!("link{k}");
        b.add_link(LinkSpec { name: name.clone(), inertial: Some(rand_inertial(&mut rng)), meshes: vec![] });
        let origin = Se3::from_xyz_rpy(rand_vec3(&mut rng, 0.4), rand_vec3(&mut rng, 3.0));
        let fixed = shape.fixed && k % 4 == 3;
        let kind = if fixed {
            JointType::Fixed
        } else if shape.prismatic && k % 3 == 1 {
            JointType::Prismatic
        } else {
            JointType::Revolute
        };
        let mut j = JointSpec::new(&format!("joint{k}"), kind, &parent, &name, origin);
        j.axis = rand_vec3(&mut rng, 1.0);
        if rng.gen_bool(0.5) {
            j.armature = rng.gen_range(0.0..0.2);
        }
        if shape.mimic && !fixed && moving.len() >= 2 && moving.len().is_multiple_of(2) {
            let master = moving[rng.gen_range(0..moving.len())].clone();
            j.mimic = Some((master, rng.gen_range(-1.5..1.5), rng.gen_range(-0.5..0.5)));
        }
        if !fixed {
            moving.push(j.name.clone());
        }
        b.add_joint(j);
        links.push(name);
        k += 1;
    }
    b.add_link(LinkSpec { name: "tool".into(), ..Default::default() });
    let last = links.last().unwrap().clone();
    b.add_joint(JointSpec::new(
        "tool_joint",
        JointType::Fixed,
        &last,
        "tool",
        Se3::from_xyz_rpy(Vec3::new(0.1, 0.05, 0.2), Vec3::new(0.3, 0.2, 0.1)),
    ));
    b
}

/// The same tree with every `<mimic>` removed (each joint independent).
pub fn without_mimic(b: &ModelBuilder) -> ModelBuilder {
    let mut b = b.clone();
    for j in &mut b.joints {
        j.mimic = None;
    }
    b
}

pub const CHAIN: Shape = Shape { moving: 7, branched: false, prismatic: false, fixed: false, mimic: false };
pub const TREE: Shape = Shape { moving: 8, branched: true, prismatic: true, fixed: true, mimic: false };
pub const MIMIC: Shape = Shape { moving: 8, branched: true, prismatic: true, fixed: true, mimic: true };

/// The models every identity runs on: random trees (with and without mimic), and the embedded robots.
pub fn test_models() -> Vec<Model> {
    let mut models = Vec::new();
    for (seed, shape) in [(1, CHAIN), (2, CHAIN), (3, TREE), (4, TREE), (5, MIMIC), (6, MIMIC)] {
        models.push(random_builder(seed, shape).build().unwrap());
    }
    for name in armkit::models::names() {
        let m = armkit::models::load(name).unwrap();
        if m.total_mass() > 0.0 {
            models.push(m);
        }
    }
    models.extend(erd_models());
    models
}

/// example-robot-data's panda.urdf (fixed joints, a mimic finger) and ur5_robot.urdf, when the Python
/// package is installed (found through `python3`); none otherwise, which fails under CI (`ci::missing`).
pub fn erd_models() -> Vec<Model> {
    let Ok(out) = std::process::Command::new("python3")
        .args(["-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"])
        .output()
    else {
        ci::missing("python3 not found: the example-robot-data models");
        return Vec::new();
    };
    let purelib = String::from_utf8_lossy(&out.stdout).trim().to_string();
    let robots = std::path::Path::new(&purelib).join("cmeel.prefix/share/example-robot-data/robots");
    ["panda_description/urdf/panda.urdf", "ur_description/urdf/ur5_robot.urdf"]
        .iter()
        .filter_map(|rel| match std::fs::read_to_string(robots.join(rel)) {
            Ok(xml) => Some(xml),
            Err(e) => {
                ci::missing(&format!("example-robot-data file {rel} ({e})"));
                None
            }
        })
        .map(|xml| armkit::io::urdf::model_from_urdf(&xml, None, None).unwrap())
        .collect()
}
