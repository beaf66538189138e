//! The cost terms of the optimal-control problems of [`crate::optimize::ddp`]: values, gradients and
//! Gauss-Newton Hessians at a knot.
//!
//! Every term is a weighted least-squares residual, `l = w / 2 sum_i a_i r_i^2` (`w` the term's weight,
//! `a_i >= 0` its per-residual weights; Crocoddyl's `CostModelResidual` with a weighted quadratic
//! activation), so its gradient is `R^T diag(a) r w` and its Gauss-Newton Hessian `R^T diag(a) R w`,
//! `R = d r / d(x, u)` the residual Jacobian. The state is `x = [q; qd]` (`2 nq`), the control `u = tau`
//! (`nq`, N m). The residuals:
//!
//! - [`CostKind::State`]: `r = x - x_ref`;
//! - [`CostKind::Control`]: `r = u - u_ref`;
//! - [`CostKind::FramePosition`]: `r = p_f(q) - p_ref`, the frame origin in world axes (m), `R = J_v`, the
//!   linear rows of the world-aligned frame Jacobian;
//! - [`CostKind::FrameOrientation`]: `r = log(R_ref^T R_f(q))` (the rotation vector of the frame's
//!   orientation relative to the target, in the target's axes, rad), `R = J_r^-1(r) R_f^T J_w`
//!   (the SO(3) log's body-side Jacobian times the angular rows of the local frame Jacobian);
//! - [`CostKind::JointLimits`]: the quadratic barrier `r_i = q_i - clamp(q_i, lower_i, upper_i)` (zero
//!   inside the limits; Crocoddyl's `ActivationModelQuadraticBarrier` on the configuration).
//!
//! A term applies at the running knots with weight `weight` (the stage cost is `dt l(x, u)`, as in the
//! Euler discretisation of `int l dt`) and at the terminal knot with `terminal_weight` (no `dt`; a control
//! term has no terminal part).

use crate::algo::jacobian::{frame_jacobian_after_fk, Reference};
use crate::algo::kinematics::forward_kinematics;
use crate::data::Data;
use crate::math::{DMat, DVec, Mat3, Mat6X, Real, Vec3};
use crate::model::Model;
use crate::spatial::rotation::{log_so3, right_jacobian_inv_so3};
use crate::{Error, Result};

/// What a cost term penalises (see the module docs for each residual).
#[derive(Clone, Debug, PartialEq)]
pub enum CostKind {
    /// `r = [q - q_ref; qd - qd_ref]`, per-residual weights `weights` (`2 nq`).
    State {
        /// The target configuration (`nq`, rad or m).
        q_ref: Vec<Real>,
        /// The target velocity (`nq`).
        qd_ref: Vec<Real>,
        /// Per-residual weights (`2 nq`, `>= 0`).
        weights: Vec<Real>,
    },
    /// `r = u - u_ref`, per-residual weights `weights` (`nq`).
    Control {
        /// The reference torque (`nq`, N m).
        u_ref: Vec<Real>,
        /// Per-residual weights (`nq`, `>= 0`).
        weights: Vec<Real>,
    },
    /// `r = p_f(q) - target` in world axes (m).
    FramePosition {
        /// The frame's index in `model.frames`.
        frame: usize,
        /// The target position in world axes (m).
        target: Vec3,
        /// Per-axis weights (`>= 0`).
        weights: Vec3,
    },
    /// `r = log(target^T R_f(q))`, target axes (rad).
    FrameOrientation {
        /// The frame's index in `model.frames`.
        frame: usize,
        /// The target orientation (world from frame, a rotation matrix).
        target: Mat3,
        /// Per-axis weights (`>= 0`).
        weights: Vec3,
    },
    /// The quadratic barrier `r_i = q_i - clamp(q_i, lower_i, upper_i)` (`nq`).
    JointLimits {
        /// Lower bounds (`nq`, may be `-inf`).
        lower: Vec<Real>,
        /// Upper bounds (`nq`, may be `+inf`).
        upper: Vec<Real>,
        /// Per-coordinate weights (`nq`, `>= 0`).
        weights: Vec<Real>,
    },
}

/// One cost term: `weight * l(x, u)` at the running knots, `terminal_weight * l(x)` at the last one.
#[derive(Clone, Debug, PartialEq)]
pub struct Cost {
    /// The residual and its per-residual weights.
    pub kind: CostKind,
    /// The running weight (`>= 0`); the stage cost is `dt * weight * l`.
    pub weight: Real,
    /// The terminal weight (`>= 0`).
    pub terminal_weight: Real,
}

fn check_weights(what: &str, w: &[Real]) -> Result<()> {
    if w.iter().any(|a| !(a.is_finite() && *a >= 0.0)) {
        return Err(Error::invalid(what, "weights must be finite and >= 0"));
    }
    Ok(())
}

impl Cost {
    /// Checks the term against `model`: lengths, finite targets, non-negative finite weights, a frame
    /// index in range, a rotation matrix target, `lower <= upper`.
    pub fn validate(&self, model: &Model) -> Result<()> {
        let nq = model.nq;
        check_weights("cost weight", &[self.weight, self.terminal_weight])?;
        match &self.kind {
            CostKind::State { q_ref, qd_ref, weights } => {
                crate::error::check_vector("state cost q_ref", q_ref, nq)?;
                crate::error::check_vector("state cost qd_ref", qd_ref, nq)?;
                if weights.len() != 2 * nq {
                    return Err(Error::length("state cost weights", 2 * nq, weights.len()));
                }
                check_weights("state cost", weights)
            }
            CostKind::Control { u_ref, weights } => {
                crate::error::check_vector("control cost reference", u_ref, nq)?;
                if weights.len() != nq {
                    return Err(Error::length("control cost weights", nq, weights.len()));
                }
                check_weights("control cost", weights)
            }
            CostKind::FramePosition { frame, target, weights } => {
                if *frame >= model.frames.len() {
                    return Err(Error::invalid("frame", format!("index {frame} out of range")));
                }
                crate::error::check_finite("frame position target", target.as_slice())?;
                check_weights("frame position cost", weights.as_slice())
            }
            CostKind::FrameOrientation { frame, target, weights } => {
                if *frame >= model.frames.len() {
                    return Err(Error::invalid("frame", format!("index {frame} out of range")));
                }
                crate::error::check_finite("frame orientation target", target.as_slice())?;
                let ortho = (target.transpose() * target - Mat3::identity()).abs().max();
                if ortho > 1e-6 || target.determinant() < 0.0 {
                    return Err(Error::invalid("frame orientation target", "not a rotation matrix"));
                }
                check_weights("frame orientation cost", weights.as_slice())
            }
            CostKind::JointLimits { lower, upper, weights } => {
                for (what, v) in
                    [("limit cost lower", lower), ("limit cost upper", upper), ("limit cost weights", weights)]
                {
                    if v.len() != nq {
                        return Err(Error::length(what, nq, v.len()));
                    }
                }
                if lower.iter().chain(upper).any(|v| v.is_nan()) || lower.iter().zip(upper).any(|(l, u)| l > u) {
                    return Err(Error::invalid("limit cost", "bounds must satisfy lower <= upper"));
                }
                check_weights("limit cost", weights)
            }
        }
    }

    /// Whether the term needs the frame placements and Jacobians.
    fn needs_kinematics(&self) -> bool {
        matches!(self.kind, CostKind::FramePosition { .. } | CostKind::FrameOrientation { .. })
    }
}

/// The derivatives of a knot's cost (Gauss-Newton: the cross term `l_xu` of these residuals is zero).
#[derive(Clone, Debug)]
pub struct CostDerivatives {
    /// `d l / dx` (`2 nq`).
    pub lx: DVec,
    /// `d l / du` (`nq`).
    pub lu: DVec,
    /// The Gauss-Newton `d^2 l / dx^2` (`2 nq x 2 nq`).
    pub lxx: DMat,
    /// `d^2 l / du^2` (`nq x nq`).
    pub luu: DMat,
}

impl CostDerivatives {
    /// Zeroed buffers for `nq` coordinates.
    pub fn new(nq: usize) -> Self {
        CostDerivatives {
            lx: DVec::zeros(2 * nq),
            lu: DVec::zeros(nq),
            lxx: DMat::zeros(2 * nq, 2 * nq),
            luu: DMat::zeros(nq, nq),
        }
    }

    fn clear(&mut self) {
        self.lx.fill(0.0);
        self.lu.fill(0.0);
        self.lxx.fill(0.0);
        self.luu.fill(0.0);
    }
}

/// The cost of one knot, `sum_terms scale * w * l(x, u)` (`scale = dt` and the running weights for a running
/// knot, `u = Some`; `scale = 1` and the terminal weights for the terminal knot, `u = None`), and with
/// `derivs` its gradient and Gauss-Newton Hessian (overwritten, same scaling).
///
/// `x` has `2 nq` entries, `u` `nq`. Uses `data`'s kinematic buffers (placements, Jacobian) when a frame
/// term is present. Allocation-free.
pub fn knot_cost(
    model: &Model,
    data: &mut Data,
    costs: &[Cost],
    x: &[Real],
    u: Option<&[Real]>,
    scale: Real,
    mut derivs: Option<&mut CostDerivatives>,
) -> Real {
    let nq = model.nq;
    let q = &x[..nq];
    if let Some(d) = derivs.as_deref_mut() {
        d.clear();
    }
    if costs.iter().any(Cost::needs_kinematics) {
        forward_kinematics(model, data, q);
    }
    let mut total = 0.0;
    for c in costs {
        let w = scale * if u.is_some() { c.weight } else { c.terminal_weight };
        if w == 0.0 {
            continue;
        }
        match &c.kind {
            CostKind::State { q_ref, qd_ref, weights } => {
                for i in 0..2 * nq {
                    // r_i = x_i - x_ref_i; l = w a_i r_i^2 / 2
                    let r = x[i] - if i < nq { q_ref[i] } else { qd_ref[i - nq] };
                    let a = w * weights[i];
                    total += 0.5 * a * r * r;
                    if let Some(d) = derivs.as_deref_mut() {
                        d.lx[i] += a * r;
                        d.lxx[(i, i)] += a;
                    }
                }
            }
            CostKind::Control { u_ref, weights } => {
                let Some(u) = u else { continue };
                for i in 0..nq {
                    let r = u[i] - u_ref[i];
                    let a = w * weights[i];
                    total += 0.5 * a * r * r;
                    if let Some(d) = derivs.as_deref_mut() {
                        d.lu[i] += a * r;
                        d.luu[(i, i)] += a;
                    }
                }
            }
            CostKind::JointLimits { lower, upper, weights } => {
                for i in 0..nq {
                    // r_i = q_i - clamp(q_i, lo, hi): nonzero only outside the limits
                    let r = q[i] - q[i].clamp(lower[i], upper[i]);
                    if r == 0.0 {
                        continue;
                    }
                    let a = w * weights[i];
                    total += 0.5 * a * r * r;
                    if let Some(d) = derivs.as_deref_mut() {
                        d.lx[i] += a * r;
                        d.lxx[(i, i)] += a;
                    }
                }
            }
            CostKind::FramePosition { frame, target, weights } => {
                let world_from_frame = crate::algo::kinematics::frame_placement(model, data, *frame);
                // r = p_f - p_ref
                let r = world_from_frame.trans - target;
                let ar = r.component_mul(weights) * w;
                total += 0.5 * r.dot(&ar);
                if let Some(d) = derivs.as_deref_mut() {
                    frame_jacobian_after_fk(model, data, *frame, Reference::World);
                    // l_q = J_v^T diag(a) r, l_qq = J_v^T diag(a) J_v
                    accumulate_gauss_newton(&data.jacobian, 0, &Mat3::identity(), &ar, weights, w, d, nq);
                }
            }
            CostKind::FrameOrientation { frame, target, weights } => {
                let world_from_frame = crate::algo::kinematics::frame_placement(model, data, *frame);
                // r = log(R_ref^T R_f)
                let r = log_so3(&(target.transpose() * world_from_frame.rot));
                let ar = r.component_mul(weights) * w;
                total += 0.5 * r.dot(&ar);
                if let Some(d) = derivs.as_deref_mut() {
                    frame_jacobian_after_fk(model, data, *frame, Reference::World);
                    // R = J_r^-1(r) R_f^T J_w: the body-side log Jacobian on the local angular rows
                    let map = right_jacobian_inv_so3(&r) * world_from_frame.rot.transpose();
                    accumulate_gauss_newton(&data.jacobian, 3, &map, &ar, weights, w, d, nq);
                }
            }
        }
    }
    total
}

/// Adds `R^T ar` to `l_q` and `R^T diag(w a) R` to `l_qq` for the residual Jacobian
/// `R = map * J[row0..row0 + 3, :]` (`3 x nq`).
#[allow(clippy::too_many_arguments)]
fn accumulate_gauss_newton(
    jacobian: &Mat6X,
    row0: usize,
    map: &Mat3,
    ar: &Vec3,
    weights: &Vec3,
    w: Real,
    d: &mut CostDerivatives,
    nq: usize,
) {
    for j in 0..nq {
        let cj = map * Vec3::new(jacobian[(row0, j)], jacobian[(row0 + 1, j)], jacobian[(row0 + 2, j)]);
        d.lx[j] += cj.dot(ar);
        let acj = cj.component_mul(weights) * w;
        for i in 0..=j {
            let ci = map * Vec3::new(jacobian[(row0, i)], jacobian[(row0 + 1, i)], jacobian[(row0 + 2, i)]);
            let h = ci.dot(&acj);
            d.lxx[(i, j)] += h;
            if i != j {
                d.lxx[(j, i)] += h;
            }
        }
    }
}
