//! Contact, friction and the force/torque sensor against closed forms: a prismatic robot pushed onto a
//! plane by gravity settles at `d = m g / k`; a joint sliding under Coulomb friction decelerates at
//! `F / m`; a block sliding on a table decelerates at `mu g`; the sensor reads the contact wrench
//! moved into its frame by the wrench adjoint computed here, and a push on the tool (a disturbance) the same
//! way, while a push on a body upstream of the sensor does not reach it.

mod common;

use common::sim::passive;

use armkit::math::{Mat3, Vec3, Vec6};
use armkit::sim::{ContactPoint, Disturbance, ForceTorqueSensor, Integrator, Plane, Pulse};
use armkit::spatial::Se3;
use armkit::Model;

const G: f64 = 9.81;

/// A chain of prismatic joints along `axes`, the last link of mass `mass` (others 1e-3 kg), starting
/// 1 m above the world origin.
fn prismatic(axes: &[&str], mass: f64) -> Model {
    let mut links = String::from("<link name='base'/>");
    let mut joints = String::new();
    let mut parent = "base".to_string();
    for (i, axis) in axes.iter().enumerate() {
        let m = if i + 1 == axes.len() { mass } else { 1e-3 };
        let name = format!("l{i}");
        links.push_str(&format!(
            "<link name='{name}'><inertial><mass value='{m}'/><origin xyz='0 0 0'/>\
             <inertia ixx='0.01' iyy='0.01' izz='0.01' ixy='0' ixz='0' iyz='0'/></inertial></link>"
        ));
        let z = if i == 0 { 1.0 } else { 0.0 };
        joints.push_str(&format!(
            "<joint name='j{i}' type='prismatic'><parent link='{parent}'/><child link='{name}'/>\
             <origin xyz='0 0 {z}'/><axis xyz='{axis}'/><limit lower='-5' upper='5' effort='1000' velocity='100'/></joint>"
        ));
        parent = name;
    }
    let xml = format!("<robot name='slider'>{links}{joints}</robot>");
    armkit::io::urdf::parse_urdf(&xml).unwrap().build().unwrap()
}

#[test]
fn a_prismatic_robot_pushed_onto_a_plane_settles_at_the_analytic_penetration() {
    let (m, k) = (2.0, 2e4);
    let model = prismatic(&["0 0 1"], m);
    let ee = model.end_effector;
    for integrator in [Integrator::SemiImplicitEuler, Integrator::Rk4] {
        let mut sim = passive(model.clone(), 1e-3, integrator);
        // the table's surface at z = 0.5 (the link starts at z = 1 + q), a sphere of radius 0.05
        let table = Plane::new(Vec3::new(0.0, 0.0, 0.5), Vec3::z(), k, 50.0, 0.0).unwrap();
        sim.set_environment(vec![table], vec![ContactPoint { frame: ee, offset: Vec3::zeros(), radius: 0.05 }])
            .unwrap();
        sim.reset(Some(&[-0.4]), Some(&[0.0])).unwrap();
        sim.run(4.0, None, 100).unwrap();
        let d = 0.05 - (1.0 + sim.q()[0] - 0.5);
        let expected = m * G / k;
        assert!((d - expected).abs() < 1e-6 * expected, "{integrator:?}: d = {d}, expected {expected}");
        let w = sim.contact_wrench();
        assert!((w[2] - m * G).abs() < 1e-6 * m * G, "normal force {} vs m g {}", w[2], m * G);
    }
}

#[test]
fn the_normal_force_never_pulls() {
    // leaving the plane fast: the damping term would pull, the law clips it at zero
    let model = prismatic(&["0 0 1"], 1.0);
    let ee = model.end_effector;
    let mut sim = passive(model, 1e-4, Integrator::Rk4);
    let table = Plane::new(Vec3::new(0.0, 0.0, 0.5), Vec3::z(), 1e4, 50.0, 0.0).unwrap();
    sim.set_environment(vec![table], vec![ContactPoint { frame: ee, offset: Vec3::zeros(), radius: 0.0 }]).unwrap();
    sim.reset(Some(&[-0.501]), Some(&[3.0])).unwrap();
    let log = sim.run(0.01, None, 1).unwrap();
    assert!(log.contact_wrench.chunks(6).all(|w| w[2] >= 0.0));
    // k d (1 + c d_dot) < 0 at the start: d = 1e-3, d_dot = -3, c = 50
    assert_eq!(log.contact_wrench[2], 0.0);
}

#[test]
fn a_joint_sliding_under_coulomb_friction_decelerates_at_f_over_m() {
    let (m, f) = (3.0, 1.5);
    let model = prismatic(&["1 0 0"], m);
    let mut sim = passive(model, 1e-3, Integrator::Rk4);
    let mut fx = sim.effects().clone();
    fx.friction = vec![f];
    fx.friction_velocity = 1e-3;
    sim.set_effects(fx).unwrap();
    let v0 = 1.0;
    sim.reset(Some(&[0.0]), Some(&[v0])).unwrap();
    // stop well before the analytic standstill v0 m / f = 2 s
    sim.run(1.5, None, 1).unwrap();
    let t = sim.t();
    let (v, x) = (sim.qd()[0], sim.q()[0]);
    let a = f / m;
    assert!((v - (v0 - a * t)).abs() < 1e-9, "v = {v}, expected {}", v0 - a * t);
    assert!((x - (v0 * t - 0.5 * a * t * t)).abs() < 1e-9, "x = {x}");
    // and it comes to rest (within the regularisation) afterwards
    sim.run(1.0, None, 1).unwrap();
    assert!(sim.qd()[0].abs() < 2e-3, "still moving at {}", sim.qd()[0]);
}

#[test]
fn a_block_sliding_on_a_table_decelerates_at_mu_g() {
    let (m, k, mu) = (2.0, 1e5, 0.4);
    // z then x: the block rests on the table by gravity and slides along x
    let model = prismatic(&["0 0 1", "1 0 0"], m);
    let ee = model.end_effector;
    let mut sim = passive(model, 1e-4, Integrator::Rk4);
    let mut fx = sim.effects().clone();
    fx.friction_velocity = 1e-4;
    sim.set_effects(fx).unwrap();
    let table = Plane::new(Vec3::new(0.0, 0.0, 0.5), Vec3::z(), k, 0.0, mu).unwrap();
    sim.set_environment(vec![table], vec![ContactPoint { frame: ee, offset: Vec3::zeros(), radius: 0.0 }]).unwrap();
    // start at the static penetration d = M g / k (M counts the 1 g carriage), sliding at 1 m/s
    let total = m + 1e-3;
    let d = total * G / k;
    sim.reset(Some(&[-0.5 - d, 0.0]), Some(&[0.0, 1.0])).unwrap();
    sim.run(0.2, None, 1).unwrap();
    let t = sim.t();
    // the friction force mu F_n = mu M g acts on the x joint, which moves only the block (mass m)
    let a = mu * total * G / m;
    let v = sim.qd()[1];
    assert!((v - (1.0 - a * t)).abs() < 1e-6, "v = {v}, expected {}", 1.0 - a * t);
}

#[test]
fn the_sensor_reads_the_contact_wrench_in_its_frame() {
    let mut model = prismatic(&["0 0 1", "1 0 0", "0 1 0"], 1.5);
    let ee_name = model.frames[model.end_effector].name.clone();
    let sensor_from =
        Se3::new(Se3::from_xyz_rpy(Vec3::zeros(), Vec3::new(0.3, -0.5, 1.1)).rot, Vec3::new(0.02, -0.03, 0.1));
    let sensor_frame = model.add_frame("ft", &ee_name, sensor_from).unwrap();
    let ee = model.end_effector;
    let mut sim = passive(model, 1e-3, Integrator::Rk4);
    let table = Plane::new(Vec3::new(0.0, 0.0, 0.5), Vec3::new(0.1, 0.0, 1.0), 1e4, 0.2, 0.5).unwrap();
    let points = vec![
        ContactPoint { frame: ee, offset: Vec3::new(0.05, 0.0, 0.0), radius: 0.02 },
        ContactPoint { frame: ee, offset: Vec3::new(-0.05, 0.04, 0.0), radius: 0.02 },
    ];
    sim.set_environment(vec![table], points).unwrap();
    sim.set_sensor(Some(ForceTorqueSensor::new(sensor_frame))).unwrap();
    sim.reset(Some(&[-0.49, 0.0, 0.0]), Some(&[0.0, 0.3, -0.2])).unwrap();
    let log = sim.run(0.3, None, 1).unwrap();
    let model = sim.model().clone();
    let mut data = armkit::Data::new(&model);
    let mut touched = 0;
    for i in 0..log.rows {
        let w = Vec6::from_column_slice(&log.contact_wrench[6 * i..6 * i + 6]);
        if w.norm() > 0.0 {
            touched += 1;
        }
        // the wrench at the ee origin (world axes) moved to the sensor: n_s = n + (o_ee - o_s) x f
        let q = &log.q[i * model.nq..(i + 1) * model.nq];
        armkit::algo::forward_kinematics_frames(&model, &mut data, q);
        let (x_ee, x_s) = (data.world_from_frame[ee], data.world_from_frame[sensor_frame]);
        let f = Vec3::new(w[0], w[1], w[2]);
        let n = Vec3::new(w[3], w[4], w[5]) + (x_ee.trans - x_s.trans).cross(&f);
        let r: Mat3 = x_s.rot;
        let expected = Vec6::from_iterator((r.transpose() * f).iter().chain((r.transpose() * n).iter()).copied());
        let got = Vec6::from_column_slice(&log.ft[6 * i..6 * i + 6]);
        assert!((got - expected).norm() <= 1e-9 * (1.0 + expected.norm()), "row {i}: {got} vs {expected}");
    }
    assert!(touched > 30, "the tool touched the table in {touched} of {} rows", log.rows);
}

#[test]
fn the_sensor_reads_a_push_on_the_tool_and_not_one_upstream() {
    let mut model = prismatic(&["0 0 1", "1 0 0", "0 1 0"], 1.5);
    let ee_name = model.frames[model.end_effector].name.clone();
    let sensor_from =
        Se3::new(Se3::from_xyz_rpy(Vec3::zeros(), Vec3::new(-0.4, 0.2, 0.7)).rot, Vec3::new(0.01, 0.04, -0.05));
    let sensor_frame = model.add_frame("ft", &ee_name, sensor_from).unwrap();
    let tool_from = Se3::from_translation(Vec3::new(0.1, -0.2, 0.3));
    let tool = model.add_frame("tool", &ee_name, tool_from).unwrap();
    let upstream = model.frame_index("l0").unwrap();
    let mut sim = passive(model, 1e-3, Integrator::Rk4);
    sim.set_sensor(Some(ForceTorqueSensor::new(sensor_frame))).unwrap();
    let push = Vec6::new(3.0, -1.0, 2.0, 0.2, 0.1, -0.3);
    let on_tool = Pulse { wrench: push, start: 0.1, end: 0.2 };
    let upstream_push = Pulse { wrench: Vec6::new(50.0, 0.0, 0.0, 0.0, 0.0, 5.0), start: 0.0, end: 0.3 };
    sim.add_disturbance(Disturbance { frame: tool, profile: Box::new(on_tool) }).unwrap();
    sim.add_disturbance(Disturbance { frame: upstream, profile: Box::new(upstream_push) }).unwrap();
    sim.reset(Some(&[0.0, 0.0, 0.0]), None).unwrap();
    let log = sim.run(0.3, None, 1).unwrap();
    let model = sim.model().clone();
    let mut data = armkit::Data::new(&model);
    let mut pushed = 0;
    for i in 0..log.rows {
        let t = log.t[i];
        let got = Vec6::from_column_slice(&log.ft[6 * i..6 * i + 6]);
        let expected = if (0.1..0.2).contains(&t) {
            pushed += 1;
            // [f; n] at the tool origin (world axes) moved to the sensor: n_s = n + (o_tool - o_s) x f
            let q = &log.q[i * model.nq..(i + 1) * model.nq];
            armkit::algo::forward_kinematics_frames(&model, &mut data, q);
            let (x_t, x_s) = (data.world_from_frame[tool], data.world_from_frame[sensor_frame]);
            let f = Vec3::new(push[0], push[1], push[2]);
            let n = Vec3::new(push[3], push[4], push[5]) + (x_t.trans - x_s.trans).cross(&f);
            let r: Mat3 = x_s.rot;
            Vec6::from_iterator((r.transpose() * f).iter().chain((r.transpose() * n).iter()).copied())
        } else {
            Vec6::zeros()
        };
        assert!((got - expected).norm() <= 1e-9 * (1.0 + expected.norm()), "row {i} (t = {t}): {got} vs {expected}");
    }
    assert!(pushed >= 99, "the push lasted {pushed} rows");
}

#[test]
fn the_sensor_bias_noise_and_filter_behave_as_documented() {
    let model = prismatic(&["0 0 1"], 1.0);
    let ee = model.end_effector;
    let mut sim = passive(model, 1e-3, Integrator::SemiImplicitEuler);
    let table = Plane::new(Vec3::new(0.0, 0.0, 0.5), Vec3::z(), 1e4, 1.0, 0.0).unwrap();
    sim.set_environment(vec![table], vec![ContactPoint { frame: ee, offset: Vec3::zeros(), radius: 0.0 }]).unwrap();
    let bias = Vec6::new(1.0, -2.0, 0.5, 0.0, 0.1, 0.0);
    let s = ForceTorqueSensor::new(ee).with(bias, Vec6::repeat(0.5), 0.0, 7).unwrap();
    sim.set_sensor(Some(s)).unwrap();
    // resting on the table at its static penetration: true wrench [0, 0, m g, 0, 0, 0]
    let d = G / 1e4;
    sim.reset(Some(&[-0.5 - d]), Some(&[0.0])).unwrap();
    let log = sim.run(4.0, None, 1).unwrap();
    let n = log.rows as f64;
    for axis in 0..6 {
        let x: Vec<f64> = (0..log.rows).map(|i| log.ft[6 * i + axis]).collect();
        let mean = x.iter().sum::<f64>() / n;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
        let truth = bias[axis] + if axis == 2 { G } else { 0.0 };
        // 4000 samples: the mean within 5 standard errors, the std within 10 %
        assert!((mean - truth).abs() < 5.0 * 0.5 / n.sqrt(), "axis {axis}: mean {mean} vs {truth}");
        assert!((var.sqrt() - 0.5).abs() < 0.05, "axis {axis}: std {}", var.sqrt());
    }
    // the low-pass filter: the same drop onto the table seen by an unfiltered and a filtered sensor;
    // the filtered one is y_f += (1 - exp(-2 pi f_c dt)) (y - y_f) of the unfiltered one
    let fc = 5.0;
    let drop = |cutoff: f64| {
        let mut s2 = passive(prismatic(&["0 0 1"], 1.0), 1e-3, Integrator::SemiImplicitEuler);
        let ee2 = s2.model().end_effector;
        let table = Plane::new(Vec3::new(0.0, 0.0, 0.5), Vec3::z(), 1e4, 1.0, 0.0).unwrap();
        s2.set_environment(vec![table], vec![ContactPoint { frame: ee2, offset: Vec3::zeros(), radius: 0.0 }]).unwrap();
        s2.set_sensor(Some(ForceTorqueSensor::new(ee2).with(bias, Vec6::zeros(), cutoff, 0).unwrap())).unwrap();
        s2.reset(Some(&[-0.45]), Some(&[0.0])).unwrap();
        s2.run(0.5, None, 1).unwrap()
    };
    let (raw, filtered) = (drop(0.0), drop(fc));
    let alpha = 1.0 - (-2.0 * std::f64::consts::PI * fc * 1e-3).exp();
    let mut y = raw.ft[2];
    let mut peak: f64 = 0.0;
    for i in 0..raw.rows {
        if i > 0 {
            y += alpha * (raw.ft[6 * i + 2] - y);
        }
        peak = peak.max((raw.ft[6 * i + 2] - filtered.ft[6 * i + 2]).abs());
        assert!((filtered.ft[6 * i + 2] - y).abs() < 1e-9 * (1.0 + y.abs()), "row {i}");
    }
    assert!(peak > 1.0, "the drop should make the filter lag (peak difference {peak})");
}
