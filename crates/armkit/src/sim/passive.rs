//! Stage 1, passive: the joints' own torques at the state,
//! `tau_p = -D qd - F_c tanh(qd / v_s) + tau_limit(q, qd)` (see [`super::joint_effects`]).

use super::data::{Forces, SimData};
use super::joint_effects;
use super::model::SimModel;
use crate::data::Data;
use crate::math::Real;

/// Stage 1 at the step's state `(q, qd)`: writes `forces.tau_passive` and `forces.at_limit`.
pub fn passive(model: &SimModel, data: &mut SimData) {
    passive_at(model, &mut data.kin, &data.q, &data.qd, &mut data.forces);
}

/// The passive torques at any state `(q, qd)` (also an integrator stage's): nothing to do when the
/// joint effects exert none (the buffers then stay zero, see [`SimData::fit_environment`]).
pub fn passive_at(model: &SimModel, kin: &mut Data, q: &[Real], qd: &[Real], forces: &mut Forces) {
    if model.passive_free() {
        return;
    }
    joint_effects::passive_torques(
        model.robot(),
        kin,
        model.effects(),
        q,
        qd,
        &mut forces.tau_passive,
        &mut forces.at_limit,
    );
}
