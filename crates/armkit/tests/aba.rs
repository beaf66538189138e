//! The articulated inertia's change of frame (`ArticulatedInertia::transform`, ABA's pass 2) against its
//! defining identity `M_a (X m) = X* (M_b m)` for every twist `m`, with `X` acting through
//! `Se3::act_motion` / `Se3::act_force` (an independent code path), on random symmetric inertias.

use armkit::algo::ArticulatedInertia;
use armkit::math::{Mat3, Vec3};
use armkit::spatial::{Motion, Se3};

/// A small deterministic generator (xorshift64*), uniform in [-1, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11;
        x as f64 / (1u64 << 52) as f64 - 1.0
    }
    fn vec3(&mut self) -> Vec3 {
        Vec3::new(self.next(), self.next(), self.next())
    }
    fn mat3(&mut self) -> Mat3 {
        Mat3::from_fn(|_, _| self.next())
    }
}

#[test]
fn transform_is_the_congruence_x_star_m_x_inverse() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for _ in 0..200 {
        let (s1, s2) = (rng.mat3(), rng.mat3());
        let m = ArticulatedInertia { ll: s1 + s1.transpose(), la: rng.mat3(), aa: s2 + s2.transpose() };
        let x = Se3::exp(&armkit::math::Vec6::from_fn(|_, _| 2.0 * rng.next()));
        let ma = m.transform(&x);
        // symmetric blocks stay symmetric
        assert!((ma.ll - ma.ll.transpose()).norm() < 1e-12);
        assert!((ma.aa - ma.aa.transpose()).norm() < 1e-12);
        for _ in 0..3 {
            let v = Motion::new(rng.vec3(), rng.vec3());
            let lhs = ma.mul_motion(&x.act_motion(&v));
            let rhs = x.act_force(&m.mul_motion(&v));
            let err = (lhs.lin - rhs.lin).norm() + (lhs.ang - rhs.ang).norm();
            let scale = 1.0 + rhs.lin.norm() + rhs.ang.norm();
            assert!(err < 1e-12 * scale, "err {err} at scale {scale}");
        }
    }
}
