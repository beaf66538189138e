//! Property tests of the spatial algebra: rotation conversions (including near-singular inputs generated on
//! purpose), SO(3)/SE(3) exp/log and their Jacobians, adjoints, cross products, inertia transforms,
//! orientation and pose errors.
//!
//! Oracles: nalgebra's own rotation code (quaternions, Euler angles, slerp, the matrix exponential),
//! finite differences, point-mass clouds, and algebraic identities. Seeded (fixed proptest RNG seed).

use std::f64::consts::{FRAC_PI_2, PI};

use armkit::algo::{euler_rate_map, Euler};
use armkit::math::{skew, unskew, Mat3, Mat4, Mat6, Vec3, Vec6};
use armkit::spatial::pose_error::{
    orientation_error_axis_angle, orientation_error_quat, orientation_error_rotvec, orientation_error_rpy,
    orientation_error_skew, orientation_error_zyz, pose_error_local, pose_error_local_jacobian, pose_error_world,
    quat_orientation_error, wrap_angle,
};
use armkit::spatial::rotation::*;
use armkit::spatial::se3::{left_jacobian_inv_se3, left_jacobian_se3, right_jacobian_inv_se3, right_jacobian_se3};
use armkit::spatial::{Force, Inertia, Motion, Se3};
use armkit::Error;
use nalgebra::{Quaternion, Rotation3, Unit, UnitQuaternion};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

// ------------------------------------------------------------------------------------------------------
// Generators and helpers
// ------------------------------------------------------------------------------------------------------

fn config() -> Config {
    Config { cases: 256, rng_seed: RngSeed::Fixed(0x0005_eed0_fa11), failure_persistence: None, ..Config::default() }
}

/// A (non-unit) quaternion `[w, x, y, z]` with norm in [0.1, 2].
fn quat4() -> impl Strategy<Value = [f64; 4]> {
    prop::array::uniform4(-1.0..1.0f64).prop_filter("norm away from 0", |q| {
        let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
        n > 0.1
    })
}

/// nalgebra's rotation matrix of a quaternion (the independent oracle).
fn na_quat_matrix(q: [f64; 4]) -> Mat3 {
    UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3])).to_rotation_matrix().into_inner()
}

fn unit_axis() -> impl Strategy<Value = Vec3> {
    prop::array::uniform3(-1.0..1.0f64)
        .prop_filter("norm away from 0", |a| Vec3::from(*a).norm() > 0.1)
        .prop_map(|a| Vec3::from(a).normalize())
}

/// 10^-k for k uniform in [1, 16]: tiny values on purpose.
fn tiny() -> impl Strategy<Value = f64> {
    (1.0..16.0f64).prop_map(|k| 10f64.powf(-k))
}

/// An angle in [0, pi], with the ends (0, pi, and values within 1e-16..1e-1 of them) drawn on purpose.
fn angle_0_pi() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => 0.0..PI,
        2 => tiny(),
        2 => tiny().prop_map(|e| PI - e),
        1 => Just(0.0),
        1 => Just(PI),
    ]
}

/// A rotation: uniform (from a random quaternion), or near the identity, or near a half turn.
fn rotation() -> impl Strategy<Value = Mat3> {
    prop_oneof![
        2 => quat4().prop_map(na_quat_matrix),
        1 => (unit_axis(), angle_0_pi()).prop_map(|(a, t)| na_axis_angle(&a, t)),
    ]
}

fn na_axis_angle(a: &Vec3, t: f64) -> Mat3 {
    Rotation3::from_axis_angle(&Unit::new_normalize(*a), t).into_inner()
}

fn vec3(r: f64) -> impl Strategy<Value = Vec3> {
    prop::array::uniform3(-r..r).prop_map(Vec3::from)
}

fn vec6(r: f64) -> impl Strategy<Value = Vec6> {
    prop::array::uniform6(-r..r).prop_map(|a| Vec6::from_column_slice(&a))
}

fn se3() -> impl Strategy<Value = Se3> {
    (rotation(), vec3(2.0)).prop_map(|(r, t)| Se3::new(r, t))
}

/// A twist `[v; w]` with `|w| < pi - 1e-6` (where log(exp(xi)) = xi), small angles included.
fn twist() -> impl Strategy<Value = Vec6> {
    (vec3(2.0), unit_axis(), prop_oneof![3 => 0.0..(PI - 1e-6), 1 => tiny(), 1 => Just(0.0)]).prop_map(|(v, a, t)| {
        let w = a * t;
        Vec6::new(v.x, v.y, v.z, w.x, w.y, w.z)
    })
}

/// A pitch near +-pi/2 on purpose, or generic.
fn pitch() -> impl Strategy<Value = f64> {
    prop_oneof![
        2 => -FRAC_PI_2..FRAC_PI_2,
        1 => tiny().prop_map(|e| FRAC_PI_2 - e),
        1 => tiny().prop_map(|e| -FRAC_PI_2 + e),
        1 => Just(FRAC_PI_2),
        1 => Just(-FRAC_PI_2),
    ]
}

fn max_abs<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>) -> f64 {
    m.abs().max()
}

fn quat_dist(a: [f64; 4], b: [f64; 4]) -> f64 {
    let d1 = (0..4).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max);
    let d2 = (0..4).map(|i| (a[i] + b[i]).abs()).fold(0.0, f64::max);
    d1.min(d2)
}

fn unit(q: [f64; 4]) -> [f64; 4] {
    let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    q.map(|v| v / n)
}

fn se3_to_na(t: &Se3) -> Mat4 {
    t.to_homogeneous()
}

/// The 4x4 matrix `[[w]x v; 0 0]` of a twist.
fn hat6(xi: &Vec6) -> Mat4 {
    let mut m = Mat4::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&skew(&Vec3::new(xi[3], xi[4], xi[5])));
    m.fixed_view_mut::<3, 1>(0, 3).copy_from(&Vec3::new(xi[0], xi[1], xi[2]));
    m
}

/// The twist `[v; w]` of a 4x4 matrix `[[w]x v; 0 0]` (skew part read as in `unskew`).
fn vee6(m: &Mat4) -> Vec6 {
    let w = unskew(&m.fixed_view::<3, 3>(0, 0).into_owned());
    Vec6::new(m[(0, 3)], m[(1, 3)], m[(2, 3)], w.x, w.y, w.z)
}

// ------------------------------------------------------------------------------------------------------
// Quaternions
// ------------------------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(config())]

    #[test]
    fn quat_to_matrix_matches_nalgebra_and_normalises(q in quat4(), scale in -200.0..200.0f64) {
        let s = 10f64.powf(scale);
        let r = quat_to_matrix(q.map(|v| v * s)).unwrap();
        prop_assert!(max_abs(&(r - na_quat_matrix(q))) < 1e-14);
        prop_assert!(is_rotation(&r, 1e-14));
        // q and -q are the same rotation
        let rn = quat_to_matrix(q.map(|v| -v * s)).unwrap();
        prop_assert!(max_abs(&(r - rn)) < 1e-14);
    }

    #[test]
    fn matrix_to_quat_inverts_quat_to_matrix(q in quat4()) {
        let r = na_quat_matrix(q);
        let p = matrix_to_quat(&r);
        prop_assert!(quat_dist(p, unit(q)) < 1e-14, "{:?} vs {:?}", p, unit(q));
        prop_assert!(p[0] >= 0.0);
        let na = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
        prop_assert!(quat_dist(p, [na.w, na.i, na.j, na.k]) < 1e-13);
    }

    /// Shepperd's branches: every rotation, including half turns (trace near -1) and the identity, comes
    /// back to rounding.
    #[test]
    fn matrix_quat_matrix_round_trip(r in rotation()) {
        let q = matrix_to_quat(&r);
        let n = q.iter().map(|v| v * v).sum::<f64>();
        prop_assert!((n - 1.0).abs() < 1e-15);
        prop_assert!(max_abs(&(unit_quat_to_matrix(q) - r)) < 2e-15 * 4.0);
    }

    #[test]
    fn quat_rotvec_axis_angle_round_trips(a in unit_axis(), t in angle_0_pi()) {
        let w = a * t;
        let q = rotvec_to_quat(&w);
        let na = UnitQuaternion::from_scaled_axis(w);
        prop_assert!(quat_dist(q, [na.w, na.i, na.j, na.k]) < 1e-15);
        let back = quat_to_rotvec(q).unwrap();
        // at exactly a half turn w and -w are the same rotation
        if t < PI - 1e-9 {
            prop_assert!((back - w).norm() < 1e-14 * (1.0 + t), "{back} vs {w}");
        } else {
            prop_assert!((back - w).norm().min((back + w).norm()) < 1e-8);
        }
        let (axis, angle) = quat_to_axis_angle(q.map(|v| -3.0 * v)).unwrap();
        prop_assert!((angle - t).abs() < 1e-14);
        if t > 1e-6 && t < PI - 1e-6 {
            prop_assert!((axis - a).norm() < 1e-9);
        }
        let q2 = axis_angle_to_quat(&a, t);
        prop_assert!(quat_dist(q2, q) < 1e-15);
    }

    #[test]
    fn quat_mul_is_matrix_product(p in quat4(), q in quat4()) {
        let (p, q) = (unit(p), unit(q));
        let pq = quat_mul(p, q);
        prop_assert!(max_abs(&(unit_quat_to_matrix(pq) - na_quat_matrix(p) * na_quat_matrix(q))) < 1e-14);
        let pc = quat_mul(p, quat_conj(p));
        prop_assert!((pc[0] - 1.0).abs() < 1e-15 && pc[1].abs() < 1e-15 && pc[2].abs() < 1e-15 && pc[3].abs() < 1e-15);
    }
}

#[test]
fn quaternion_rejects_zero_and_non_finite() {
    assert!(matches!(quat_to_matrix([0.0; 4]), Err(Error::Invalid { .. })));
    assert!(matches!(quat_to_matrix([1.0, f64::NAN, 0.0, 0.0]), Err(Error::NonFinite { index: 1, .. })));
    assert!(matches!(quat_to_matrix([f64::INFINITY, 0.0, 0.0, 0.0]), Err(Error::NonFinite { index: 0, .. })));
    assert!(quat_to_rotvec([0.0; 4]).is_err());
    assert!(quat_orientation_error([0.0; 4], [1.0, 0.0, 0.0, 0.0]).is_err());
    assert!(Se3::from_trans_quat(Vec3::zeros(), [0.0; 4]).is_err());
    assert!(Se3::from_trans_quat(Vec3::new(f64::NAN, 0.0, 0.0), [1.0, 0.0, 0.0, 0.0]).is_err());
    // subnormal but non-zero quaternions are a valid rotation
    let r = quat_to_matrix([0.0, 0.0, 0.0, 1e-310]).unwrap();
    assert!(max_abs(&(r - na_axis_angle(&Vec3::z(), PI))) < 1e-15);
}

#[test]
fn quaternion_canonical_sign_at_half_turns() {
    // exact half turns 2 a a^T - I (symmetric, so w = 0 exactly): the first non-zero entry made positive
    for a in
        [Vec3::x(), -Vec3::x(), Vec3::y(), -Vec3::z(), Vec3::new(-0.6, 0.8, 0.0), Vec3::new(-1.0, 1.0, 1.0).normalize()]
    {
        let q = matrix_to_quat(&(a * a.transpose() * 2.0 - Mat3::identity()));
        assert_eq!(q[0], 0.0);
        let first = q.iter().copied().find(|v| v.abs() > 1e-12).unwrap();
        assert!(first > 0.0, "{q:?}");
    }
    assert_eq!(quat_canonical([-0.0, 0.0, -1.0, 0.0]), [0.0, -0.0, 1.0, -0.0]);
}

// ------------------------------------------------------------------------------------------------------
// Axis-angle, rotation vector, SO(3) exp/log
// ------------------------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(config())]

    #[test]
    fn exp_so3_matches_nalgebra(a in unit_axis(), t in angle_0_pi()) {
        let w = a * t;
        prop_assert!(max_abs(&(exp_so3(&w) - na_axis_angle(&a, t))) < 1e-15 * 4.0);
        prop_assert!(max_abs(&(axis_angle_to_matrix(&a, t) - na_axis_angle(&a, t))) < 1e-15 * 4.0);
        prop_assert!(max_abs(&(rotvec_to_matrix(&w) - exp_so3(&w))) == 0.0);
    }

    /// log(exp(w)) = w, with relative accuracy for tiny angles; at (nearly) a half turn either sign.
    #[test]
    fn log_so3_inverts_exp(a in unit_axis(), t in angle_0_pi()) {
        let w = a * t;
        let r = na_axis_angle(&a, t);
        let back = log_so3(&r);
        prop_assert!(max_abs(&(exp_so3(&back) - r)) < 1e-14);
        if t < PI - 1e-7 {
            prop_assert!((back - w).norm() <= 1e-14 * t.max(1e-300) + 1e-15 * t * t, "{back} vs {w}");
        } else {
            prop_assert!((back - w).norm().min((back + w).norm()) < 1e-7);
        }
        let (axis, angle) = matrix_to_axis_angle(&r);
        prop_assert!((angle - t).abs() < 1e-14);
        prop_assert!((axis.norm() - 1.0).abs() < 1e-15);
        prop_assert!(max_abs(&(axis_angle_to_matrix(&axis, angle) - r)) < 1e-14);
        prop_assert_eq!(matrix_to_rotvec(&r), back);
    }

    #[test]
    fn interpolate_rotation_matches_slerp(p in quat4(), q in quat4(), t in 0.0..1.0f64) {
        let (ra, rb) = (na_quat_matrix(p), na_quat_matrix(q));
        let m = interpolate_rotation(&ra, &rb, t);
        let na = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(ra))
            .slerp(&UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(rb)), t);
        // nalgebra's slerp takes the short way as well; skip the ambiguous near-half-turn pairs
        if log_so3(&(ra.transpose() * rb)).norm() < PI - 1e-3 {
            prop_assert!(max_abs(&(m - na.to_rotation_matrix().into_inner())) < 1e-12);
        }
    }
}

#[test]
fn axis_angle_zero_rotation_has_default_axis() {
    assert_eq!(matrix_to_axis_angle(&Mat3::identity()), (DEFAULT_AXIS, 0.0));
    assert_eq!(rotvec_to_axis_angle(&Vec3::zeros()), (DEFAULT_AXIS, 0.0));
    assert_eq!(quat_to_axis_angle([1.0, 0.0, 0.0, 0.0]).unwrap(), (DEFAULT_AXIS, 0.0));
    assert_eq!(quat_to_axis_angle([-2.0, 0.0, 0.0, 0.0]).unwrap(), (DEFAULT_AXIS, 0.0));
}

#[test]
fn log_so3_exact_half_turns() {
    for a in [
        Vec3::x(),
        Vec3::y(),
        Vec3::z(),
        Vec3::new(1.0, -2.0, 0.5).normalize(),
        Vec3::new(-1.0, -1.0, -1.0).normalize(),
    ] {
        let r = na_axis_angle(&a, PI);
        let w = log_so3(&r);
        assert!((w.norm() - PI).abs() < 1e-14);
        assert!((w - a * PI).norm().min((w + a * PI).norm()) < 1e-13, "{w} vs {a}");
        assert!(max_abs(&(exp_so3(&w) - r)) < 1e-14);
    }
}

// ------------------------------------------------------------------------------------------------------
// Roll-pitch-yaw and ZYZ
// ------------------------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(config())]

    #[test]
    fn rpy_matches_nalgebra(roll in -PI..PI, p in pitch(), yaw in -PI..PI) {
        let r = rpy_to_matrix(roll, p, yaw);
        let na = Rotation3::from_euler_angles(roll, p, yaw).into_inner();
        prop_assert!(max_abs(&(r - na)) < 1e-15 * 4.0);
        let rz = na_axis_angle(&Vec3::z(), yaw) * na_axis_angle(&Vec3::y(), p) * na_axis_angle(&Vec3::x(), roll);
        prop_assert!(max_abs(&(r - rz)) < 1e-15 * 4.0);
    }

    /// Angles back exactly away from gimbal lock; the matrix back to rounding everywhere, including
    /// pitch within 1e-16 of +-pi/2 and exactly at it.
    #[test]
    fn rpy_round_trip(roll in -PI..PI, p in pitch(), yaw in -PI..PI) {
        let r = rpy_to_matrix(roll, p, yaw);
        let (r2, p2, y2) = matrix_to_rpy(&r);
        prop_assert!(p2.abs() <= FRAC_PI_2 && r2.abs() <= PI && y2.abs() <= PI);
        prop_assert!(max_abs(&(rpy_to_matrix(r2, p2, y2) - r)) < 1e-14, "{:?}", (r2, p2, y2));
        if FRAC_PI_2 - p.abs() > 1e-4 {
            prop_assert!((r2 - roll).abs() < 1e-10 && (p2 - p).abs() < 1e-12 && (y2 - yaw).abs() < 1e-10);
        }
    }

    /// Any rotation (not only products of the three elementary ones) is rebuilt from its angles, and the
    /// angles agree with nalgebra's extraction away from the lock.
    #[test]
    fn rpy_of_arbitrary_rotations(r in rotation()) {
        let (a, b, c) = matrix_to_rpy(&r);
        prop_assert!(max_abs(&(rpy_to_matrix(a, b, c) - r)) < 1e-14);
        if FRAC_PI_2 - b.abs() > 1e-3 {
            let (na, nb, nc) = Rotation3::from_matrix_unchecked(r).euler_angles();
            prop_assert!((wrap_angle(na - a)).abs() < 1e-10 && (nb - b).abs() < 1e-12 && wrap_angle(nc - c).abs() < 1e-10);
        }
    }

    /// Gimbal lock is a *family* of rotations with the same pitch: near it, the matrix rebuilt from
    /// the extracted angles still equals the input (well-conditioned yaw), and at it the roll is 0.
    #[test]
    fn rpy_gimbal_lock(roll in -PI..PI, yaw in -PI..PI, up in any::<bool>(), e in 0.0..1e-13f64) {
        let p = if up { FRAC_PI_2 } else { -FRAC_PI_2 };
        let r = rpy_to_matrix(roll, p, yaw);
        // perturb off the lock with a tiny extra rotation: R exp(e) is not an exact product of elementaries
        let r = r * exp_so3(&Vec3::new(e, -e, 0.5 * e));
        let (r2, p2, y2) = matrix_to_rpy(&r);
        prop_assert!(max_abs(&(rpy_to_matrix(r2, p2, y2) - r)) < 1e-14);
        let exact = Mat3::new(0.0, r[(0, 1)], r[(0, 2)], 0.0, r[(1, 1)], r[(1, 2)], r[(2, 0)].signum(), 0.0, 0.0);
        let (r3, _, _) = matrix_to_rpy(&exact);
        prop_assert_eq!(r3, 0.0);
    }

    #[test]
    fn zyz_matches_elementary_product(a in -PI..PI, b in 0.0..PI, c in -PI..PI) {
        let r = zyz_to_matrix(a, b, c);
        let z = na_axis_angle(&Vec3::z(), a) * na_axis_angle(&Vec3::y(), b) * na_axis_angle(&Vec3::z(), c);
        prop_assert!(max_abs(&(r - z)) < 1e-15 * 4.0);
    }

    #[test]
    fn zyz_round_trip(a in -PI..PI, b in angle_0_pi(), c in -PI..PI) {
        let r = zyz_to_matrix(a, b, c);
        let (a2, b2, c2) = matrix_to_zyz(&r);
        prop_assert!((0.0..=PI).contains(&b2) && a2.abs() <= PI && c2.abs() <= PI);
        prop_assert!(max_abs(&(zyz_to_matrix(a2, b2, c2) - r)) < 1e-14, "{:?}", (a2, b2, c2));
        if b > 1e-4 && b < PI - 1e-4 {
            prop_assert!(wrap_angle(a2 - a).abs() < 1e-10 && (b2 - b).abs() < 1e-12 && wrap_angle(c2 - c).abs() < 1e-10);
        }
        if b == 0.0 {
            prop_assert_eq!(c2, 0.0);
            prop_assert!(wrap_angle(a2 - (a + c)).abs() < 1e-14);
        }
        if b == PI {
            prop_assert_eq!(c2, 0.0);
            prop_assert!(wrap_angle(a2 - (a - c)).abs() < 1e-14);
        }
    }

    #[test]
    fn zyz_of_arbitrary_rotations(r in rotation()) {
        let (a, b, c) = matrix_to_zyz(&r);
        prop_assert!(max_abs(&(zyz_to_matrix(a, b, c) - r)) < 1e-14);
        // every representation through the matrix: zyz -> matrix -> quat -> rotvec -> matrix -> rpy -> matrix
        let q = matrix_to_quat(&zyz_to_matrix(a, b, c));
        let w = quat_to_rotvec(q).unwrap();
        let (ro, pi_, ya) = matrix_to_rpy(&exp_so3(&w));
        prop_assert!(max_abs(&(rpy_to_matrix(ro, pi_, ya) - r)) < 1e-13);
    }
}

#[test]
fn rpy_exact_gimbal_lock_sets_roll_zero() {
    for (roll, yaw) in [(0.3, -1.2), (2.0, 0.5), (-3.0, 3.0)] {
        for p in [FRAC_PI_2, -FRAC_PI_2] {
            // the same rotation built by hand with cos(pitch) exactly 0
            let r0 = rpy_to_matrix(roll, p, yaw);
            let mut r = r0;
            r[(0, 0)] = 0.0;
            r[(1, 0)] = 0.0;
            r[(2, 1)] = 0.0;
            r[(2, 2)] = 0.0;
            let (r2, p2, y2) = matrix_to_rpy(&r);
            assert_eq!(r2, 0.0);
            assert_eq!(p2, p);
            // only yaw - roll (pitch = +pi/2) or yaw + roll (pitch = -pi/2) is defined
            let expect = if p > 0.0 { yaw - roll } else { yaw + roll };
            assert!(wrap_angle(y2 - expect).abs() < 1e-14, "{y2} vs {expect}");
            assert!(max_abs(&(rpy_to_matrix(r2, p2, y2) - r0)) < 1e-14);
        }
    }
}

// ------------------------------------------------------------------------------------------------------
// is_rotation and nearest_rotation
// ------------------------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(config())]

    #[test]
    fn is_rotation_accepts_rotations_and_rejects_others(r in rotation(), s in 1e-6..0.5f64) {
        prop_assert!(is_rotation(&r, 1e-12));
        prop_assert!(!is_rotation(&(r * (1.0 + s)), 1e-7));
        prop_assert!(!is_rotation(&(-r), 0.1)); // det = -1
        let mut m = r;
        m[(1, 2)] += s;
        prop_assert!(!is_rotation(&m, s * 0.1));
        m[(0, 0)] = f64::NAN;
        prop_assert!(!is_rotation(&m, 1.0));
    }

    /// Polar decomposition: for m = R P with P symmetric positive definite, the nearest rotation is R.
    #[test]
    fn nearest_rotation_recovers_polar_factor(r in rotation(), l in vec3(1.0), q in quat4()) {
        let v = na_quat_matrix(q);
        let p = v * Mat3::from_diagonal(&l.map(|x| 0.2 + x.abs() * 3.0)) * v.transpose();
        let n = nearest_rotation(&(r * p)).unwrap();
        prop_assert!(max_abs(&(n - r)) < 1e-14, "{}", max_abs(&(n - r)));
        prop_assert!(max_abs(&(nearest_rotation(&r).unwrap() - r)) < 1e-15);
    }

    /// For any matrix (also det < 0): the result is a rotation and no nearby rotation is closer.
    #[test]
    fn nearest_rotation_is_a_local_minimiser(m in prop::array::uniform9(-1.0..1.0f64), d in vec3(1e-3)) {
        let m = Mat3::from_row_slice(&m);
        let n = nearest_rotation(&m).unwrap();
        prop_assert!(is_rotation(&n, 1e-12));
        let best = (m - n).norm();
        prop_assert!((m - n * exp_so3(&d)).norm() >= best - 1e-12);
        prop_assert!((m - exp_so3(&d) * n).norm() >= best - 1e-12);
    }
}

#[test]
fn nearest_rotation_rejects_non_finite() {
    let mut m = Mat3::identity();
    m[(2, 1)] = f64::INFINITY;
    assert!(matches!(nearest_rotation(&m), Err(Error::NonFinite { .. })));
}

// ------------------------------------------------------------------------------------------------------
// SO(3) Jacobians against finite differences
// ------------------------------------------------------------------------------------------------------

/// Small-angle-heavy rotation vectors for the Jacobian tests (|w| < pi - 0.05).
fn jac_rotvec() -> impl Strategy<Value = Vec3> {
    (unit_axis(), prop_oneof![3 => 0.0..(PI - 0.05), 1 => tiny(), 1 => Just(0.0), 1 => 0.9e-4..1.1e-4f64, 1 => 0.9e-2..1.1e-2f64, 1 => 0.45..0.55f64])
        .prop_map(|(a, t)| a * t)
}

proptest! {
    #![proptest_config(config())]

    /// exp(w + h e_i) exp(w)^T = exp(h J_l e_i) and exp(w)^T exp(w + h e_i) = exp(h J_r e_i).
    #[test]
    fn so3_jacobians_match_finite_differences(w in jac_rotvec()) {
        let h = 1e-6;
        let r = exp_so3(&w);
        let (jl, jr) = (left_jacobian_so3(&w), right_jacobian_so3(&w));
        for i in 0..3 {
            let mut e = Vec3::zeros();
            e[i] = h;
            let (rp, rm) = (exp_so3(&(w + e)), exp_so3(&(w - e)));
            let col_l = (log_so3(&(rp * r.transpose())) - log_so3(&(rm * r.transpose()))) / (2.0 * h);
            let col_r = (log_so3(&(r.transpose() * rp)) - log_so3(&(r.transpose() * rm))) / (2.0 * h);
            prop_assert!((col_l - jl.column(i)).norm() < 1e-8, "left col {i}: {col_l} vs {}", jl.column(i));
            prop_assert!((col_r - jr.column(i)).norm() < 1e-8);
        }
        prop_assert!(max_abs(&(left_jacobian_inv_so3(&w) * jl - Mat3::identity())) < 1e-12);
        prop_assert!(max_abs(&(right_jacobian_inv_so3(&w) * jr - Mat3::identity())) < 1e-12);
        prop_assert!(max_abs(&(jr - jl.transpose())) < 1e-15);
    }

    /// The Jacobians of the log: log(exp(d) R) and log(R exp(d)) by central differences.
    #[test]
    fn log_so3_jacobians_match_finite_differences(w in jac_rotvec()) {
        let h = 1e-6;
        let r = exp_so3(&w);
        let (jw, jb) = (log_so3_jacobian_world(&r), log_so3_jacobian_body(&r));
        for i in 0..3 {
            let mut e = Vec3::zeros();
            e[i] = h;
            let col_w = (log_so3(&(exp_so3(&e) * r)) - log_so3(&(exp_so3(&-e) * r))) / (2.0 * h);
            let col_b = (log_so3(&(r * exp_so3(&e))) - log_so3(&(r * exp_so3(&-e)))) / (2.0 * h);
            prop_assert!((col_w - jw.column(i)).norm() < 1e-8, "{col_w} vs {}", jw.column(i));
            prop_assert!((col_b - jb.column(i)).norm() < 1e-8);
        }
    }
}

/// The series and closed-form branches of the Jacobians agree across their thresholds.
#[test]
fn so3_jacobian_branches_are_continuous() {
    let a = Vec3::new(0.3, -0.5, 0.8).normalize();
    for t in [1e-4, 1e-2, 0.5] {
        let (lo, hi) = (a * (t * (1.0 - 1e-15)), a * (t * (1.0 + 1e-15)));
        assert!(max_abs(&(left_jacobian_so3(&lo) - left_jacobian_so3(&hi))) < 1e-14);
        assert!(max_abs(&(left_jacobian_inv_so3(&lo) - left_jacobian_inv_so3(&hi))) < 1e-14);
        let (xl, xh) = (Vec6::new(0.5, 1.0, -2.0, lo.x, lo.y, lo.z), Vec6::new(0.5, 1.0, -2.0, hi.x, hi.y, hi.z));
        assert!(max_abs(&(left_jacobian_se3(&xl) - left_jacobian_se3(&xh))) < 1e-14);
    }
}

// ------------------------------------------------------------------------------------------------------
// SE(3): exp/log, adjoints, wrench transform, interpolation, Jacobians
// ------------------------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(config())]

    /// Se3::exp against the 4x4 matrix exponential of the twist matrix (nalgebra's Pade exponential).
    #[test]
    fn se3_exp_matches_matrix_exponential(xi in twist()) {
        let t = Se3::exp(&xi);
        prop_assert!(max_abs(&(se3_to_na(&t) - hat6(&xi).exp())) < 1e-12);
    }

    #[test]
    fn se3_exp_log_round_trips(xi in twist(), t in se3()) {
        let back = Se3::exp(&xi).log();
        prop_assert!((back - xi).norm() < 1e-12 * (1.0 + xi.norm()), "{back} vs {xi}");
        prop_assert!(Se3::exp(&t.log()).approx_eq(&t, 1e-12));
        prop_assert!(t.log().fixed_rows::<3>(3).norm() <= PI + 1e-12);
    }

    #[test]
    fn adjoint_identities(a in se3(), b in se3(), xi in vec6(3.0), f in vec6(3.0)) {
        let (ad_a, ad_b) = (a.adjoint(), b.adjoint());
        prop_assert!(max_abs(&((a * b).adjoint() - ad_a * ad_b)) < 1e-12);
        prop_assert!(max_abs(&(a.inverse().adjoint() * ad_a - Mat6::identity())) < 1e-12);
        prop_assert!(max_abs(&(a.adjoint_inv() - a.inverse().adjoint())) < 1e-12);
        let ad_inv_t = ad_a.try_inverse().unwrap().transpose();
        prop_assert!(max_abs(&(a.force_adjoint() - ad_inv_t)) < 1e-12);
        // act_* are the matrices
        prop_assert!((a.act_motion(&Motion::from_vec(&xi)).to_vec() - ad_a * xi).norm() < 1e-12);
        prop_assert!((a.act_motion_vec(&xi) - ad_a * xi).norm() < 1e-12);
        prop_assert!((a.act_force(&Force::from_vec(&f)).to_vec() - ad_inv_t * f).norm() < 1e-12);
        prop_assert!((a.act_force_vec(&f) - ad_inv_t * f).norm() < 1e-12);
        prop_assert!((a.inv_act_motion_vec(&a.act_motion_vec(&xi)) - xi).norm() < 1e-12);
        prop_assert!((a.inv_act_force_vec(&f) - ad_a.transpose() * f).norm() < 1e-12);
        // power is frame-independent
        let (v, w) = (Motion::from_vec(&xi), Force::from_vec(&f));
        prop_assert!((a.act_motion(&v).dot(&a.act_force(&w)) - v.dot(&w)).abs() < 1e-11);
        prop_assert!((w.dot(&v) - xi.dot(&f)).abs() < 1e-12);
    }

    /// The adjoint is the conjugation: T exp(xi) T^-1 = exp(Ad(T) xi).
    #[test]
    fn adjoint_is_conjugation(t in se3(), xi in twist()) {
        let lhs = t * Se3::exp(&xi) * t.inverse();
        prop_assert!(lhs.approx_eq(&Se3::exp(&(t.adjoint() * xi)), 1e-11));
    }

    /// The velocity of a point moving with the frame: the twist in b mapped by Ad agrees with finite
    /// differences of the homogeneous matrix (world twist matrix = Tdot T^-1).
    #[test]
    fn act_motion_is_the_world_velocity(t in se3(), xi in twist()) {
        let h = 1e-6;
        let (tp, tm) = (t * Se3::exp(&(xi * h)), t * Se3::exp(&(xi * -h)));
        let tdot = (tp.to_homogeneous() - tm.to_homogeneous()) / (2.0 * h);
        let world = vee6(&(tdot * t.inverse().to_homogeneous()));
        prop_assert!((world - t.act_motion_vec(&xi)).norm() < 1e-8 * (1.0 + xi.norm()));
    }

    #[test]
    fn interpolate_is_the_geodesic(a in se3(), b in se3(), s in 0.0..1.0f64) {
        prop_assert!(Se3::interpolate(&a, &b, 0.0).approx_eq(&a, 1e-12));
        if a.inv_compose(&b).log().fixed_rows::<3>(3).norm() < PI - 1e-6 {
            prop_assert!(Se3::interpolate(&a, &b, 1.0).approx_eq(&b, 1e-11));
            // constant body twist: m(s)^-1 m(s + 0.1) is the same everywhere
            let step = |x: f64| Se3::interpolate(&a, &b, x).inv_compose(&Se3::interpolate(&a, &b, x + 0.1));
            prop_assert!(step(s).approx_eq(&step(0.0), 1e-10));
            // the midpoint splits it in halves
            let m = Se3::interpolate(&a, &b, 0.5);
            prop_assert!(a.inv_compose(&m).approx_eq(&m.inv_compose(&b), 1e-10));
        }
    }

    /// exp(xi + h e_i) exp(xi)^-1 = exp(h J_l e_i), exp(xi)^-1 exp(xi + h e_i) = exp(h J_r e_i), the
    /// inverses, and the log Jacobians log(T exp(d)) (Jlog6) and log(exp(d) T).
    #[test]
    fn se3_jacobians_match_finite_differences(v in vec3(2.0), w in jac_rotvec()) {
        let xi = Vec6::new(v.x, v.y, v.z, w.x, w.y, w.z);
        let h = 1e-6;
        let t = Se3::exp(&xi);
        let (jl, jr) = (left_jacobian_se3(&xi), right_jacobian_se3(&xi));
        let jlog = t.jlog6();
        let jlog_w = left_jacobian_inv_se3(&t.log());
        for i in 0..6 {
            let mut e = Vec6::zeros();
            e[i] = h;
            let (tp, tm) = (Se3::exp(&(xi + e)), Se3::exp(&(xi - e)));
            let col_l = (tp.compose(&t.inverse()).log() - tm.compose(&t.inverse()).log()) / (2.0 * h);
            let col_r = (t.inv_compose(&tp).log() - t.inv_compose(&tm).log()) / (2.0 * h);
            prop_assert!((col_l - jl.column(i)).norm() < 1e-8, "left col {i}: {col_l} vs {}", jl.column(i));
            prop_assert!((col_r - jr.column(i)).norm() < 1e-8, "right col {i}: {col_r} vs {}", jr.column(i));
            let col_lb = ((t * Se3::exp(&e)).log() - (t * Se3::exp(&-e)).log()) / (2.0 * h);
            let col_lw = ((Se3::exp(&e) * t).log() - (Se3::exp(&-e) * t).log()) / (2.0 * h);
            prop_assert!((col_lb - jlog.column(i)).norm() < 1e-8);
            prop_assert!((col_lw - jlog_w.column(i)).norm() < 1e-8);
        }
        prop_assert!(max_abs(&(left_jacobian_inv_se3(&xi) * jl - Mat6::identity())) < 1e-11);
        prop_assert!(max_abs(&(right_jacobian_inv_se3(&xi) * jr - Mat6::identity())) < 1e-11);
        // J_l = Ad(exp(xi)) J_r
        prop_assert!(max_abs(&(jl - t.adjoint() * jr)) < 1e-11);
    }

    #[test]
    fn from_uniform_and_quaternion_constructors(u in prop::array::uniform6(0.0..1.0f64), q in quat4()) {
        let t = Se3::from_uniform(u, 2.0);
        prop_assert!(is_rotation(&t.rot, 1e-14));
        prop_assert!(t.trans.abs().max() <= 2.0);
        let p = Se3::from_trans_quat(t.trans, q).unwrap();
        prop_assert!(max_abs(&(p.rot - na_quat_matrix(q))) < 1e-14);
        prop_assert!(quat_dist(p.quat(), unit(q)) < 1e-14);
    }
}

// ------------------------------------------------------------------------------------------------------
// Cross products
// ------------------------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(config())]

    #[test]
    fn cross_products_match_matrices(a in vec6(2.0), b in vec6(2.0)) {
        let (m, n) = (Motion::from_vec(&a), Motion::from_vec(&b));
        let f = Force::from_vec(&b);
        let (crm, crf) = (m.cross_motion_matrix(), m.cross_force_matrix());
        prop_assert!((m.cross_motion(&n).to_vec() - crm * b).norm() < 1e-13);
        prop_assert!((m.cross_force(&f).to_vec() - crf * b).norm() < 1e-13);
        prop_assert!(max_abs(&(crf + crm.transpose())) == 0.0);
        // <m x n, f> + <n, m x* f> = 0
        prop_assert!((m.cross_motion(&n).dot(&f) + n.dot(&m.cross_force(&f))).abs() < 1e-12);
    }

    /// crm(xi) is the derivative of the adjoint: d/dt Ad(exp(t xi)) at 0 (finite differences), and
    /// crf(xi) that of the wrench transform.
    #[test]
    fn cross_matrices_are_adjoint_derivatives(xi in vec6(2.0)) {
        let h = 1e-6;
        let d_ad = (Se3::exp(&(xi * h)).adjoint() - Se3::exp(&(xi * -h)).adjoint()) / (2.0 * h);
        prop_assert!(max_abs(&(d_ad - Motion::from_vec(&xi).cross_motion_matrix())) < 1e-8);
        let d_adf = (Se3::exp(&(xi * h)).force_adjoint() - Se3::exp(&(xi * -h)).force_adjoint()) / (2.0 * h);
        prop_assert!(max_abs(&(d_adf - Motion::from_vec(&xi).cross_force_matrix())) < 1e-8);
    }
}

// ------------------------------------------------------------------------------------------------------
// Inertia
// ------------------------------------------------------------------------------------------------------

/// A cloud of point masses (positions in some frame).
fn cloud() -> impl Strategy<Value = Vec<(f64, Vec3)>> {
    prop::collection::vec((0.01..2.0f64, vec3(1.0)), 1..8)
}

/// The inertia of point masses `(m, p)` about the frame's origin, from its definition.
fn cloud_inertia(points: &[(f64, Vec3)]) -> Inertia {
    let mut i = Inertia::zero();
    for (m, p) in points {
        i.mass += m;
        i.h += p * *m;
        i.i_o += (Mat3::identity() * p.norm_squared() - p * p.transpose()) * *m;
    }
    i
}

proptest! {
    #![proptest_config(config())]

    /// Inertia::transform against the point cloud moved to the new frame, and against the 6x6 congruence
    /// I_a = Ad^-T I_b Ad^-1.
    #[test]
    fn inertia_transform(points in cloud(), a_from_b in se3(), v in vec6(2.0)) {
        let ib = cloud_inertia(&points);
        let moved: Vec<(f64, Vec3)> = points.iter().map(|(m, p)| (*m, a_from_b.act_point(p))).collect();
        let ia = ib.transform(&a_from_b);
        let oracle = cloud_inertia(&moved);
        prop_assert!((ia.mass - oracle.mass).abs() < 1e-12);
        prop_assert!((ia.h - oracle.h).norm() < 1e-12);
        prop_assert!(max_abs(&(ia.i_o - oracle.i_o)) < 1e-11);
        let congruence = a_from_b.force_adjoint() * ib.to_matrix() * a_from_b.adjoint_inv();
        prop_assert!(max_abs(&(ia.to_matrix() - congruence)) < 1e-11);
        // momentum and kinetic energy are frame-independent
        let vb = Motion::from_vec(&v);
        let va = a_from_b.act_motion(&vb);
        prop_assert!((ia.mul_motion(&va).to_vec() - a_from_b.act_force(&ib.mul_motion(&vb)).to_vec()).norm() < 1e-11);
        prop_assert!((ia.kinetic_energy(&va) - ib.kinetic_energy(&vb)).abs() < 1e-11);
        prop_assert!((ib.mul_motion(&vb).to_vec() - ib.to_matrix() * v).norm() < 1e-12);
    }

    /// Point clouds are physical; a principal-moments check on random bodies agrees with is_physical.
    #[test]
    fn inertia_is_physical(points in cloud(), moments in vec3(2.0), q in quat4(), c in vec3(1.0), m in -0.5..2.0f64) {
        prop_assert!(cloud_inertia(&points).is_physical());
        let rot = na_quat_matrix(q);
        let d = moments.map(f64::abs);
        let i_c = rot * Mat3::from_diagonal(&d) * rot.transpose();
        let body = Inertia::from_com(m, c, i_c);
        // the textbook criterion: m >= 0, principal moments >= 0 and each at most the sum of the others
        let triangle = d.x <= d.y + d.z && d.y <= d.x + d.z && d.z <= d.x + d.y;
        let margin = (d.y + d.z - d.x).min(d.x + d.z - d.y).min(d.x + d.y - d.z).abs();
        if m.abs() > 1e-6 && margin > 1e-6 {
            prop_assert_eq!(body.is_physical(), m > 0.0 && triangle, "m = {}, d = {}", m, d);
        }
        let neg = Inertia::from_com(1.0, c, rot * Mat3::from_diagonal(&Vec3::new(-0.1 - d.x, 1.0, 1.0)) * rot.transpose());
        prop_assert!(!neg.is_physical());
    }
}

#[test]
fn inertia_is_physical_boundary_cases() {
    // a point mass and a thin rod lie on the boundary and are physical
    assert!(Inertia::from_com(2.0, Vec3::new(0.1, 0.2, 0.3), Mat3::zeros()).is_physical());
    assert!(Inertia::from_com(1.0, Vec3::zeros(), Mat3::from_diagonal(&Vec3::new(1.0, 1.0, 0.0))).is_physical());
    // the triangle inequality violated by a little, or a massless body with inertia, is not
    assert!(!Inertia::from_com(1.0, Vec3::zeros(), Mat3::from_diagonal(&Vec3::new(1.0, 1.0, 2.01))).is_physical());
    assert!(!Inertia::from_com(0.0, Vec3::zeros(), Mat3::identity()).is_physical());
    assert!(Inertia::zero().is_physical());
    let mut skewed = Inertia::from_com(1.0, Vec3::zeros(), Mat3::identity());
    skewed.i_o[(0, 1)] = 0.1;
    assert!(!skewed.is_physical());
    skewed.i_o[(0, 1)] = f64::NAN;
    assert!(!skewed.is_physical());
}

// ------------------------------------------------------------------------------------------------------
// Orientation and pose errors
// ------------------------------------------------------------------------------------------------------

/// A rotation away from the Euler singularities of both rpy and zyz (for the Euler-error tests).
fn regular_rotation() -> impl Strategy<Value = Mat3> {
    (-3.0..3.0f64, -1.3..1.3f64, -3.0..3.0f64).prop_map(|(r, p, y)| rpy_to_matrix(r, p, y)).prop_filter(
        "zyz regular",
        |r| {
            let (_, b, _) = matrix_to_zyz(r);
            b > 0.2 && b < PI - 0.2
        },
    )
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn orientation_errors_vanish_at_the_target(r in rotation()) {
        prop_assert!(orientation_error_rotvec(&r, &r).norm() < 1e-15);
        prop_assert!(orientation_error_axis_angle(&r, &r).norm() < 1e-15);
        prop_assert!(orientation_error_quat(&r, &r).norm() < 1e-15);
        prop_assert!(orientation_error_skew(&r, &r).norm() < 1e-15);
        prop_assert!(orientation_error_rpy(&r, &r).norm() == 0.0);
        prop_assert!(orientation_error_zyz(&r, &r).norm() == 0.0);
        let q = matrix_to_quat(&r);
        prop_assert!(quat_orientation_error(q, q).unwrap().norm() < 1e-15);
        prop_assert!(quat_orientation_error(q.map(|v| -v), q).unwrap().norm() < 1e-15);
    }

    /// Each error against its closed form in terms of log(rd r^T) = theta a: rotvec = theta a,
    /// quaternion = sin(theta/2) a, skew = sin(theta) a = unskew(rd r^T); the raw Siciliano formula is
    /// +- the sign-fixed one and flips with the sign of one quaternion.
    #[test]
    fn orientation_errors_closed_forms(rd in rotation(), a in unit_axis(), t in angle_0_pi()) {
        let r = na_axis_angle(&a, t).transpose() * rd; // rd r^T = exp(t a)
        let e = orientation_error_rotvec(&rd, &r);
        if t < PI - 1e-7 {
            prop_assert!((e - a * t).norm() < 1e-13 * 4.0, "{e} vs {}", a * t);
        }
        let (eq, expect) = (orientation_error_quat(&rd, &r), a * (0.5 * t).sin());
        let dist = if t < PI - 1e-7 { (eq - expect).norm() } else { (eq - expect).norm().min((eq + expect).norm()) };
        prop_assert!(dist < 1e-14 * 4.0, "{eq} vs {expect}");
        prop_assert!((orientation_error_skew(&rd, &r) - a * t.sin()).norm() < 1e-14 * 4.0);
        prop_assert!((orientation_error_skew(&rd, &r) - unskew(&(rd * r.transpose()))).norm() < 1e-15 * 4.0);
        let (qd, qe) = (matrix_to_quat(&rd), matrix_to_quat(&r));
        let raw = quat_orientation_error(qd, qe).unwrap();
        let fixed = orientation_error_quat(&rd, &r);
        prop_assert!((raw - fixed).norm().min((raw + fixed).norm()) < 1e-15 * 4.0);
        let flipped = quat_orientation_error(qd.map(|v| -2.0 * v), qe).unwrap();
        prop_assert!((flipped + raw).norm() < 1e-15 * 4.0);
    }

    /// To first order all errors agree: rotvec = 2 quat = skew = T(phi) euler for r = exp(-d) rd.
    #[test]
    fn orientation_errors_agree_to_first_order(rd in regular_rotation(), a in unit_axis(), k in 3.0..6.0f64) {
        let d = a * 10f64.powf(-k);
        let r = exp_so3(&-d) * rd;
        let eps = d.norm();
        prop_assert!((orientation_error_rotvec(&rd, &r) - d).norm() < 1e-12 * eps + 1e-15);
        prop_assert!((orientation_error_quat(&rd, &r) * 2.0 - d).norm() < eps * eps + 1e-15);
        prop_assert!((orientation_error_skew(&rd, &r) - d).norm() < eps * eps + 1e-15);
        let t_rpy = euler_rate_map(&r, Euler::Rpy);
        let t_zyz = euler_rate_map(&r, Euler::Zyz);
        prop_assert!((t_rpy * orientation_error_rpy(&rd, &r) - d).norm() < 100.0 * eps * eps + 1e-14);
        prop_assert!((t_zyz * orientation_error_zyz(&rd, &r) - d).norm() < 100.0 * eps * eps + 1e-14);
    }

    /// The quaternion error against the log it approximates: |e_q| = sin(|log|/2), same direction.
    #[test]
    fn quaternion_error_vs_log(rd in rotation(), r in rotation()) {
        let w = orientation_error_rotvec(&rd, &r);
        let e = orientation_error_quat(&rd, &r);
        prop_assert!((e.norm() - (0.5 * w.norm()).sin()).abs() < 1e-14);
        if w.norm() > 1e-6 && w.norm() < PI - 1e-6 {
            prop_assert!((e.normalize() - w.normalize()).norm() < 1e-9);
        }
    }

    #[test]
    fn pose_errors(current in se3(), desired in se3()) {
        let e = pose_error_local(&current, &desired);
        prop_assert!((current * Se3::exp(&e)).approx_eq(&desired, 1e-11));
        prop_assert!(pose_error_local(&current, &current).norm() < 1e-14);
        prop_assert!(pose_error_world(&current, &current).norm() < 1e-14);
        let ew = pose_error_world(&current, &desired);
        prop_assert!((ew.fixed_rows::<3>(0) - (desired.trans - current.trans)).norm() < 1e-15);
        if e.fixed_rows::<3>(3).norm() < PI - 1e-3 {
            // d e / d(body twist of current) by central differences
            let h = 1e-6;
            let j = pose_error_local_jacobian(&current, &desired);
            for i in 0..6 {
                let mut d = Vec6::zeros();
                d[i] = h;
                let col = (pose_error_local(&(current * Se3::exp(&d)), &desired)
                    - pose_error_local(&(current * Se3::exp(&-d)), &desired))
                    / (2.0 * h);
                prop_assert!((col - j.column(i)).norm() < 1e-6, "col {i}: {col} vs {}", j.column(i));
            }
            // the world error moves by -[v; J_r^-1 w] under a World twist [v; w] of the current frame
            let eo = Vec3::new(ew[3], ew[4], ew[5]);
            for i in 0..6 {
                let mut d = Vec6::zeros();
                d[i] = h;
                let moved = |s: f64| {
                    let (v, w) = (Vec3::new(d[0], d[1], d[2]) * s, Vec3::new(d[3], d[4], d[5]) * s);
                    Se3::new(exp_so3(&w) * current.rot, current.trans + v)
                };
                let col = (pose_error_world(&moved(1.0), &desired) - pose_error_world(&moved(-1.0), &desired)) / (2.0 * h);
                let wv = Vec3::new(d[3], d[4], d[5]) / h;
                let expect_ang = -(right_jacobian_inv_so3(&eo) * wv);
                let expect = Vec6::new(-d[0] / h, -d[1] / h, -d[2] / h, expect_ang.x, expect_ang.y, expect_ang.z);
                prop_assert!((col - expect).norm() < 1e-6, "world col {i}: {col} vs {expect}");
            }
        }
    }
}

#[test]
fn euler_errors_wrap() {
    let rd = rpy_to_matrix(0.0, 0.0, PI - 0.1);
    let r = rpy_to_matrix(0.0, 0.0, -PI + 0.1);
    let e = orientation_error_rpy(&rd, &r);
    assert!((e - Vec3::new(0.0, 0.0, -0.2)).norm() < 1e-14, "{e}");
    let rd = zyz_to_matrix(-PI + 0.05, 1.0, PI - 0.05);
    let r = zyz_to_matrix(PI - 0.05, 1.0, -PI + 0.05);
    let e = orientation_error_zyz(&rd, &r);
    assert!((e - Vec3::new(0.1, 0.0, -0.1)).norm() < 1e-13, "{e}");
    assert_eq!(wrap_angle(PI), PI);
    assert!((wrap_angle(-PI) - PI).abs() < 1e-15);
    assert!((wrap_angle(7.0) - (7.0 - 2.0 * PI)).abs() < 1e-15);
}
