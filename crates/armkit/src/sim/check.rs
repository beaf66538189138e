//! Stage 7, check: the step's end state must be finite with `|qd_next| <= max_velocity`, else the run
//! stops with an `Error::Simulation` that says why (and, for stiff damping, what to change).

use super::data::SimData;
use super::integrator::Integrator;
use super::model::SimModel;
use crate::algo;
use crate::Result;

/// Stage 7: an `Error::Simulation` at step `index`, blaming the first bad coordinate, when `q_next` or
/// `qd_next` is non-finite or a speed exceeds the options' `max_velocity`.
pub fn check(model: &SimModel, data: &mut SimData, index: u64) -> Result<()> {
    let vmax = model.options().max_velocity;
    let (q, qd) = (&data.q_next, &data.qd_next);
    let bad = (0..q.len()).find(|&k| !q[k].is_finite() || !qd[k].is_finite() || qd[k].abs() > vmax);
    let Some(k) = bad else {
        return Ok(());
    };
    let (qk, qdk) = (q[k], qd[k]);
    let hint = stiff_damping_hint(model, data);
    let msg = format!("the state diverged (q = {qk}, qd = {qdk} after the step; max_velocity = {vmax}); {hint}");
    Err(data.failure(model, index, Some(k), msg))
}

/// The advice of a divergence: with an explicit integrator and a stiff viscous damping at the state
/// (`dt D_k / H_kk(q) > 1`; explicit Euler is unstable beyond 2, RK4 beyond 2.79), it names the joint
/// and suggests the semi-implicit Euler (implicit in the damping) or a smaller dt.
fn stiff_damping_hint(model: &SimModel, data: &mut SimData) -> String {
    let generic = "try a smaller dt or another integrator".to_string();
    let (o, e, robot) = (model.options(), model.effects(), model.robot());
    if o.integrator == Integrator::SemiImplicitEuler || e.damping.iter().all(|&d| d == 0.0) {
        return generic;
    }
    let dt = o.dt;
    let h = algo::mass_matrix(robot, &mut data.kin, &data.q);
    let (k, r) = (0..data.q.len()).map(|k| (k, dt * e.damping[k] / h[(k, k)])).fold((0, 0.0), |best, x| {
        if x.1 > best.1 {
            x
        } else {
            best
        }
    });
    if !(r > 1.0) {
        return generic;
    }
    format!(
        "the joint damping is too stiff for the explicit integrator '{}' at dt = {dt} s (dt D / H_kk = {r:.3} at \
         joint {k} '{}'; explicit Euler is unstable above 2, RK4 above 2.79): use integrator='semi_implicit_euler', \
         which treats the damping implicitly, or a smaller dt",
        o.integrator.name(),
        robot.coord_names[k]
    )
}
