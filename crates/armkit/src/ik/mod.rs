//! Inverse kinematics: a numerical solver for any serial chain ([`solve`]), every distinct solution by
//! restarts and clustering ([`solve_all`]), and closed forms for the UR family and for 6R arms with a
//! spherical wrist ([`analytic`]).
//!
//! # The numerical solver
//!
//! [`solve`] minimises `1/2 e(q)^T W e(q)` over the box `lower <= q <= upper` by a projected
//! Levenberg-Marquardt method (see [`numerical`]). The task error `e = [e_p; e_r]` of the frame at
//! `world_from_frame(q) = (R, p)` against the target `(R_t, p_t)` is, in [`ErrorFrame::World`] (default),
//!
//! `e_p = p_t - p`, `e_r = log(R_t R^T)` (world axes),
//!
//! and in [`ErrorFrame::Local`] the same two vectors in the frame's axes (`R^T e_p`, `log(R^T R_t)`). The
//! per-axis weights `W = diag(w)` act in those axes; a zero weight removes the axis from the task.
//! [`IkMode::Position`] and [`IkMode::Orientation`] zero the angular or linear weights.
//!
//! A returned configuration is always within the joint limits; continuous joints (infinite limits) are
//! wrapped to `(-pi, pi]`. `success` means the masked position error (m) and rotation error (rad) are
//! within their tolerances.

pub mod analytic;
pub mod cluster;
pub mod numerical;

pub use cluster::{solve_all, wrapped_distance};
pub use numerical::{solve, solve_in_place, task_error};

use crate::data::Data;
use crate::math::{Real, Vec6};
use crate::model::Model;
use std::time::Duration;

/// What part of the target pose the solver tracks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IkMode {
    /// Position and orientation (6 task axes).
    Pose,
    /// The frame origin's position only (the angular weights are ignored, taken as 0).
    Position,
    /// The frame's orientation only (the linear weights are ignored, taken as 0).
    Orientation,
}

impl std::str::FromStr for IkMode {
    type Err = crate::Error;
    fn from_str(s: &str) -> crate::Result<Self> {
        match s {
            "pose" => Ok(IkMode::Pose),
            "position" => Ok(IkMode::Position),
            "orientation" => Ok(IkMode::Orientation),
            _ => Err(crate::Error::invalid("mode", format!("'{s}': expected 'pose', 'position' or 'orientation'"))),
        }
    }
}

/// The axes in which the task error and its weights are expressed. See the module docs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorFrame {
    /// World axes: `e = [p_t - p; log(R_t R^T)]`.
    World,
    /// The frame's own axes: `e = [R^T (p_t - p); log(R^T R_t)]`.
    Local,
}

/// Options of the numerical solver. `IkOptions::default()`: full pose, `1e-6` m and rad, up to 1000
/// restarts and [`DEFAULT_MAX_ITERATIONS`] iterations in all, no wall-clock budget. The default budget is
/// counted in iterations so that a result never depends on the machine's load (a batch, a thread pool or a
/// cluster gives the local call's answer, bit for bit); set `max_time` to also stop on the clock (the
/// TRAC-IK protocol's 5 ms, `examples/ik_protocol.rs`).
#[derive(Clone, Debug, PartialEq)]
pub struct IkOptions {
    /// Which part of the pose to track.
    pub mode: IkMode,
    /// Per-axis weights `[x, y, z, rx, ry, rz]` (>= 0) in [`IkOptions::error_frame`] axes; 0 masks an axis.
    pub weights: [Real; 6],
    /// The axes of the error and the weights.
    pub error_frame: ErrorFrame,
    /// Success tolerance on the norm of the (masked) position error, m.
    pub position_tolerance: Real,
    /// Success tolerance on the norm of the (masked) rotation error, rad.
    pub rotation_tolerance: Real,
    /// Optional wall-clock budget of one solve (restarts included); `None` (the default): iterations and
    /// restarts alone bound the solve, so the result is deterministic.
    pub max_time: Option<Duration>,
    /// Total iteration budget of one solve (restarts included).
    pub max_iterations: usize,
    /// Number of random restarts after the seeded run.
    pub max_restarts: usize,
    /// The most iterations of one run before the solver restarts (a run that stalls earlier, see
    /// [`numerical`], restarts then).
    pub iterations_per_restart: usize,
    /// Seed of the restart generator: the same seed gives the same sequence of restarts.
    pub rng_seed: u64,
    /// Initial Levenberg-Marquardt damping `lambda` (in `(J J^T + lambda I)`, units of `J J^T`).
    pub initial_damping: Real,
}

/// The default total iteration budget of one solve (restarts included): an unreachable target costs
/// this many Levenberg-Marquardt iterations (about 10 ms for a 7-joint arm on one core).
pub const DEFAULT_MAX_ITERATIONS: usize = 10_000;

impl Default for IkOptions {
    fn default() -> Self {
        IkOptions {
            mode: IkMode::Pose,
            weights: [1.0; 6],
            error_frame: ErrorFrame::World,
            position_tolerance: 1e-6,
            rotation_tolerance: 1e-6,
            max_time: None,
            max_iterations: DEFAULT_MAX_ITERATIONS,
            max_restarts: 1000,
            iterations_per_restart: 30,
            rng_seed: 0,
            initial_damping: 1e-1,
        }
    }
}

impl IkOptions {
    /// The effective weights: [`IkOptions::weights`] with the axes outside [`IkOptions::mode`] zeroed.
    pub fn effective_weights(&self) -> [Real; 6] {
        let mut w = self.weights;
        match self.mode {
            IkMode::Pose => {}
            IkMode::Position => w[3..].fill(0.0),
            IkMode::Orientation => w[..3].fill(0.0),
        }
        w
    }
}

/// The outcome of one numerical solve.
#[derive(Clone, Debug, PartialEq)]
pub struct IkResult {
    /// The configuration found (the best one when `success` is false), `nq`, always within limits.
    pub q: Vec<Real>,
    /// True when both tolerances are met (and the limits hold, which they always do).
    pub success: bool,
    /// Solver iterations, all runs together.
    pub iterations: usize,
    /// Random restarts used (0 when the seeded run converged).
    pub restarts: usize,
    /// Norm of the masked position error at `q`, m.
    pub position_error: Real,
    /// Norm of the masked rotation error at `q`, rad.
    pub rotation_error: Real,
}

/// The statistics of [`solve_in_place`] (an [`IkResult`] without the configuration, which stays in the
/// workspace: [`IkWorkspace::solution`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkStats {
    /// See [`IkResult::success`].
    pub success: bool,
    /// See [`IkResult::iterations`].
    pub iterations: usize,
    /// See [`IkResult::restarts`].
    pub restarts: usize,
    /// See [`IkResult::position_error`].
    pub position_error: Real,
    /// See [`IkResult::rotation_error`].
    pub rotation_error: Real,
}

/// A tiny deterministic generator (SplitMix64, Steele, Lea and Flood, OOPSLA 2014) for restarts.
#[derive(Clone, Debug)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        SplitMix64 { state: seed }
    }
    /// The next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[0, 1)`.
    #[inline]
    pub fn next_f64(&mut self) -> Real {
        (self.next_u64() >> 11) as Real * (1.0 / (1u64 << 53) as Real)
    }
    /// Uniform in `[lo, hi)`.
    #[inline]
    pub fn uniform(&mut self, lo: Real, hi: Real) -> Real {
        lo + (hi - lo) * self.next_f64()
    }
}

/// Every buffer of a numerical solve, sized once from the model: a solve allocates nothing after
/// [`IkWorkspace::new`]. One workspace per thread.
#[derive(Clone, Debug)]
pub struct IkWorkspace {
    /// Kinematics scratch.
    pub data: Data,
    pub(crate) nq: usize,
    /// Search box per coordinate (`-inf, inf` for continuous joints).
    pub(crate) lower: Vec<Real>,
    pub(crate) upper: Vec<Real>,
    /// The sampling box of restarts (continuous joints sample `[-pi, pi)`).
    pub(crate) sample_lo: Vec<Real>,
    pub(crate) sample_hi: Vec<Real>,
    pub(crate) q: Vec<Real>,
    pub(crate) q_trial: Vec<Real>,
    pub(crate) best: Vec<Real>,
    pub(crate) dq: Vec<Real>,
    pub(crate) grad: Vec<Real>,
    pub(crate) free: Vec<bool>,
    /// The weighted Jacobian `W^(1/2) J` of the current iterate, frozen columns zeroed.
    pub(crate) jw: Vec<Vec6>,
    pub(crate) rng: SplitMix64,
}

impl IkWorkspace {
    /// A workspace for `model`.
    pub fn new(model: &Model) -> Self {
        let nq = model.nq;
        let mut sample_lo = model.lower.clone();
        let mut sample_hi = model.upper.clone();
        for k in 0..nq {
            if !model.is_bounded(k) {
                sample_lo[k] = -std::f64::consts::PI;
                sample_hi[k] = std::f64::consts::PI;
            }
        }
        IkWorkspace {
            data: Data::new(model),
            nq,
            lower: model.lower.clone(),
            upper: model.upper.clone(),
            sample_lo,
            sample_hi,
            q: vec![0.0; nq],
            q_trial: vec![0.0; nq],
            best: vec![0.0; nq],
            dq: vec![0.0; nq],
            grad: vec![0.0; nq],
            free: vec![true; nq],
            jw: vec![Vec6::zeros(); nq],
            rng: SplitMix64::new(0),
        }
    }

    /// The configuration of the last [`solve_in_place`], `nq` entries.
    pub fn solution(&self) -> &[Real] {
        &self.best
    }

    /// True when this workspace was sized for `model`.
    pub fn fits(&self, model: &Model) -> bool {
        self.nq == model.nq && self.data.fits(model)
    }
}

/// The mid-limit configuration: `(lower + upper) / 2` per coordinate, 0 for an unbounded one.
pub fn mid_limits(model: &Model) -> Vec<Real> {
    (0..model.nq).map(|k| if model.is_bounded(k) { 0.5 * (model.lower[k] + model.upper[k]) } else { 0.0 }).collect()
}

/// `x` wrapped to `(-pi, pi]`.
#[inline]
pub fn wrap_angle(x: Real) -> Real {
    use std::f64::consts::{PI, TAU};
    let w = x - TAU * ((x + PI) / TAU).floor();
    if w <= -PI {
        w + TAU
    } else {
        w
    }
}
