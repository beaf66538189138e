//! Stage 8, record: row `i` of the [`Log`] takes the step's start state and what the stages computed
//! from it, `(t, q, qd, qdd, tau_cmd, tau, contact wrench, F/T reading, reference, error)_i`.

use super::data::SimData;
use super::integrator::Integrator;
use super::log::{Log, LogContent};
use super::model::SimModel;
use crate::control::Controller;
use crate::math::{Real, Vec6};

/// Where a step records: the log (made for the run, see [`super::new_phase_log`]), the phase index of
/// the row, and whether the derived quantities are computed now (see [`derives_inline`]).
#[derive(Debug)]
pub struct Recorder<'l> {
    /// The log; the row written is `log.rows`.
    pub log: &'l mut Log,
    /// The phase index of the row.
    pub phase: u32,
    /// Whether to derive the row's pose, twist and energy from `kin` now.
    pub derive: bool,
}

/// Whether a run of `model` recording `content` derives each row's pose, twist and energy inline: a
/// one-evaluation integrator leaves the start state's kinematics in `kin` after stage 6 (read there
/// instead of a second kinematics pass by [`Log::finish`]); not with mimic joints.
pub fn derives_inline(model: &SimModel, content: LogContent) -> bool {
    content == LogContent::Full
        && matches!(model.options().integrator, Integrator::SemiImplicitEuler | Integrator::Euler)
        && !model.robot().has_mimic()
}

/// Stage 8: writes row `log.rows` from the step's start state (still in `t`, `q`, `qd`: the step is
/// committed after) and the stage outputs, the controller's reference and error NaN-padded to the
/// log's width, then counts the row.
pub fn record(model: &SimModel, data: &SimData, controller: Option<&dyn Controller>, rec: Recorder<'_>) {
    let log = rec.log;
    let nq = data.q.len();
    let row = log.rows;
    log.t[row] = data.t;
    log.phase[row] = rec.phase;
    Log::row_mut(&mut log.q, nq, row).copy_from_slice(&data.q);
    Log::row_mut(&mut log.qd, nq, row).copy_from_slice(&data.qd);
    if log.content == LogContent::Full {
        Log::row_mut(&mut log.qdd, nq, row).copy_from_slice(&data.qdd);
        Log::row_mut(&mut log.tau_cmd, nq, row).copy_from_slice(&data.tau_cmd);
        Log::row_mut(&mut log.tau, nq, row).copy_from_slice(&data.tau);
        Log::row_mut(&mut log.contact_wrench, 6, row).copy_from_slice(data.contact_wrench.as_slice());
        let ft = data.sensors.ft.map_or(Vec6::zeros(), |r| r.wrench);
        Log::row_mut(&mut log.ft, 6, row).copy_from_slice(ft.as_slice());
        let (r, e): (&[Real], &[Real]) = match controller {
            Some(c) => {
                let d = c.diagnostics();
                (d.reference, d.error)
            }
            None => (&[], &[]),
        };
        let (nref, nerr) = (log.nref, log.nerr);
        pad_into(Log::row_mut(&mut log.reference, nref, row), r);
        pad_into(Log::row_mut(&mut log.error, nerr, row), e);
        if rec.derive {
            log.derive_row(model.robot(), &data.kin, model.ee_frame(), row);
        }
    }
    log.rows += 1;
}

/// `dst = [src; NaN...]` (`src` cut to `dst`'s width).
fn pad_into(dst: &mut [Real], src: &[Real]) {
    let k = src.len().min(dst.len());
    dst[..k].copy_from_slice(&src[..k]);
    dst[k..].fill(Real::NAN);
}
