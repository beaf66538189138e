//! Seeded uniform sampling of configurations within the joint limits.
//!
//! The generator is the IK restarts' splitmix64 ([`crate::ik::SplitMix64`]): the same seed gives the same
//! samples on every machine.

use crate::ik::SplitMix64;
use crate::math::Real;
use crate::model::Model;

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
            *x = lo + (hi - lo) * rng.next_f64();
        }
    }
}
