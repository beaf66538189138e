//! Stage 4, control: `tau_cmd = controller(t, q, qd, sensors)` at a control instant, held (zero-order)
//! in between.

use super::data::SimData;
use super::model::SimModel;
use crate::control::{ControlInput, Controller};
use crate::Result;

/// Stage 4: when `now`, the controller (if any) writes `tau_cmd` from the state and stage 3's readings;
/// otherwise `tau_cmd` keeps its value. A failing controller or a non-finite torque is an
/// `Error::Simulation` at step `index`.
pub fn control(
    model: &SimModel,
    data: &mut SimData,
    controller: Option<&mut (dyn Controller + '_)>,
    now: bool,
    index: u64,
) -> Result<()> {
    let Some(c) = controller.filter(|_| now) else {
        return Ok(());
    };
    let input = ControlInput { t: data.t, q: &data.q, qd: &data.qd, sensors: &data.sensors };
    if let Err(e) = c.compute(&input, &mut data.tau_cmd) {
        return Err(data.failure(model, index, None, format!("controller '{}' failed: {e}", c.name())));
    }
    if let Some(k) = data.tau_cmd.iter().position(|v| !v.is_finite()) {
        let msg = format!("controller '{}' returned a non-finite torque ({})", c.name(), data.tau_cmd[k]);
        return Err(data.failure(model, index, Some(k), msg));
    }
    Ok(())
}
