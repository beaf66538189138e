//! Payload identification from a wrist force/torque sensor, and adding a payload to a model.
//!
//! A payload rigidly held beyond a sensor at frame `s` needs the wrench `I_s a_s + v_s x* I_s v_s` (in
//! `s`, `a_s` including `-g`), linear in its ten parameters `pi_s` (expressed in `s`,
//! [`crate::algo::regressor::body_regressor`]); the sensor reads the opposite, the wrench the payload
//! exerts on the robot: `w = -Y_s(v_s, a_s) pi_s` (at rest, its weight `m g`), the convention of the
//! simulator's sensor (the wrench the environment exerts on the tool).

use crate::algo::regressor::{self, body_regressor, RegressorWorkspace};
use crate::data::Data;
use crate::identification::filter::{differentiate, filtfilt};
use crate::math::{DMat, DVec, Mat3, Real, Vec3};
use crate::model::Model;
use crate::spatial::Inertia;
use crate::{Error, Result};

/// An identified payload, in the sensor frame's axes.
#[derive(Clone, Debug)]
pub struct PayloadEstimate {
    /// Mass (kg).
    pub mass: Real,
    /// Centre of mass in the sensor frame (m).
    pub com: Vec3,
    /// Rotational inertia about the centre of mass, sensor axes (kg m^2).
    pub inertia: Mat3,
    /// The ten parameters in the sensor frame (`m, m c, I_o` about the sensor origin, Pinocchio's order).
    pub parameters: [Real; 10],
    /// Their standard errors.
    pub std: [Real; 10],
    /// The RMS of the wrench residual per axis `[f; n]`.
    pub residual_rms: [Real; 6],
}

/// Identifies a payload from a log of times `t` (`n`, uniform), positions `q` (`n x nq`) and sensor
/// wrenches `wrench` (`n x 6`, `[f; n]` in the axes of `frame`, moment about its origin, the wrench the
/// payload exerts on the robot) by least squares on `w = -Y_s pi_s`, after zero-phase filtering of `q`
/// and `wrench` at `cutoff` Hz and differentiation (as [`crate::identification::identify`]).
pub fn identify_payload(
    model: &Model,
    frame: usize,
    t: &[Real],
    q: &[Real],
    wrench: &[Real],
    cutoff: Real,
) -> Result<PayloadEstimate> {
    let nq = model.nq;
    let n = t.len();
    if frame >= model.frames.len() {
        return Err(Error::invalid("frame", format!("index {frame} is not a frame")));
    }
    crate::error::check_finite("t", t)?;
    for (what, x, w) in [("q", q, nq), ("wrench", wrench, 6)] {
        if x.len() != n * w {
            return Err(Error::Shape {
                what: what.into(),
                expected: format!("{n} x {w} (one row per time)"),
                got: format!("{} values", x.len()),
            });
        }
        crate::error::check_finite(what, x)?;
    }
    if n < 20 {
        return Err(Error::invalid("t", format!("too short: {n} samples (at least 20)")));
    }
    let dt = (t[n - 1] - t[0]) / (n - 1) as Real;
    if !(dt > 0.0) || t.windows(2).any(|w| ((w[1] - w[0]) - dt).abs() > 0.01 * dt) {
        return Err(Error::invalid("t", "must be increasing and uniformly sampled (within 1 % of the mean step)"));
    }
    let fs = 1.0 / dt;
    if !(cutoff.is_finite() && cutoff > 0.0 && cutoff < 0.5 * fs) {
        return Err(Error::invalid("cutoff", format!("{cutoff} Hz is not in (0, fs/2 = {} Hz)", 0.5 * fs)));
    }
    // filter every channel, differentiate q twice
    let mut col = vec![0.0; n];
    let mut tmp = vec![0.0; n];
    let mut scratch = Vec::new();
    let mut filtered = |x: &[Real], width: usize| -> Vec<Real> {
        let mut out = vec![0.0; n * width];
        for k in 0..width {
            (0..n).for_each(|i| col[i] = x[i * width + k]);
            filtfilt(&col, fs, cutoff, &mut tmp, &mut scratch);
            (0..n).for_each(|i| out[i * width + k] = tmp[i]);
        }
        out
    };
    let qf = filtered(q, nq);
    let wf = filtered(wrench, 6);
    let deriv = |x: &[Real]| -> Vec<Real> {
        let mut out = vec![0.0; n * nq];
        let (mut c, mut d) = (vec![0.0; n], vec![0.0; n]);
        for k in 0..nq {
            (0..n).for_each(|i| c[i] = x[i * nq + k]);
            differentiate(&c, dt, &mut d);
            (0..n).for_each(|i| out[i * nq + k] = d[i]);
        }
        out
    };
    let qdf = deriv(&qf);
    let qddf = deriv(&qdf);
    let trim = ((fs / cutoff).ceil() as usize).min(n / 4);
    let step = ((fs / (10.0 * cutoff)).floor() as usize).max(1);
    let rows: Vec<usize> = (trim..n - trim).step_by(step).collect();
    let m = rows.len();
    if m < 4 {
        return Err(Error::invalid("t", format!("too short: {m} samples after filtering")));
    }
    let (mut data, mut ws) = (Data::new(model), RegressorWorkspace::new(model));
    let fr = &model.frames[frame];
    let mut a = DMat::zeros(6 * m, 10);
    let mut y = DVec::zeros(6 * m);
    for (r, &i) in rows.iter().enumerate() {
        let s = i * nq..(i + 1) * nq;
        // body twist and acceleration of the frame's joint, then in the sensor frame
        regressor::joint_torque_regressor(model, &mut data, &mut ws, &qf[s.clone()], &qdf[s.clone()], &qddf[s]);
        let (v, acc) = if fr.joint == 0 {
            (crate::spatial::Motion::zero(), crate::spatial::Motion::new(-model.gravity, Vec3::zeros()))
        } else {
            (data.v[fr.joint], data.a[fr.joint])
        };
        let vs = fr.joint_from_frame.inv_act_motion(&v);
        let a_s = if fr.joint == 0 {
            let g = fr.joint_from_frame.rot.tr_mul(&acc.lin);
            crate::spatial::Motion::new(g, Vec3::zeros())
        } else {
            fr.joint_from_frame.inv_act_motion(&acc)
        };
        let yb = body_regressor(&vs, &a_s);
        // w = -Y_s pi_s
        a.view_mut((6 * r, 0), (6, 10)).copy_from(&(-yb));
        for c in 0..6 {
            y[6 * r + c] = wf[i * 6 + c];
        }
    }
    let g = a.transpose() * &a;
    let b = a.transpose() * &y;
    let (p, var) = crate::identification::spd_solve(&g, b.as_slice()).ok_or_else(|| {
        Error::invalid("q", "the motion does not excite the payload's parameters (singular regressor)")
    })?;
    let res = &y - &a * DVec::from_column_slice(&p);
    let s2 = res.norm_squared() / ((6 * m) as Real - 10.0).max(1.0);
    let mut parameters = [0.0; 10];
    let mut std = [0.0; 10];
    for k in 0..10 {
        parameters[k] = p[k];
        std[k] = (var[k] * s2).sqrt();
    }
    let mut residual_rms = [0.0; 6];
    for (c, r) in residual_rms.iter_mut().enumerate() {
        *r = ((0..m).map(|i| res[6 * i + c].powi(2)).sum::<Real>() / m as Real).sqrt();
    }
    let inertia = regressor::parameters_to_inertia(&parameters);
    Ok(PayloadEstimate {
        mass: inertia.mass,
        com: inertia.com(),
        inertia: inertia.inertia_about_com(),
        parameters,
        std,
        residual_rms,
    })
}

/// A copy of `model` carrying a payload rigidly attached to `frame`: mass `mass` (> 0) with its centre of
/// mass at `com` and rotational inertia `inertia` about it (symmetric, physical), both in `frame`'s
/// axes. The payload's inertia, moved into the frame's joint frame, is added to that joint's body.
pub fn with_payload(model: &Model, frame: usize, mass: Real, com: Vec3, inertia: Mat3) -> Result<Model> {
    if frame >= model.frames.len() {
        return Err(Error::invalid("frame", format!("index {frame} is not a frame")));
    }
    if !(mass.is_finite() && mass > 0.0) {
        return Err(Error::invalid("mass", format!("{mass} is not > 0")));
    }
    let payload = Inertia::from_com(mass, com, inertia);
    if !payload.is_physical() || com.iter().chain(inertia.iter()).any(|v| !v.is_finite()) {
        return Err(Error::invalid(
            "inertia",
            "the payload's inertia is not physical (symmetric, PSD, triangle inequality)",
        ));
    }
    let fr = &model.frames[frame];
    if fr.joint == 0 {
        return Err(Error::invalid(
            "frame",
            format!("'{}' is on the fixed base: a payload there moves nothing", fr.name),
        ));
    }
    let mut out = model.clone();
    out.inertias[fr.joint] += payload.transform(&fr.joint_from_frame);
    Ok(out)
}
