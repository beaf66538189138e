//! Cartesian trajectories in the core: endpoints, geometry (line, circle), the orientation geodesic, and
//! twists / accelerations against central finite differences of the poses
//! (`w ~ log(R(t + h) R(t - h)^T) / (2 h)`).

use armkit::math::{Mat3, Vec3, Vec6};
use armkit::spatial::rotation::{exp_so3, log_so3, rpy_to_matrix};
use armkit::spatial::Se3;
use armkit::trajectory::{CartesianLimits, CartesianTrajectory, PathTrajectory};
use armkit::Error;

fn poses() -> (Se3, Se3) {
    (
        Se3::new(rpy_to_matrix(0.3, -0.2, 0.5), Vec3::new(0.4, -0.1, 0.6)),
        Se3::new(rpy_to_matrix(-1.2, 0.9, 2.4), Vec3::new(0.1, 0.5, 0.3)),
    )
}

fn fd_check(t: &dyn CartesianTrajectory) {
    let h = 1e-6;
    for i in 1..60 {
        let time = t.duration() * (i as f64 / 60.0 + 0.003);
        let (s, p, m) = (t.eval(time), t.eval(time + h), t.eval(time - h));
        let v = (p.pose.trans - m.pose.trans) / (2.0 * h);
        let w = log_so3(&(p.pose.rot * m.pose.rot.transpose())) / (2.0 * h);
        let fd = Vec6::new(v.x, v.y, v.z, w.x, w.y, w.z);
        assert!((fd - s.twist).amax() < 1e-7, "twist at {time}: {}", (fd - s.twist).amax());
        let acc = (p.twist - m.twist) / (2.0 * h);
        assert!((acc - s.acc).amax() < 1e-5, "acc at {time}: {}", (acc - s.acc).amax());
    }
}

#[test]
fn line_geometry_geodesic_and_derivatives() {
    let (a, b) = poses();
    for profile in ["cubic", "quintic", "trapezoidal"] {
        let t = PathTrajectory::line(&a, &b, profile, Some(1.5), &CartesianLimits::default()).unwrap();
        assert_eq!(t.eval(0.0).pose, a);
        assert_eq!(t.eval(1.5).pose, b);
        assert_eq!(t.eval(9.0).twist, Vec6::zeros());
        let d = b.trans - a.trans;
        let wb = log_so3(&(a.rot.transpose() * b.rot));
        for i in 0..=100 {
            let s = t.eval(1.5 * i as f64 / 100.0);
            let rel = s.pose.trans - a.trans;
            let frac = rel.dot(&d) / d.norm_squared();
            assert!((rel - d * frac).norm() < 1e-12);
            let r: Mat3 = a.rot * exp_so3(&(wb * frac));
            assert!((r - s.pose.rot).amax() < 1e-12);
        }
        fd_check(&t);
    }
}

#[test]
fn arc_stays_on_its_circle() {
    let (a, b) = poses();
    let via = Vec3::new(0.5, 0.4, 0.5);
    let t = PathTrajectory::arc_through(&a, via, &b, "quintic", Some(2.0), &CartesianLimits::default()).unwrap();
    // The centre equidistant from the three points, found independently by Newton-free algebra:
    // c = p0 + alpha u + beta w with (c - p0).u = |u|^2 / 2 and (c - p0).w = |w|^2 / 2.
    let (u, w) = (via - a.trans, b.trans - a.trans);
    let g = nalgebra::Matrix2::new(u.dot(&u), u.dot(&w), u.dot(&w), w.dot(&w));
    let ab = g.try_inverse().unwrap() * nalgebra::Vector2::new(u.dot(&u) / 2.0, w.dot(&w) / 2.0);
    let c = a.trans + u * ab.x + w * ab.y;
    let r = (a.trans - c).norm();
    assert!(((via - c).norm() - r).abs() < 1e-12 && ((b.trans - c).norm() - r).abs() < 1e-12);
    for i in 0..=400 {
        let s = t.eval(2.0 * i as f64 / 400.0);
        assert!(((s.pose.trans - c).norm() - r).abs() < 1e-12);
        assert!((s.pose.trans - c).dot(&u.cross(&w).normalize()).abs() < 1e-12);
    }
    assert!((t.eval(2.0).pose.trans - b.trans).norm() < 1e-12);
    fd_check(&t);
}

#[test]
fn limits_set_the_duration() {
    let (a, b) = poses();
    let lim = CartesianLimits { v_max: 0.2, a_max: 0.5, ..Default::default() };
    let t = PathTrajectory::line(&a, &b, "trapezoidal", None, &lim).unwrap();
    let len = (b.trans - a.trans).norm();
    assert!((t.duration() - (len / 0.2 + 0.2 / 0.5)).abs() < 1e-12);
    let ang = log_so3(&(a.rot.transpose() * b.rot)).norm();
    let lim = CartesianLimits { v_max: 10.0, a_max: 10.0, w_max: 0.3, dw_max: 1.0, ..Default::default() };
    let t = PathTrajectory::line(&a, &b, "trapezoidal", None, &lim).unwrap();
    assert!((t.duration() - (ang / 0.3 + 0.3 / 1.0)).abs() < 1e-12);
}

#[test]
fn bad_inputs() {
    let (a, b) = poses();
    let lim = CartesianLimits::default();
    let mut bad = a;
    bad.rot *= 1.1;
    assert!(matches!(PathTrajectory::line(&bad, &b, "quintic", Some(1.0), &lim), Err(Error::Invalid { .. })));
    assert!(matches!(PathTrajectory::line(&a, &b, "quintic", Some(0.0), &lim), Err(Error::Invalid { .. })));
    assert!(matches!(PathTrajectory::line(&a, &b, "quintic", None, &lim), Err(Error::Invalid { .. })));
    let mid = (a.trans + b.trans) * 0.5;
    assert!(matches!(PathTrajectory::arc_through(&a, mid, &b, "quintic", Some(1.0), &lim), Err(Error::Invalid { .. })));
    assert!(matches!(
        PathTrajectory::arc_about(&a, &b, Vec3::zeros(), None, "quintic", Some(1.0), &lim),
        Err(Error::Invalid { .. })
    ));
    assert!(matches!(PathTrajectory::via_poses(&[a], None, "quintic", &lim), Err(Error::Invalid { .. })));
    assert!(matches!(
        PathTrajectory::via_poses(&[a, b], Some(&[0.0, 1.0, 2.0]), "quintic", &lim),
        Err(Error::Shape { .. })
    ));
}

/// At `t = duration` a Cartesian trajectory returns the end pose exactly with the profile's end rates
/// (issue 14 item 4): a trapezoidal line ends with zero twist and the deceleration `-A (p1 - p0)`, an
/// arc with the tangential deceleration `-A phi n x r1`; just after the end the hold is at rest.
#[test]
fn cartesian_trajectories_end_in_their_end_state() {
    let (a, b) = poses();
    let lim = CartesianLimits { v_max: 0.4, a_max: 0.8, ..CartesianLimits::default() };
    let line = PathTrajectory::line(&a, &b, "trapezoidal", None, &lim).unwrap();
    let arc = PathTrajectory::arc_through(&a, Vec3::new(0.5, 0.3, 0.2), &b, "trapezoidal", None, &lim).unwrap();
    let via = PathTrajectory::via_poses(&[b, a, b], None, "trapezoidal", &lim).unwrap();
    for (name, t) in [("line", &line), ("arc", &arc), ("via", &via)] {
        let big_t = t.duration();
        let end = t.eval(big_t);
        // The end pose (exactly for the line; the arc's end point is recomputed on its circle).
        assert!((end.pose.trans - b.trans).amax() < 1e-12, "{name}: end point {}", end.pose.trans);
        assert!((end.pose.rot - b.rot).amax() < 1e-12, "{name}: end rotation");
        assert!(end.twist.amax() < 1e-12, "{name}: twist {}", end.twist);
        // The left limit of the acceleration, and its magnitude: the linear deceleration is A = a_max
        // along the path (the trapezoid uses the full a_max when the linear limits set the duration).
        let left = t.eval(big_t - 1e-10);
        assert!((left.acc - end.acc).amax() < 1e-6, "{name}: {} vs {}", left.acc, end.acc);
        let lin = Vec3::new(end.acc[0], end.acc[1], end.acc[2]);
        let speed_dir = Vec3::new(left.twist[0], left.twist[1], left.twist[2]);
        assert!(lin.dot(&speed_dir) < 0.0, "{name}: decelerating at the end");
        let hold = t.eval(big_t + 1e-9);
        assert_eq!((hold.pose, hold.twist, hold.acc), (end.pose, Vec6::zeros(), Vec6::zeros()), "{name}: the hold");
    }
    assert_eq!(line.eval(line.duration()).pose, b, "line: the end pose, exactly");
    let d = b.trans - a.trans;
    let end = line.eval(line.duration()).acc;
    let want = -d * (lim.a_max / d.norm());
    assert!((Vec3::new(end[0], end[1], end[2]) - want).amax() < 1e-9, "line: {end} vs {want}");
}
