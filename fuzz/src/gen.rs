//! Decoding fuzzer bytes into hostile but mostly plausible values: every number is a plausible value
//! in its range most of the time, and otherwise an edge value (0, -0, huge, tiny, NaN, infinities) or
//! a raw bit pattern.

use std::sync::{Arc, OnceLock};

use arbitrary::Unstructured;
use armkit::math::{Mat3, Mat6, Real, Vec3, Vec6};
use armkit::model::dh::{DhConvention, DhRow};
use armkit::spatial::Se3;
use armkit::Model;

/// Values at the edges of `f64` that have found bugs before (issue 20: 1e308 geometry, 1e-300 steps).
pub const EDGES: [Real; 16] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    1e-300,
    -1e-300,
    1e-12,
    1e12,
    1e155,
    1e300,
    1e308,
    Real::MAX,
    Real::MIN_POSITIVE,
    Real::NAN,
    Real::INFINITY,
    Real::NEG_INFINITY,
];

/// The fuzzer's reader over the input bytes.
pub struct Gen<'a> {
    /// The undecoded bytes.
    pub u: Unstructured<'a>,
    /// False once a value outside `[lo, hi]` (an edge or raw bits) was produced.
    pub plausible: bool,
}

impl<'a> Gen<'a> {
    /// A reader over `bytes`.
    pub fn new(bytes: &'a [u8]) -> Self {
        Gen { u: Unstructured::new(bytes), plausible: true }
    }

    /// A byte (0 once the input is exhausted).
    pub fn byte(&mut self) -> u8 {
        self.u.arbitrary().unwrap_or(0)
    }

    /// An integer in `0..n` (`n >= 1`).
    pub fn below(&mut self, n: usize) -> usize {
        self.u.choose_index(n).unwrap_or(0)
    }

    /// A boolean.
    pub fn flag(&mut self) -> bool {
        self.byte() & 1 == 1
    }

    /// A number in `[lo, hi]` (probability 7/8) or a hostile one (1/16 an edge, 1/16 raw bits).
    pub fn real(&mut self, lo: Real, hi: Real) -> Real {
        let tag = self.byte();
        match tag % 16 {
            0 => {
                self.plausible = false;
                EDGES[(tag / 16) as usize % EDGES.len()]
            }
            1 => {
                self.plausible = false;
                Real::from_bits(self.u.arbitrary().unwrap_or(0))
            }
            _ => {
                let s: u16 = self.u.arbitrary().unwrap_or(0);
                lo + (hi - lo) * (s as Real / u16::MAX as Real)
            }
        }
    }

    /// A vector of `n` numbers in `[lo, hi]`.
    pub fn reals(&mut self, n: usize, lo: Real, hi: Real) -> Vec<Real> {
        (0..n).map(|_| self.real(lo, hi)).collect()
    }

    /// A 3-vector in `[lo, hi]^3`.
    pub fn vec3(&mut self, lo: Real, hi: Real) -> Vec3 {
        Vec3::new(self.real(lo, hi), self.real(lo, hi), self.real(lo, hi))
    }

    /// A 6-vector in `[lo, hi]^6`.
    pub fn vec6(&mut self, lo: Real, hi: Real) -> Vec6 {
        Vec6::from_iterator((0..6).map(|_| self.real(lo, hi)))
    }

    /// A 6x6 gain: mostly diagonal in `[lo, hi]`, sometimes a full (possibly asymmetric) matrix.
    pub fn gain6(&mut self, lo: Real, hi: Real) -> Mat6 {
        if self.below(4) == 0 {
            Mat6::from_iterator((0..36).map(|_| self.real(-hi, hi)))
        } else {
            Mat6::from_diagonal(&self.vec6(lo, hi))
        }
    }

    /// A pose: position in `[-1, 1]^3` m, roll-pitch-yaw in `[-4, 4]^3` rad.
    pub fn pose(&mut self) -> Se3 {
        let p = self.vec3(-1.0, 1.0);
        let rpy = self.vec3(-4.0, 4.0);
        Se3::from_xyz_rpy(p, rpy)
    }

    /// A 3x3 symmetric inertia-like matrix (diagonal in `[0, hi]` plus small off-diagonal terms).
    pub fn inertia3(&mut self, hi: Real) -> Mat3 {
        let d = self.vec3(0.0, hi);
        let o = self.vec3(-0.1 * hi, 0.1 * hi);
        Mat3::new(d.x, o.x, o.y, o.x, d.y, o.z, o.y, o.z, d.z)
    }
}

/// The embedded robots, loaded once.
pub fn embedded() -> &'static [Arc<Model>] {
    static MODELS: OnceLock<Vec<Arc<Model>>> = OnceLock::new();
    MODELS.get_or_init(|| {
        armkit::models::names()
            .iter()
            .map(|n| Arc::new(armkit::models::load(n).expect("the embedded models load")))
            .collect()
    })
}

/// A robot: an embedded one (3 of 4 inputs) or a fuzzed 1-4 row DH table (`None` when it is refused).
pub fn robot(g: &mut Gen<'_>) -> Option<Arc<Model>> {
    let models = embedded();
    let pick = g.below(models.len() + 2);
    if pick < models.len() {
        return Some(models[pick].clone());
    }
    let n = 1 + g.below(4);
    let mut rows = Vec::with_capacity(n);
    for _ in 0..n {
        let mut row = DhRow::revolute(g.real(-1.0, 1.0), g.real(-3.2, 3.2), g.real(-1.0, 1.0), g.real(-3.2, 3.2));
        row.prismatic = g.below(4) == 0;
        if g.flag() {
            let lo = g.real(-3.0, 0.0);
            row.limits = Some((lo, lo + g.real(0.0, 6.0)));
        }
        if g.flag() {
            row.effort = g.real(0.0, 200.0);
        }
        row.inertial = Some((g.real(0.0, 10.0), g.vec3(-0.5, 0.5), g.inertia3(0.5)));
        row.armature = g.real(0.0, 0.1);
        row.damping = g.real(0.0, 1.0);
        row.friction = g.real(0.0, 1.0);
        rows.push(row);
    }
    let convention = if g.flag() { DhConvention::Standard } else { DhConvention::Modified };
    armkit::models::from_dh("fuzzed", &rows, convention).ok().map(Arc::new)
}

/// A frame index: mostly the end effector, sometimes any frame, rarely out of range.
pub fn frame(g: &mut Gen<'_>, model: &Model) -> usize {
    match g.below(8) {
        0 => model.frames.len() + g.below(3),
        1..=2 => g.below(model.frames.len()),
        _ => model.end_effector,
    }
}

/// A configuration near the neutral one (`|dq| <= span`), with hostile entries now and then.
pub fn configuration(g: &mut Gen<'_>, model: &Model, span: Real) -> Vec<Real> {
    model.neutral().into_iter().map(|q| q + g.real(-span, span)).collect()
}

/// True when `ARMKIT_FUZZ_TRACE` is set: the targets then print their scenario (for replaying a finding).
pub fn tracing() -> bool {
    std::env::var_os("ARMKIT_FUZZ_TRACE").is_some()
}

/// Panics with the name and values when a slice holds a non-finite number.
pub fn assert_finite(what: &str, v: &[Real]) {
    assert!(v.iter().all(|x| x.is_finite()), "{what}: Ok with a non-finite output {v:?}");
}
