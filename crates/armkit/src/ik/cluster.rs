//! Every distinct solution of a target: many short solves from random seeds, and the converged ones
//! clustered by joint-space distance (revolute differences wrapped to `(-pi, pi]`).

use super::{numerical::solve_in_place, wrap_angle, IkOptions, IkWorkspace, SplitMix64};
use crate::math::Real;
use crate::model::Model;
use crate::spatial::Se3;
use crate::Result;

/// The joint-space distance `sqrt(sum_k d_k^2)` with `d_k = wrap(a_k - b_k)` for a revolute coordinate
/// (so `q` and `q + 2 pi` are the same branch) and `a_k - b_k` for a prismatic one.
pub fn wrapped_distance(model: &Model, a: &[Real], b: &[Real]) -> Real {
    (0..model.nq)
        .map(|k| {
            let d = a[k] - b[k];
            let d = if model.kinds[model.coord_joint[k]].is_revolute() { wrap_angle(d) } else { d };
            d * d
        })
        .sum::<Real>()
        .sqrt()
}

/// Every distinct solution within limits of `frame` reaching `target`, found by `attempts` solves, each
/// from a random seed within limits (drawn from `opts.rng_seed`) with `opts`, restarts disabled. Converged
/// solutions closer than `cluster_tolerance` (rad/m, [`wrapped_distance`]) to an earlier one are the
/// same solution; the first found represents its cluster. Branches that differ by `2 pi` on a joint are
/// one cluster ([`super::analytic::AnalyticIk::solve`] lists the copies).
///
/// Errors: those of [`super::solve`].
pub fn solve_all(
    model: &Model,
    ws: &mut IkWorkspace,
    target: &Se3,
    frame: usize,
    opts: &IkOptions,
    attempts: usize,
    cluster_tolerance: Real,
) -> Result<Vec<Vec<Real>>> {
    let mut rng = SplitMix64::new(opts.rng_seed ^ 0x5EED_0FA1);
    let one =
        IkOptions { max_restarts: 0, iterations_per_restart: opts.iterations_per_restart.max(50), ..opts.clone() };
    let mut seed = vec![0.0; model.nq];
    let mut found: Vec<Vec<Real>> = Vec::new();
    for _ in 0..attempts {
        for k in 0..model.nq {
            seed[k] = rng.uniform(ws.sample_lo[k], ws.sample_hi[k]);
        }
        let s = solve_in_place(model, ws, target, frame, Some(&seed), &one)?;
        if !s.success {
            continue;
        }
        let q = ws.solution();
        if !found.iter().any(|f| wrapped_distance(model, f, q) < cluster_tolerance) {
            found.push(q.to_vec());
        }
    }
    Ok(found)
}
