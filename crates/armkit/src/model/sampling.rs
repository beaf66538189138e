//! Seeded uniform sampling of configurations within the joint limits.
//!
//! The generator is splitmix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number generators",
//! OOPSLA 2014): small, fast, and good enough for sampling; the same seed gives the same samples on every
//! machine.

use crate::math::Real;
use crate::model::Model;

/// splitmix64, a seedable 64-bit generator.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator started from `seed`.
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    /// The next 64 random bits: `z = s += 0x9E37..; z = (z ^ z >> 30) * ..; ...`.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)` (the top 53 bits over 2^53).
    pub fn uniform(&mut self) -> Real {
        (self.next_u64() >> 11) as Real * (1.0 / (1u64 << 53) as Real)
    }
}

/// The sampling interval of coordinate `k`: its limits; a joint bounded on one side only, a 2 pi window
/// from its bound; an unbounded joint, `[-pi, pi]`.
pub fn sampling_range(model: &Model, k: usize) -> (Real, Real) {
    let tau = std::f64::consts::TAU;
    let (lo, hi) = (model.lower[k], model.upper[k]);
    match (lo.is_finite(), hi.is_finite()) {
        (true, true) => (lo, hi),
        (true, false) => (lo, lo + tau),
        (false, true) => (hi - tau, hi),
        (false, false) => (-std::f64::consts::PI, std::f64::consts::PI),
    }
}

/// Fills `out` (`n * nq` scalars, row-major `(n, nq)`) with configurations uniform within
/// [`sampling_range`], deterministic for `seed`: `q_k = lo_k + (hi_k - lo_k) u`, `u ~ U[0, 1)`.
pub fn random_configurations(model: &Model, seed: u64, out: &mut [Real]) {
    let mut rng = SplitMix64::new(seed ^ 0x6A09_E667_F3BC_C908);
    let ranges: Vec<(Real, Real)> = (0..model.nq).map(|k| sampling_range(model, k)).collect();
    for row in out.chunks_exact_mut(model.nq.max(1)) {
        for (x, (lo, hi)) in row.iter_mut().zip(&ranges) {
            *x = lo + (hi - lo) * rng.uniform();
        }
    }
}
