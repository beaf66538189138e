//! Differential IK with redundancy resolution: `qd = J# v + (I - J+ J) qd0`, with a damped and weighted
//! pseudo-inverse for the primary task and the exact weighted projector onto the null space, and the
//! gradients of three classic secondary objectives (posture, manipulability, joint-limit distance).
//!
//! With joint weights `W = diag(w)` (a joint with a large weight moves less) and `A = J W^(-1/2)`
//! (SVD `A = U S V^T`):
//! - the damped weighted pseudo-inverse `J# = W^(-1/2) V diag(s / (s^2 + lambda^2)) U^T`, which minimises
//!   `|J qd - v|^2 + lambda^2 qd^T W qd` (for `lambda = 0` the minimum-`qd^T W qd` exact solution);
//! - the projector `N = I - J+ J = W^(-1/2) (I - A+ A) W^(1/2)` with the undamped `A+` (singular values
//!   below `1e-10 s_max` dropped), so that `J N = 0` and the secondary motion never moves the frame.

use crate::algo::{frame_jacobian, singularity::task_jacobian, Reference};
use crate::data::Data;
use crate::math::{DMat, DVec, Real, Vec6};
use crate::model::Model;
use crate::{Error, Result};

/// The joint velocity `qd = J# v + (I - J+ J) qd0` (`nq`) for the frame twist `v` (in `reference`) at `q`;
/// see the module docs. `weights`: positive joint weights (`nq`, default all 1); `qd0`: the secondary
/// joint velocity (`nq`, default 0), e.g. a gradient from this module times a gain; `damping`: `lambda >= 0`.
///
/// Errors: lengths, non-finite values, non-positive weights, negative damping, an unknown frame.
pub fn diff_ik(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    v: &Vec6,
    frame: usize,
    reference: Reference,
    damping: Real,
    weights: Option<&[Real]>,
    qd0: Option<&[Real]>,
) -> Result<DVec> {
    let n = model.nq;
    crate::error::check_vector("q", q, n)?;
    crate::error::check_finite("v", v.as_slice())?;
    if frame >= model.frames.len() {
        return Err(Error::UnknownName {
            kind: "frame",
            name: format!("#{frame}"),
            hint: format!(" (the model has {} frames)", model.frames.len()),
        });
    }
    if !(damping >= 0.0 && damping.is_finite()) {
        return Err(Error::invalid("damping", "must be finite and >= 0"));
    }
    let w = match weights {
        Some(w) => {
            crate::error::check_vector("weights", w, n)?;
            if w.iter().any(|&x| x <= 0.0) {
                return Err(Error::invalid("weights", "must be > 0"));
            }
            DVec::from_column_slice(w)
        }
        None => DVec::from_element(n, 1.0),
    };
    if let Some(z) = qd0 {
        crate::error::check_vector("qd0", z, n)?;
    }
    frame_jacobian(model, data, q, frame, reference);
    let w_isqrt = w.map(|x| 1.0 / x.sqrt());
    // A = J W^(-1/2)
    let a = DMat::from_fn(6, n, |i, k| data.jacobian[(i, k)] * w_isqrt[k]);
    let svd = crate::checked::svd("Jacobian", a, true, true)?;
    let (Some(u), Some(vt)) = (svd.u.as_ref(), svd.v_t.as_ref()) else {
        unreachable!("checked::svd computes U and V^T when asked")
    };
    let s = &svd.singular_values;
    let smax = s.iter().fold(0.0_f64, |m, x| m.max(*x));
    // primary: W^(-1/2) V diag(s / (s^2 + lambda^2)) U^T v
    let utv = u.transpose() * DVec::from_column_slice(v.as_slice());
    let mut y = DVec::zeros(s.len());
    for i in 0..s.len() {
        let d = s[i] * s[i] + damping * damping;
        y[i] = if d > 0.0 && s[i] > 1e-10 * smax { s[i] / d * utv[i] } else { 0.0 };
    }
    let mut qd = (vt.transpose() * y).component_mul(&w_isqrt);
    if let Some(z) = qd0 {
        // W^(-1/2) (I - V_r V_r^T) W^(1/2) qd0, V_r the right singular vectors of the nonzero s
        let zw = DVec::from_column_slice(z).component_mul(&w.map(|x| x.sqrt()));
        let mut proj = zw.clone();
        for i in 0..s.len() {
            if s[i] > 1e-10 * smax {
                let vi = vt.row(i).transpose();
                proj -= &vi * vi.dot(&zw);
            }
        }
        qd += proj.component_mul(&w_isqrt);
    }
    // finite inputs can still overflow (a twist of 1e300 through J#): an error, never a silent NaN
    crate::error::check_finite("qd (the result overflowed)", qd.as_slice())?;
    Ok(qd)
}

/// The gradient of the posture objective `H(q) = 1/2 |q - q_ref|^2`: `q - q_ref`. Use
/// `qd0 = -k (q - q_ref)` to pull towards `q_ref`.
pub fn posture_gradient(q: &[Real], q_ref: &[Real]) -> DVec {
    DVec::from_fn(q.len(), |k, _| q[k] - q_ref[k])
}

/// The joint-limit distance measure of Liégeois (1977),
/// `H(q) = 1/(2 n) sum_k ((q_k - mid_k) / (upper_k - lower_k))^2` over the bounded coordinates.
pub fn joint_limit_measure(model: &Model, q: &[Real]) -> Real {
    let n = model.nq as Real;
    (0..model.nq)
        .filter(|&k| model.is_bounded(k))
        .map(|k| {
            let r = model.upper[k] - model.lower[k];
            let x = (q[k] - 0.5 * (model.lower[k] + model.upper[k])) / r;
            x * x
        })
        .sum::<Real>()
        / (2.0 * n)
}

/// The gradient of [`joint_limit_measure`]: `(q_k - mid_k) / (n (upper_k - lower_k)^2)` (0 for an
/// unbounded coordinate). Use `qd0 = -k grad` to move away from the limits.
pub fn joint_limit_gradient(model: &Model, q: &[Real]) -> DVec {
    let n = model.nq as Real;
    DVec::from_fn(model.nq, |k, _| {
        if model.is_bounded(k) {
            let r = model.upper[k] - model.lower[k];
            (q[k] - 0.5 * (model.lower[k] + model.upper[k])) / (n * r * r)
        } else {
            0.0
        }
    })
}

/// The gradient of Yoshikawa's manipulability `w(q) = sqrt(det(J_r J_r^T))` of the rows `rows` of the
/// frame Jacobian (all 6 when `None`), by central differences with step `1e-6` (`2 nq` Jacobians). Use
/// `qd0 = +k grad` to increase the manipulability. Errors: as [`crate::algo::singularity`]'s.
pub fn manipulability_gradient(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    frame: usize,
    rows: Option<&[usize]>,
) -> Result<DVec> {
    let h = 1e-6;
    let mut qq = q.to_vec();
    let mut g = DVec::zeros(model.nq);
    for k in 0..model.nq {
        qq[k] = q[k] + h;
        let wp = crate::algo::singularity::manipulability_of(&task_jacobian(
            model,
            data,
            &qq,
            frame,
            Reference::World,
            rows,
        ))?;
        qq[k] = q[k] - h;
        let wm = crate::algo::singularity::manipulability_of(&task_jacobian(
            model,
            data,
            &qq,
            frame,
            Reference::World,
            rows,
        ))?;
        qq[k] = q[k];
        g[k] = (wp - wm) / (2.0 * h);
    }
    Ok(g)
}
