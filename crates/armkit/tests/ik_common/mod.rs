//! Reference arms for the IK tests and the IK protocol example, built from published DH tables.
#![allow(dead_code)]

use armkit::model::dh::builder_from_dh;
use armkit::model::{DhConvention, DhRow, Model};
use armkit::spatial::Se3;
use std::f64::consts::{FRAC_PI_2, PI};

fn row(a: f64, alpha: f64, d: f64, limits: Option<(f64, f64)>) -> DhRow {
    DhRow { limits, ..DhRow::revolute(a, alpha, d, 0.0) }
}

fn with_tool(rows: &[DhRow], name: &str, conv: DhConvention, link_from_tool: Se3) -> Model {
    let mut m = builder_from_dh(name, rows, conv).unwrap().build().unwrap();
    let last = format!("link{}", rows.len());
    let f = m.add_frame("tool", &last, link_from_tool).unwrap();
    m.end_effector = f;
    m
}

/// Franka Panda, modified DH (Franka Control Interface documentation, "Denavit-Hartenberg parameters"),
/// flange 0.107 m along z7; joint limits from the same page.
pub fn panda() -> Model {
    let lim = [
        (-2.8973, 2.8973),
        (-1.7628, 1.7628),
        (-2.8973, 2.8973),
        (-3.0718, -0.0698),
        (-2.8973, 2.8973),
        (-0.0175, 3.7525),
        (-2.8973, 2.8973),
    ];
    let a = [0.0, 0.0, 0.0, 0.0825, -0.0825, 0.0, 0.088];
    let d = [0.333, 0.0, 0.316, 0.0, 0.384, 0.0, 0.0];
    let alpha = [0.0, -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2];
    let rows: Vec<DhRow> = (0..7).map(|i| row(a[i], alpha[i], d[i], Some(lim[i]))).collect();
    with_tool(
        &rows,
        "panda_dh",
        DhConvention::Modified,
        Se3::from_translation(armkit::math::Vec3::new(0.0, 0.0, 0.107)),
    )
}

/// KUKA LBR iiwa 14 R820, standard DH (link lengths from the KUKA LBR iiwa specification, frames as in
/// Faria et al., "Position-based kinematics for 7-DoF serial manipulators", 2018); limits
/// +-170, 120, 170, 120, 170, 120, 175 deg.
pub fn iiwa14() -> Model {
    let deg = PI / 180.0;
    let lim = [170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0];
    let d = [0.36, 0.0, 0.42, 0.0, 0.4, 0.0, 0.126];
    let alpha = [-FRAC_PI_2, FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, 0.0];
    let rows: Vec<DhRow> = (0..7).map(|i| row(0.0, alpha[i], d[i], Some((-lim[i] * deg, lim[i] * deg)))).collect();
    with_tool(&rows, "iiwa14_dh", DhConvention::Standard, Se3::identity())
}

/// Universal Robots UR5, standard DH (Universal Robots, "DH parameters for calculations of kinematics
/// and dynamics"), joint limits +-2 pi.
pub fn ur5() -> Model {
    ur_family("ur5_dh", [0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823], Some((-2.0 * PI, 2.0 * PI)))
}

/// A UR-type arm from `[d1, a2, a3, d4, d5, d6]` (alpha = pi/2, 0, 0, pi/2, -pi/2, 0).
pub fn ur_family(name: &str, p: [f64; 6], limits: Option<(f64, f64)>) -> Model {
    let [d1, a2, a3, d4, d5, d6] = p;
    let rows = [
        row(0.0, FRAC_PI_2, d1, limits),
        row(a2, 0.0, 0.0, limits),
        row(a3, 0.0, 0.0, limits),
        row(0.0, FRAC_PI_2, d4, limits),
        row(0.0, -FRAC_PI_2, d5, limits),
        row(0.0, 0.0, d6, limits),
    ];
    with_tool(&rows, name, DhConvention::Standard, Se3::identity())
}

/// PUMA 560, standard DH (Corke, "Robotics, Vision and Control", 2nd ed., table 7.x; Armstrong et al.
/// 1986), limits from the same source (rounded).
pub fn puma560() -> Model {
    let deg = PI / 180.0;
    let lim = [(-160.0, 160.0), (-225.0, 45.0), (-45.0, 225.0), (-110.0, 170.0), (-100.0, 100.0), (-266.0, 266.0)];
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.0];
    let d = [0.0, 0.0, 0.15005, 0.4318, 0.0, 0.0];
    let alpha = [FRAC_PI_2, 0.0, -FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, 0.0];
    let rows: Vec<DhRow> = (0..6).map(|i| row(a[i], alpha[i], d[i], Some((lim[i].0 * deg, lim[i].1 * deg)))).collect();
    with_tool(&rows, "puma560", DhConvention::Standard, Se3::from_translation(armkit::math::Vec3::new(0.0, 0.0, 0.05)))
}

/// A KUKA KR-type 6R arm with a shoulder offset and a spherical wrist (KR 6 R900-like link lengths, standard
/// DH), limits +-170, -190..45, -120..156, +-185, +-120, +-350 deg.
pub fn kuka_kr() -> Model {
    let deg = PI / 180.0;
    let lim = [(-170.0, 170.0), (-190.0, 45.0), (-120.0, 156.0), (-185.0, 185.0), (-120.0, 120.0), (-350.0, 350.0)];
    let a = [0.025, 0.455, 0.035, 0.0, 0.0, 0.0];
    let d = [0.4, 0.0, 0.0, 0.42, 0.0, 0.08];
    let alpha = [-FRAC_PI_2, 0.0, FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, 0.0];
    let rows: Vec<DhRow> = (0..6).map(|i| row(a[i], alpha[i], d[i], Some((lim[i].0 * deg, lim[i].1 * deg)))).collect();
    with_tool(&rows, "kuka_kr", DhConvention::Standard, Se3::identity())
}

/// A seeded uniform configuration within `model`'s limits (continuous joints in `[-pi, pi)`).
pub fn random_q(model: &Model, rng: &mut armkit::ik::SplitMix64) -> Vec<f64> {
    (0..model.nq)
        .map(|k| if model.is_bounded(k) { rng.uniform(model.lower[k], model.upper[k]) } else { rng.uniform(-PI, PI) })
        .collect()
}
