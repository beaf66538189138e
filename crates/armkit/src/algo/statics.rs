//! Statics: the joint torques that balance a wrench at a frame, `tau = J^T F`.
//!
//! The pairing is the virtual-work identity `tau^T dq = F^T dx` with `dx = J dq`: `F = [f; n]` must be
//! expressed like the Jacobian's twists (see [`Reference`]): for [`Reference::World`] the force and the
//! moment about the frame's origin in world axes, for [`Reference::Local`] both in the frame's axes, for
//! [`Reference::Spatial`] the moment about the world origin in world axes.

use crate::algo::{frame_jacobian, Reference};
use crate::data::Data;
use crate::math::Real;
use crate::model::Model;
use crate::spatial::Force;
use crate::Result;

/// The generalised forces `tau = J(q)^T F` (`nq`, N m or N) produced at the joints by the wrench `F`
/// applied to the robot at `frame` (equivalently, the torques that hold the wrench `-F` exerted by the
/// environment). Fills `data.jacobian` and writes `tau` into `out` (`nq`).
///
/// Errors: `q` or `out` of the wrong length, a non-finite `q` or wrench, an unknown frame index.
pub fn joint_torques_from_wrench_into(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    wrench: &Force,
    frame: usize,
    reference: Reference,
    out: &mut [Real],
) -> Result<()> {
    crate::error::check_vector("q", q, model.nq)?;
    crate::error::check_finite("wrench", wrench.to_vec().as_slice())?;
    if out.len() != model.nq {
        return Err(crate::Error::length("out", model.nq, out.len()));
    }
    if frame >= model.frames.len() {
        return Err(crate::Error::UnknownName {
            kind: "frame",
            name: format!("#{frame}"),
            hint: format!(" (the model has {} frames)", model.frames.len()),
        });
    }
    frame_jacobian(model, data, q, frame, reference);
    let f = wrench.to_vec();
    for k in 0..model.nq {
        out[k] = data.jacobian.column(k).dot(&f);
    }
    Ok(())
}

/// [`joint_torques_from_wrench_into`] returning a new vector.
pub fn joint_torques_from_wrench(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    wrench: &Force,
    frame: usize,
    reference: Reference,
) -> Result<Vec<Real>> {
    let mut out = vec![0.0; model.nq];
    joint_torques_from_wrench_into(model, data, q, wrench, frame, reference, &mut out)?;
    Ok(out)
}
