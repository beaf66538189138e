//! Model identification: from logged motion and torques to a physically consistent model.
//!
//! Inverse dynamics is linear in the inertial parameters (the regressor of
//! [`crate::algo::regressor`]) and in the joint friction and rotor inertia, so
//!
//! `tau = Y(q, qd, qdd) pi + D qd + F tanh(qd / v_s) + I_a qdd = W(q, qd, qdd) p`,
//!
//! with `p = [pi (10 per body); D (nq); F (nq); I_a (nq)]` (the friction and armature blocks by option,
//! [`Columns`]). The pipeline, each step in its own file:
//!
//! - [`base`]: the identifiable (base) combinations of `p`, by a column-pivoted QR of `W` stacked over
//!   random states (Gautier, "Numerical calculation of the base inertial parameters of robots", 1991);
//! - [`excitation`]: a periodic finite Fourier series per joint optimised for the condition number of
//!   the base regressor, within the position, velocity and acceleration limits (Swevers et al., "Optimal
//!   robot excitation and identification", IEEE TRA 1997);
//! - [`filter`]: zero-phase low-pass filtering and differentiation of the logged signals;
//! - [`estimate`]: weighted least squares on the base parameters with standard errors, then
//!   physically consistent full parameters ([`consistent`]: a log-Cholesky parametrisation of each body's
//!   pseudo-inertia solved by Levenberg-Marquardt, closest to the nominal model where the data say
//!   nothing);
//! - [`payload`]: the ten parameters of a tool from a force/torque sensor's wrench.

pub mod base;
pub mod consistent;
pub mod estimate;
pub mod excitation;
pub mod filter;
pub mod payload;

pub use base::{base_parameters, BaseParameters};
pub use estimate::{identify, Identification, IdentifyOptions};
pub use excitation::{excitation_trajectory, ExcitationOptions, FourierTrajectory};
pub use payload::{identify_payload, with_payload, PayloadEstimate};

use crate::algo::regressor::{self, RegressorWorkspace, PARAMS_PER_BODY};
use crate::data::Data;
use crate::math::{DMat, Real};
use crate::model::Model;

/// Which columns the extended regressor `W` has beyond the inertial ones, and the Coulomb law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Columns {
    /// Viscous `qd_k` and Coulomb `tanh(qd_k / v_s)` columns, `2 nq`.
    pub friction: bool,
    /// Rotor-inertia (armature) columns `qdd_k`, `nq`.
    pub armature: bool,
    /// The Coulomb law's velocity scale `v_s` (rad/s or m/s; the simulator's `friction_velocity`); 0 is
    /// the discontinuous `sign(qd_k)`.
    pub friction_velocity: Real,
}

impl Default for Columns {
    /// Friction on (`v_s = 0.01`, the simulator's default), armature off.
    fn default() -> Self {
        Columns { friction: true, armature: false, friction_velocity: 0.01 }
    }
}

impl Columns {
    /// Only the inertial columns.
    pub const INERTIAL: Columns = Columns { friction: false, armature: false, friction_velocity: 0.01 };

    /// Number of inertial columns, `10 (njoints - 1)`.
    pub fn inertial(model: &Model) -> usize {
        PARAMS_PER_BODY * (model.njoints() - 1)
    }

    /// Total number of columns of `W`.
    pub fn count(&self, model: &Model) -> usize {
        Columns::inertial(model) + model.nq * (2 * self.friction as usize + self.armature as usize)
    }

    /// The Coulomb column `tanh(qd / v_s)` (or `sign(qd)` for `v_s = 0`).
    #[inline]
    pub fn coulomb(&self, qd: Real) -> Real {
        if self.friction_velocity > 0.0 {
            (qd / self.friction_velocity).tanh()
        } else if qd > 0.0 {
            1.0
        } else if qd < 0.0 {
            -1.0
        } else {
            0.0
        }
    }

    /// A readable name for every column: `m_b`, `mx_b`, `my_b`, `mz_b`, `Ixx_b`, `Ixy_b`, `Iyy_b`, `Ixz_b`,
    /// `Iyz_b`, `Izz_b` for body `b` (1-based, the model's joint order), then `fv_k`, `fc_k` (viscous,
    /// Coulomb) and `ia_k` (armature) for coordinate `k` (1-based).
    pub fn names(&self, model: &Model) -> Vec<String> {
        const P: [&str; 10] = ["m", "mx", "my", "mz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz"];
        let mut names: Vec<String> =
            (1..model.njoints()).flat_map(|b| P.iter().map(move |p| format!("{p}_{b}"))).collect();
        if self.friction {
            names.extend((1..=model.nq).map(|k| format!("fv_{k}")));
            names.extend((1..=model.nq).map(|k| format!("fc_{k}")));
        }
        if self.armature {
            names.extend((1..=model.nq).map(|k| format!("ia_{k}")));
        }
        names
    }

    /// The model's own parameters in the column order: `[pi; damping; friction; armature]`.
    pub fn nominal(&self, model: &Model) -> Vec<Real> {
        let mut p = regressor::inertial_parameters(model);
        if self.friction {
            p.extend_from_slice(&model.damping);
            p.extend_from_slice(&model.friction);
        }
        if self.armature {
            p.extend_from_slice(&model.armature);
        }
        p
    }

    /// The torques of the joint effects that `W` does *not* model, taken from the model as known:
    /// `D qd + F tanh(qd / v_s)` without friction columns, `armature .* qdd` without armature columns,
    /// added into `tau` (`nq`).
    pub fn add_unmodelled(&self, model: &Model, qd: &[Real], qdd: &[Real], tau: &mut [Real]) {
        for k in 0..model.nq {
            if !self.friction {
                tau[k] += model.damping[k] * qd[k] + model.friction[k] * self.coulomb(qd[k]);
            }
            if !self.armature {
                tau[k] += model.armature[k] * qdd[k];
            }
        }
    }

    /// Checks `friction_velocity` (finite, >= 0).
    pub fn validate(&self) -> crate::Result<()> {
        if !(self.friction_velocity.is_finite() && self.friction_velocity >= 0.0) {
            return Err(crate::Error::invalid("friction_velocity", format!("{} is not >= 0", self.friction_velocity)));
        }
        Ok(())
    }
}

/// Writes the extended regressor `W(q, qd, qdd)` (`nq x cols.count(model)`) of one state into rows
/// `row0 .. row0 + nq` of `out`: the inertial regressor, then the friction and armature columns. Allocates
/// nothing.
pub fn extended_regressor(
    model: &Model,
    data: &mut Data,
    ws: &mut RegressorWorkspace,
    cols: &Columns,
    (q, qd, qdd): (&[Real], &[Real], &[Real]),
    out: &mut DMat,
    row0: usize,
) {
    let nq = model.nq;
    let ni = Columns::inertial(model);
    let y = regressor::joint_torque_regressor(model, data, ws, q, qd, qdd);
    out.view_mut((row0, 0), (nq, ni)).copy_from(y);
    let mut c = ni;
    if cols.friction {
        for k in 0..nq {
            for r in 0..nq {
                out[(row0 + r, c + k)] = 0.0;
                out[(row0 + r, c + nq + k)] = 0.0;
            }
            out[(row0 + k, c + k)] = qd[k];
            out[(row0 + k, c + nq + k)] = cols.coulomb(qd[k]);
        }
        c += 2 * nq;
    }
    if cols.armature {
        for k in 0..nq {
            for r in 0..nq {
                out[(row0 + r, c + k)] = 0.0;
            }
            out[(row0 + k, c + k)] = qdd[k];
        }
    }
}

/// The torques the model predicts, joint effects included:
///
/// `tau = ID(q, qd, qdd) + D qd + F c(qd)` ([`crate::algo::inverse_dynamics`], armature included, plus the
/// model's `damping` `D` and Coulomb `friction` `F` with the Coulomb law `c` of `cols`), `nq` entries in
/// `data.tau`. The same as `W p` for `p = cols.nominal(model)`.
pub fn predict<'a>(
    model: &Model,
    data: &'a mut Data,
    cols: &Columns,
    (q, qd, qdd): (&[Real], &[Real], &[Real]),
) -> &'a [Real] {
    crate::algo::inverse_dynamics(model, data, q, qd, qdd, &[]);
    for k in 0..model.nq {
        // tau_k += D_k qd_k + F_k c(qd_k)
        data.tau[k] += model.damping[k] * qd[k] + model.friction[k] * cols.coulomb(qd[k]);
    }
    data.tau.as_slice()
}

/// Column-pivoted Householder QR of `a` (`m x n`, overwritten by the factor `R` in its upper triangle):
/// `A P = Q R` with `|R_00| >= |R_11| >= ...`. Returns the permutation (`perm[k]` = the original index of
/// column `k`) and the diagonal of `R` (Businger and Golub, 1965).
pub(crate) fn pivoted_qr(a: &mut DMat) -> (Vec<usize>, Vec<Real>) {
    let (m, n) = a.shape();
    let mut perm: Vec<usize> = (0..n).collect();
    let mut diag = Vec::with_capacity(n.min(m));
    for k in 0..n.min(m) {
        // pivot: the remaining column of largest norm below row k
        let (mut best, mut best_norm) = (k, -1.0);
        for j in k..n {
            let s = a.view((k, j), (m - k, 1)).norm_squared();
            if s > best_norm {
                (best, best_norm) = (j, s);
            }
        }
        a.swap_columns(k, best);
        perm.swap(k, best);
        // Householder reflector H = I - 2 u u^T / u^T u zeroing column k below the diagonal
        let alpha = best_norm.sqrt();
        let x0 = a[(k, k)];
        let r = if x0 > 0.0 { -alpha } else { alpha };
        diag.push(r);
        if alpha == 0.0 {
            continue;
        }
        a[(k, k)] = x0 - r;
        let u_norm2 = a.view((k, k), (m - k, 1)).norm_squared();
        for j in k + 1..n {
            let dot = a.view((k, k), (m - k, 1)).dot(&a.view((k, j), (m - k, 1)));
            let f = 2.0 * dot / u_norm2;
            for i in k..m {
                let uk = a[(i, k)];
                a[(i, j)] -= f * uk;
            }
        }
        a[(k, k)] = r;
        for i in k + 1..m {
            a[(i, k)] = 0.0;
        }
    }
    (perm, diag)
}

/// Solves the symmetric positive definite system `G x = b` by Cholesky after a diagonal equilibration
/// (`D G D y = D b`, `x = D y`, `D = diag(G)^-1/2`), and returns `x` and `diag(G^-1)`; `None` when `G` is
/// singular to working precision.
pub(crate) fn spd_solve(g: &DMat, b: &[Real]) -> Option<(Vec<Real>, Vec<Real>)> {
    let n = g.nrows();
    let d: Vec<Real> = (0..n).map(|i| if g[(i, i)] > 0.0 { 1.0 / g[(i, i)].sqrt() } else { 1.0 }).collect();
    let gs = DMat::from_fn(n, n, |i, j| g[(i, j)] * d[i] * d[j]);
    let chol = gs.cholesky()?;
    let bs = crate::math::DVec::from_fn(n, |i, _| b[i] * d[i]);
    let y = chol.solve(&bs);
    let inv = chol.inverse();
    let x = (0..n).map(|i| y[i] * d[i]).collect();
    let var = (0..n).map(|i| inv[(i, i)] * d[i] * d[i]).collect();
    if y.iter().chain(inv.iter()).any(|v| !v.is_finite()) {
        return None;
    }
    Some((x, var))
}
