//! The numerical solver: projected Levenberg-Marquardt with adaptive damping, a backtracking line search,
//! an active set for the joint limits, and seeded random restarts under an iteration budget (and an optional wall-clock one).
//!
//! One iteration at `q` with weighted Jacobian `A = W^(1/2) J` (the Jacobian of the error's axes, see
//! [`crate::ik`]) and weighted error `r = W^(1/2) e`:
//! 1. active set: a joint at a bound whose gradient `g = A^T r` points out of the box is frozen;
//! 2. step: `dq_F = A_F^T (A_F A_F^T + lambda I)^-1 (r - A_C dq_C)`, a 6x6 Cholesky solve; every free joint
//!    whose step leaves the box is clamped to its bound (moved to the set `C`) and the step is solved again
//!    for the others;
//! 3. line search: `q + alpha dq` for `alpha = 1, 1/2`; the first that lowers `|r|^2` is accepted and
//!    `lambda` shrinks; when none does, `lambda` grows by `beta` and the iterate stays.
//!
//! A run that stalls (cost not halved over the last 3 iterations, damping at its ceiling, or
//! [`IkOptions::iterations_per_restart`] iterations without convergence) is followed by a restart from a
//! uniformly random configuration within limits.

use super::{wrap_angle, ErrorFrame, IkOptions, IkResult, IkStats, IkWorkspace, SplitMix64};
use crate::algo::{forward_kinematics, frame_jacobian_after_fk, frame_placement, Reference};
use crate::math::{Mat6, Real, Vec3, Vec6};
use crate::model::Model;
use crate::spatial::rotation::log_so3;
use crate::spatial::Se3;
use crate::{Error, Result};
use std::time::Instant;

/// Damping grows by this factor on a rejected step.
const BETA_GROW: Real = 10.0;
/// Damping shrinks by this factor on an accepted step.
const BETA_SHRINK: Real = 0.25;
const LAMBDA_MIN: Real = 1e-9;
const LAMBDA_MAX: Real = 1e6;
/// A run stalls when its cost has not fallen below `STALL_RATIO` times its value `STALL_WINDOW`
/// iterations ago: a run heading for a solution gains far more (Levenberg-Marquardt converges
/// superlinearly near a zero-residual minimum), one stuck at a local minimum or a limit gains almost nothing.
const STALL_WINDOW: usize = 3;
const STALL_RATIO: Real = 0.5;
/// The largest joint step of one iteration, rad or m (the whole step is scaled down to it).
const MAX_STEP: Real = 2.0;

/// Solves the inverse kinematics of `frame` for `target` (`world_from_frame`); see [`crate::ik`].
///
/// `seed` (`nq`, within limits; default the mid-limit configuration) is the first starting point.
/// Errors: a workspace sized for another model, an unknown frame index, a non-finite or non-rigid
/// target, a seed of the wrong length, non-finite or outside the limits, invalid options. An
/// unreachable target is not an error: it returns `success = false` with the best configuration found.
pub fn solve(
    model: &Model,
    ws: &mut IkWorkspace,
    target: &Se3,
    frame: usize,
    seed: Option<&[Real]>,
    opts: &IkOptions,
) -> Result<IkResult> {
    let s = solve_in_place(model, ws, target, frame, seed, opts)?;
    Ok(IkResult {
        q: ws.best.clone(),
        success: s.success,
        iterations: s.iterations,
        restarts: s.restarts,
        position_error: s.position_error,
        rotation_error: s.rotation_error,
    })
}

/// [`solve`] without allocating: the configuration is left in [`IkWorkspace::solution`].
pub fn solve_in_place(
    model: &Model,
    ws: &mut IkWorkspace,
    target: &Se3,
    frame: usize,
    seed: Option<&[Real]>,
    opts: &IkOptions,
) -> Result<IkStats> {
    validate(model, ws, target, frame, seed, opts)?;
    let start = Instant::now();
    let weights = opts.effective_weights();
    let mut w_sqrt = Vec6::zeros();
    for i in 0..6 {
        w_sqrt[i] = weights[i].sqrt();
    }
    let nq = ws.nq;
    match seed {
        Some(s) => ws.q.copy_from_slice(s),
        None => {
            for k in 0..nq {
                ws.q[k] = if model.is_bounded(k) { 0.5 * (model.lower[k] + model.upper[k]) } else { 0.0 };
            }
        }
    }
    ws.rng = SplitMix64::new(opts.rng_seed);
    let mut best_cost = Real::INFINITY;
    let mut best_error = Vec6::zeros();
    let mut iterations = 0;
    let mut restarts = 0;
    let mut success = false;
    loop {
        let (converged, cost, iters, e) = run(model, ws, target, frame, &w_sqrt, &weights, opts, start, iterations);
        iterations += iters;
        // the first run is always kept (its cost may be infinite for a far target), then any better one
        if restarts == 0 || cost < best_cost {
            best_cost = cost;
            best_error = e;
            ws.best.copy_from_slice(&ws.q);
        }
        if converged {
            success = true;
            break;
        }
        if restarts >= opts.max_restarts || iterations >= opts.max_iterations || out_of_time(opts, start) {
            break;
        }
        restarts += 1;
        for k in 0..nq {
            ws.q[k] = ws.rng.uniform(ws.sample_lo[k], ws.sample_hi[k]);
        }
    }
    // continuous joints back to (-pi, pi]; bounded ones are in the box by construction
    for k in 0..nq {
        if !model.is_bounded(k) && model.kinds[model.coord_joint[k]].is_revolute() {
            ws.best[k] = wrap_angle(ws.best[k]);
        }
        debug_assert!(ws.best[k] >= model.lower[k] && ws.best[k] <= model.upper[k]);
    }
    // the error of the best iterate (wrapping a continuous joint by 2 pi leaves the pose as it is)
    let (position_error, rotation_error) = masked_errors(&best_error, &weights);
    Ok(IkStats { success, iterations, restarts, position_error, rotation_error })
}

fn validate(
    model: &Model,
    ws: &IkWorkspace,
    target: &Se3,
    frame: usize,
    seed: Option<&[Real]>,
    opts: &IkOptions,
) -> Result<()> {
    if !ws.fits(model) {
        return Err(Error::invalid(
            "workspace",
            format!("sized for another model (nq = {}, model nq = {})", ws.nq, model.nq),
        ));
    }
    if frame >= model.frames.len() {
        return Err(Error::UnknownName {
            kind: "frame",
            name: format!("#{frame}"),
            hint: format!(" (the model has {} frames)", model.frames.len()),
        });
    }
    check_target(target)?;
    if let Some(s) = seed {
        crate::error::check_vector("seed", s, model.nq)?;
        if let Some(k) = (0..model.nq).find(|&k| s[k] < model.lower[k] || s[k] > model.upper[k]) {
            return Err(Error::invalid(
                "seed",
                format!(
                    "coordinate {} ('{}') = {} is outside its limits [{}, {}]",
                    k, model.coord_names[k], s[k], model.lower[k], model.upper[k]
                ),
            ));
        }
    }
    if opts.weights.iter().any(|w| !w.is_finite() || *w < 0.0) {
        return Err(Error::invalid("weights", "must be finite and >= 0"));
    }
    if opts.effective_weights().iter().all(|w| *w == 0.0) {
        return Err(Error::invalid("weights", "every task axis is masked"));
    }
    if !(opts.position_tolerance > 0.0 && opts.rotation_tolerance > 0.0) {
        return Err(Error::invalid("tolerance", "position and rotation tolerances must be > 0"));
    }
    if !(opts.initial_damping.is_finite() && opts.initial_damping > 0.0) {
        return Err(Error::invalid("initial_damping", "must be finite and > 0"));
    }
    Ok(())
}

/// Whether the optional wall-clock budget is spent (never, without one).
#[inline]
fn out_of_time(opts: &IkOptions, start: Instant) -> bool {
    opts.max_time.is_some_and(|t| start.elapsed() >= t)
}

/// Checks that a target is finite, within [`crate::model::builder::MAX_MAGNITUDE`] m of the origin (its
/// squared error must stay finite: a target `1e155` m away would overflow the cost to infinity and report
/// nothing honest), and rigid (`R^T R = I`, `det R = 1` within `1e-6`).
pub(crate) fn check_target(target: &Se3) -> Result<()> {
    if target.rot.iter().chain(target.trans.iter()).any(|v| !v.is_finite()) {
        return Err(Error::invalid("target", "contains a non-finite value"));
    }
    let limit = crate::model::builder::MAX_MAGNITUDE;
    if target.trans.iter().any(|v| v.abs() > limit) {
        return Err(Error::invalid(
            "target",
            format!("position {:?} is more than {limit:e} m from the origin", target.trans.as_slice()),
        ));
    }
    let ortho = (target.rot.transpose() * target.rot - crate::math::Mat3::identity()).abs().max();
    if ortho > 1e-6 || (target.rot.determinant() - 1.0).abs() > 1e-6 {
        return Err(Error::invalid("target", format!("rotation is not orthonormal (|R^T R - I| = {ortho:.2e})")));
    }
    Ok(())
}

/// The task error `[e_p; e_r]` of the frame at `x` against `target` (see [`crate::ik`]).
#[inline]
pub fn task_error(x: &Se3, target: &Se3, frame: ErrorFrame) -> Vec6 {
    let (ep, er) = match frame {
        ErrorFrame::World => (target.trans - x.trans, log_so3(&(target.rot * x.rot.transpose()))),
        ErrorFrame::Local => (x.rot.tr_mul(&(target.trans - x.trans)), log_so3(&x.rot.tr_mul(&target.rot))),
    };
    Vec6::new(ep.x, ep.y, ep.z, er.x, er.y, er.z)
}

/// Norms of the position and rotation parts of `e`, over the axes with a nonzero weight.
#[inline]
fn masked_errors(e: &Vec6, weights: &[Real; 6]) -> (Real, Real) {
    let mut p = Vec3::zeros();
    let mut r = Vec3::zeros();
    for i in 0..3 {
        if weights[i] > 0.0 {
            p[i] = e[i];
        }
        if weights[i + 3] > 0.0 {
            r[i] = e[i + 3];
        }
    }
    (p.norm(), r.norm())
}

/// Solves `M y = b` for a symmetric positive-definite 6x6 `M` of which only the lower triangle is read
/// (and overwritten by its Cholesky factor `L`, `M = L L^T`). `None` when `M` is not positive definite.
#[inline]
fn cholesky_solve6(m: &mut Mat6, b: &Vec6) -> Option<Vec6> {
    let mut inv_diag = [0.0; 6];
    for j in 0..6 {
        // L_jj = sqrt(M_jj - sum_k L_jk^2), L_ij = (M_ij - sum_k L_ik L_jk) / L_jj
        let mut d = m[(j, j)];
        for k in 0..j {
            d -= m[(j, k)] * m[(j, k)];
        }
        if !(d > 0.0) {
            return None;
        }
        let inv = 1.0 / d.sqrt();
        inv_diag[j] = inv;
        for i in j + 1..6 {
            let mut x = m[(i, j)];
            for k in 0..j {
                x -= m[(i, k)] * m[(j, k)];
            }
            m[(i, j)] = x * inv;
        }
    }
    // L z = b, then L^T y = z
    let mut y = *b;
    for i in 0..6 {
        let mut x = y[i];
        for k in 0..i {
            x -= m[(i, k)] * y[k];
        }
        y[i] = x * inv_diag[i];
    }
    for i in (0..6).rev() {
        let mut x = y[i];
        for k in i + 1..6 {
            x -= m[(k, i)] * y[k];
        }
        y[i] = x * inv_diag[i];
    }
    Some(y)
}

/// FK at `q`, then the weighted error into `ws.err` and its squared norm.
#[inline]
fn evaluate(
    model: &Model,
    ws: &mut IkWorkspace,
    q_trial: bool,
    target: &Se3,
    frame: usize,
    w_sqrt: &Vec6,
    ef: ErrorFrame,
) -> (Real, Vec6) {
    let q = if q_trial { &ws.q_trial } else { &ws.q };
    forward_kinematics(model, &mut ws.data, q);
    let x = frame_placement(model, &ws.data, frame);
    let e = task_error(&x, target, ef);
    let r = e.component_mul(w_sqrt);
    (r.norm_squared(), e)
}

/// Fills `ws.jw = W^(1/2) J` at the configuration of the last FK pass.
#[inline]
fn weighted_jacobian(model: &Model, ws: &mut IkWorkspace, frame: usize, w_sqrt: &Vec6, ef: ErrorFrame) {
    let reference = match ef {
        ErrorFrame::World => Reference::World,
        ErrorFrame::Local => Reference::Local,
    };
    frame_jacobian_after_fk(model, &mut ws.data, frame, reference);
    for k in 0..ws.nq {
        ws.jw[k] = ws.data.jacobian.column(k).component_mul(w_sqrt);
    }
}

/// One Levenberg-Marquardt run from `ws.q`; returns (converged, final cost, iterations, task error at the
/// final iterate). `ws.q` holds the final iterate.
#[allow(clippy::too_many_arguments)]
fn run(
    model: &Model,
    ws: &mut IkWorkspace,
    target: &Se3,
    frame: usize,
    w_sqrt: &Vec6,
    weights: &[Real; 6],
    opts: &IkOptions,
    start: Instant,
    iterations_before: usize,
) -> (bool, Real, usize, Vec6) {
    let nq = ws.nq;
    let ef = opts.error_frame;
    let (mut cost, mut e) = evaluate(model, ws, false, target, frame, w_sqrt, ef);
    // the Jacobian of `ws.q` is computed only when a step is taken from it (not at a converged or a
    // stalled iterate); the FK pass in `ws.data` is at `ws.q` while it is pending
    let mut jacobian_pending = true;
    let mut lambda = opts.initial_damping;
    let mut it = 0;
    // the costs at the start of the last STALL_WINDOW iterations (a ring)
    let mut hist = [Real::INFINITY; STALL_WINDOW];
    loop {
        if it >= STALL_WINDOW && cost > STALL_RATIO * hist[it % STALL_WINDOW] {
            return (false, cost, it, e);
        }
        hist[it % STALL_WINDOW] = cost;
        let (pe, re) = masked_errors(&e, weights);
        if pe <= opts.position_tolerance && re <= opts.rotation_tolerance {
            return (true, cost, it, e);
        }
        if it >= opts.iterations_per_restart
            || iterations_before + it >= opts.max_iterations
            || lambda >= LAMBDA_MAX
            || out_of_time(opts, start)
        {
            return (false, cost, it, e);
        }
        it += 1;
        if jacobian_pending {
            weighted_jacobian(model, ws, frame, w_sqrt, ef);
            jacobian_pending = false;
        }
        let r = e.component_mul(w_sqrt);
        // 1. active set: freeze joints at a bound whose descent direction g = A^T r points outward
        for k in 0..nq {
            let g = ws.jw[k].dot(&r);
            ws.grad[k] = g;
            let at_lo = ws.q[k] <= ws.lower[k];
            let at_hi = ws.q[k] >= ws.upper[k];
            ws.free[k] = !((at_lo && g < 0.0) || (at_hi && g > 0.0));
            ws.dq[k] = 0.0;
        }
        // 2. step, clamping free joints that would leave the box and re-solving for the rest
        for _pass in 0..nq {
            // M = A_F A_F^T + lambda I (lower triangle), rhs = r - A_C dq_C
            let mut m = Mat6::identity() * lambda;
            let mut rhs = r;
            for k in 0..nq {
                let c = &ws.jw[k];
                if ws.free[k] {
                    for j in 0..6 {
                        for i in j..6 {
                            m[(i, j)] += c[i] * c[j];
                        }
                    }
                } else if ws.dq[k] != 0.0 {
                    rhs -= c * ws.dq[k];
                }
            }
            let y = match cholesky_solve6(&mut m, &rhs) {
                Some(y) => y,
                None => return (false, cost, it, e),
            };
            let mut clamped = false;
            for k in 0..nq {
                if !ws.free[k] {
                    continue;
                }
                let d = ws.jw[k].dot(&y);
                let qn = ws.q[k] + d;
                if qn < ws.lower[k] {
                    ws.dq[k] = ws.lower[k] - ws.q[k];
                    ws.free[k] = false;
                    clamped = true;
                } else if qn > ws.upper[k] {
                    ws.dq[k] = ws.upper[k] - ws.q[k];
                    ws.free[k] = false;
                    clamped = true;
                } else {
                    ws.dq[k] = d;
                }
            }
            if !clamped {
                break;
            }
        }
        let big = ws.dq.iter().fold(0.0_f64, |a, d| a.max(d.abs()));
        let scale = if big > MAX_STEP { MAX_STEP / big } else { 1.0 };
        // 3. backtracking line search on the step length
        let mut accepted = false;
        let mut alpha = scale;
        for _ in 0..2 {
            for k in 0..nq {
                ws.q_trial[k] = (ws.q[k] + alpha * ws.dq[k]).clamp(ws.lower[k], ws.upper[k]);
            }
            let (c, et) = evaluate(model, ws, true, target, frame, w_sqrt, ef);
            if c < cost {
                cost = c;
                e = et;
                accepted = true;
                break;
            }
            alpha *= 0.5;
        }
        if accepted {
            std::mem::swap(&mut ws.q, &mut ws.q_trial);
            // FK in ws.data is at the accepted iterate
            jacobian_pending = true;
            lambda = (lambda * BETA_SHRINK).max(LAMBDA_MIN);
        } else {
            lambda *= BETA_GROW;
        }
    }
}
