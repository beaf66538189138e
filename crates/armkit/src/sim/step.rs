//! One step of the simulator: the eight stages in order, each reading its inputs from and writing its
//! outputs to [`SimData`] (see the module docs of [`crate::sim`]).

use super::data::SimData;
use super::model::SimModel;
use super::record::Recorder;
use super::{actuate, check, contact, control, integrator, passive, record, sensor};
use crate::control::Controller;
use crate::Result;

/// What one step does besides the physics: its index (the step count of the run, used in errors),
/// whether the controller runs, and where it records (`None`: no row).
#[derive(Debug)]
pub struct StepPlan<'l> {
    /// The step's index in its run (reported by a failure).
    pub index: u64,
    /// Whether this is a control instant (the controller runs; otherwise `tau_cmd` is held).
    pub control: bool,
    /// The log row to write, if any.
    pub record: Option<Recorder<'l>>,
}

/// One step of `dt` from `data`'s state with `controller` (or the held `tau_cmd`):
///
/// 1. passive: `tau_p(q, qd)`; 2. contact: `F(q, qd)`, `w(t)`; 3. sense: the F/T reading;
/// 4. control: `tau_cmd`; 5. actuate: `tau = sat(tau_cmd)`; 6. integrate: `qdd`, `(q', qd')`;
/// 7. check: finite, below `max_velocity`; 8. record; then `(t, q, qd) <- (t + dt, q', qd')`.
///
/// On an error (an `Error::Simulation` at `plan.index`) the state is left at the start of the step and
/// no row is recorded.
pub fn step(
    model: &SimModel,
    data: &mut SimData,
    mut controller: Option<&mut (dyn Controller + '_)>,
    plan: StepPlan<'_>,
) -> Result<()> {
    let index = plan.index;
    passive::passive(model, data);
    contact::contact(model, data).map_err(|e| data.failure(model, index, None, e.to_string()))?;
    sensor::sense(model, data);
    control::control(model, data, controller.as_deref_mut(), plan.control, index)?;
    actuate::actuate(model, data);
    integrator::integrate(model, data).map_err(|e| data.failure(model, index, None, e.to_string()))?;
    check::check(model, data, index)?;
    if let Some(rec) = plan.record {
        record::record(model, data, controller.as_deref(), rec);
    }
    data.advance(model.options().dt);
    Ok(())
}
