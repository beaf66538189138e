//! Stage 5, actuate: the motors apply `tau = clamp(tau_cmd, -tau_max, tau_max)` (when saturation is on),
//! and the step's limit violations are counted at the state.

use super::data::SimData;
use super::joint_effects;
use super::model::SimModel;

/// Stage 5: writes `tau` from `tau_cmd`; counts the saturated coordinates, those above their velocity
/// limit and those beyond a position limit (stage 1's `at_limit`).
pub fn actuate(model: &SimModel, data: &mut SimData) {
    let robot = model.robot();
    joint_effects::saturate(robot, model.effects().saturate, &data.tau_cmd, &mut data.tau, &mut data.saturation_count);
    joint_effects::count_velocity_violations(robot, &data.qd, &mut data.velocity_count);
    for (count, &at) in data.limit_count.iter_mut().zip(&data.forces.at_limit) {
        if at {
            *count += 1;
        }
    }
}
