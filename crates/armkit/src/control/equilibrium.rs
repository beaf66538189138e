//! Equilibrium and linear analysis of the joint-space loops (course notes, "Equilibrium", "PD control":
//! at a PD equilibrium `g(q) = Kp (q_d - q)`, the steady-state error).
//!
//! - [`pd_equilibrium`]: the configuration PD control settles at, by Newton's method;
//! - [`state_space`]: the linearisation `A`, `B` of `x_dot = f(x) + g(x) u`, `x = [q; qd]`;
//! - [`closed_loop_matrix`]: the linearised closed loop of a controller about an equilibrium, whose
//!   eigenvalues are the closed-loop poles.

use crate::algo;
use crate::control::joint::check_gain;
use crate::control::ControlInput;
use crate::control::{Controller, Decentralized, Pid, Sensors};
use crate::math::{DMat, DVec, Real};
use crate::{Data, Error, Model, Result};

/// The step of the central differences of a controller's law in [`closed_loop_matrix`] (rad or m,
/// rad/s or m/s). Truncation error `O(h^2)` ~ 1e-12 and
/// round-off `O(eps / h)` ~ 1e-10 relative to the size of the accelerations.
pub const FD_STEP: Real = 1e-6;

/// The result of [`pd_equilibrium`] (an expected numerical outcome: check `converged`).
#[derive(Clone, Debug, PartialEq)]
pub struct Equilibrium {
    /// The configuration found (`nq`), where `g(q) = Kp (q_ref - q)` when `converged`.
    pub q: Vec<Real>,
    /// The final residual `max_k |g_k(q) - (Kp (q_ref - q))_k|` (N m).
    pub residual: Real,
    /// Newton iterations taken.
    pub iterations: usize,
    /// Whether `residual <= tol`.
    pub converged: bool,
}

/// `r(q) = g(q) - Kp (q_ref - q)` into `r`.
fn pd_residual(model: &Model, data: &mut Data, kp: &DMat, q_ref: &[Real], q: &[Real], r: &mut DVec) {
    let g = algo::gravity_torques(model, data, q);
    r.copy_from(g);
    for j in 0..q.len() {
        let e = q_ref[j] - q[j];
        for i in 0..q.len() {
            r[i] -= kp[(i, j)] * e;
        }
    }
}

/// The configuration where PD control `u = Kp (q_ref - q) - Kd qd` holds the robot still:
/// the solution of `g(q) = Kp (q_ref - q)` by Newton's method on `r(q) = g(q) - Kp (q_ref - q)`,
/// Jacobian `dr/dq = dg/dq + Kp` (`dg/dq` analytical, [`algo::inverse_dynamics_derivatives`]), with a
/// backtracking line search, from `q0` (`None`: `q_ref`). Stops when `max |r| <= tol` (N m) or after
/// `max_iter` iterations. The steady-state error is `q_ref - q`.
///
/// `kp` is `nq x nq`, `q_ref` and `q0` have `nq` entries. Errors: bad inputs (`Error::Shape`,
/// `NonFinite`, `Invalid`); not converging is a value (`converged == false`), e.g. when `Kp` is too small
/// for `dg/dq + Kp` to stay invertible. When several equilibria exist (weak gains), the one Newton
/// reaches from `q0` is returned.
pub fn pd_equilibrium(
    model: &Model,
    kp: &DMat,
    q_ref: &[Real],
    q0: Option<&[Real]>,
    tol: Real,
    max_iter: usize,
) -> Result<Equilibrium> {
    let nq = model.nq;
    check_gain("kp", kp, nq)?;
    crate::error::check_vector("q_ref", q_ref, nq)?;
    if let Some(q0) = q0 {
        crate::error::check_vector("q0", q0, nq)?;
    }
    if !(tol.is_finite() && tol > 0.0) {
        return Err(Error::invalid("tol", "must be finite and > 0"));
    }
    let mut data = Data::new(model);
    let mut q: Vec<Real> = q0.unwrap_or(q_ref).to_vec();
    let mut r = DVec::zeros(nq);
    let mut r_try = DVec::zeros(nq);
    let mut q_try = q.clone();
    let zero = vec![0.0; nq];
    pd_residual(model, &mut data, kp, q_ref, &q, &mut r);
    let mut iterations = 0;
    while r.amax() > tol && iterations < max_iter {
        iterations += 1;
        // J = dg/dq + Kp, dg/dq = d tau/dq at (q, 0, 0) (algo::inverse_dynamics_derivatives)
        let (dg, _) = algo::inverse_dynamics_derivatives(model, &mut data, &q, &zero, &zero, &[]);
        let jac = kp + dg;
        let Some(dq) = jac.lu().solve(&(-&r)) else { break };
        // backtracking: halve the step until max |r| decreases
        let r0 = r.amax();
        let mut step = 1.0;
        let mut accepted = false;
        for _ in 0..40 {
            for k in 0..nq {
                q_try[k] = q[k] + step * dq[k];
            }
            pd_residual(model, &mut data, kp, q_ref, &q_try, &mut r_try);
            if r_try.amax() < r0 {
                accepted = true;
                break;
            }
            step *= 0.5;
        }
        if !accepted {
            break;
        }
        q.copy_from_slice(&q_try);
        r.copy_from(&r_try);
    }
    let residual = r.amax();
    Ok(Equilibrium { q, residual, iterations, converged: residual <= tol })
}

/// The linearisation of the robot's dynamics `x_dot = f(x) + g(x) u`, `x = [q; qd]`, at `(q, qd, tau)`:
///
/// `A = [[0, I], [d qdd/dq, d qdd/dqd]]` (`2nq x 2nq`), `B = [[0], [H(q)^-1]]` (`2nq x nq`),
///
/// with `qdd = forward_dynamics(q, qd, tau)`, exact: the analytical derivatives of
/// [`algo::forward_dynamics_derivatives`] (`B` is exact too: the dynamics are affine in `tau`). Joint damping and friction are not
/// included (they belong to the simulator). `q`, `qd`, `tau` have `nq` entries. Errors: `Error::Shape`,
/// `NonFinite`; a singular mass matrix gives non-finite entries.
pub fn state_space(model: &Model, q: &[Real], qd: &[Real], tau: &[Real]) -> Result<(DMat, DMat)> {
    let nq = model.nq;
    crate::error::check_vector("q", q, nq)?;
    crate::error::check_vector("qd", qd, nq)?;
    crate::error::check_vector("tau", tau, nq)?;
    let mut data = Data::new(model);
    let mut a = DMat::zeros(2 * nq, 2 * nq);
    let mut b = DMat::zeros(2 * nq, nq);
    for k in 0..nq {
        a[(k, nq + k)] = 1.0;
    }
    // the analytical derivatives of forward dynamics (algo::forward_dynamics_derivatives)
    let (dq, dqd, hinv) = algo::forward_dynamics_derivatives(model, &mut data, q, qd, tau, &[]);
    a.view_mut((nq, 0), (nq, nq)).copy_from(dq);
    a.view_mut((nq, nq), (nq, nq)).copy_from(dqd);
    b.view_mut((nq, 0), (nq, nq)).copy_from(hinv);
    Ok((a, b))
}

/// The integral gain of a controller with integral action (`Pid`, `Decentralized`), if any is nonzero.
fn integral_gain(ctrl: &dyn Controller) -> Option<DMat> {
    let any = ctrl.as_any();
    let ki = if let Some(p) = any.downcast_ref::<Pid>() {
        p.law().ki().clone()
    } else if let Some(d) = any.downcast_ref::<Decentralized>() {
        d.law().ki().clone()
    } else {
        return None;
    };
    (ki.amax() > 0.0).then_some(ki)
}

/// The commanded torque of a fresh copy of `ctrl` (its state reset) at `(t, q, qd)`.
fn fresh_torque(ctrl: &dyn Controller, t: Real, q: &[Real], qd: &[Real], tau: &mut [Real]) -> Result<()> {
    let mut c = ctrl.box_clone();
    c.reset();
    let sensors = Sensors::default();
    c.compute(&ControlInput { t, q, qd, sensors: &sensors }, tau)
}

/// The linearised closed loop of `ctrl` on the robot `plant` about the equilibrium `(q, qd = 0)` at
/// time `t`: `x_dot = A_cl x`, with `A_cl = A + B K` (`2nq x 2nq`) where `(A, B)` = [`state_space`] at
/// `(q, 0, tau_0)` and `K = du/dx` (`nq x 2nq`) by central differences of a fresh copy of `ctrl` (its
/// state reset, so a derivative filter counts as an ideal derivative). For a law with integral action
/// (`Pid`, `Decentralized` with `Ki != 0`) the state is `x = [q; qd; z]` (`3nq`), `z_dot = q_d - q`,
/// the integral supplies `tau_0 = g(q)`; otherwise `tau_0 = u(t, q, 0)`.
///
/// The eigenvalues of `A_cl` are the closed-loop poles; `q` should be an equilibrium of the loop (the
/// reference for PD + gravity or computed torque, [`pd_equilibrium`] for PD), otherwise this is the
/// linearisation about a non-stationary point. Errors: `Error::Shape` when `ctrl` and `plant` differ in
/// `nq`, bad `q`, or the controller's own errors.
pub fn closed_loop_matrix(plant: &Model, ctrl: &dyn Controller, t: Real, q: &[Real]) -> Result<DMat> {
    let nq = plant.nq;
    if ctrl.nq() != nq {
        return Err(Error::length("controller coordinates", nq, ctrl.nq()));
    }
    crate::error::check_vector("q", q, nq)?;
    let zero = vec![0.0; nq];
    let ki = integral_gain(ctrl);
    let mut tau0 = vec![0.0; nq];
    match &ki {
        Some(_) => {
            let mut data = Data::new(plant);
            tau0.copy_from_slice(algo::gravity_torques(plant, &mut data, q).as_slice());
        }
        None => fresh_torque(ctrl, t, q, &zero, &mut tau0)?,
    }
    let (a, b) = state_space(plant, q, &zero, &tau0)?;
    // K = du/dx, column by column
    let mut kmat = DMat::zeros(nq, 2 * nq);
    let (mut up, mut um) = (vec![0.0; nq], vec![0.0; nq]);
    let mut x = q.to_vec();
    let mut v = zero.clone();
    for k in 0..nq {
        x[k] = q[k] + FD_STEP;
        fresh_torque(ctrl, t, &x, &zero, &mut up)?;
        x[k] = q[k] - FD_STEP;
        fresh_torque(ctrl, t, &x, &zero, &mut um)?;
        x[k] = q[k];
        v[k] = FD_STEP;
        let mut vp = vec![0.0; nq];
        fresh_torque(ctrl, t, q, &v, &mut vp)?;
        v[k] = -FD_STEP;
        let mut vm = vec![0.0; nq];
        fresh_torque(ctrl, t, q, &v, &mut vm)?;
        v[k] = 0.0;
        for i in 0..nq {
            kmat[(i, k)] = (up[i] - um[i]) / (2.0 * FD_STEP);
            kmat[(i, nq + k)] = (vp[i] - vm[i]) / (2.0 * FD_STEP);
        }
    }
    let acl = &a + &b * &kmat;
    // finite q can still overflow the linearisation (q = 1e308): an error, never a matrix of NaN
    crate::checked::finite_matrix("closed-loop matrix (the linearisation overflowed)", &acl)?;
    let Some(ki) = ki else { return Ok(acl) };
    // x = [q; qd; z]: z_dot = q_d - q, u += Ki z
    let mut aug = DMat::zeros(3 * nq, 3 * nq);
    aug.view_mut((0, 0), (2 * nq, 2 * nq)).copy_from(&acl);
    aug.view_mut((0, 2 * nq), (2 * nq, nq)).copy_from(&(&b * &ki));
    for k in 0..nq {
        aug[(2 * nq + k, k)] = -1.0;
    }
    crate::checked::finite_matrix("closed-loop matrix (the linearisation overflowed)", &aug)?;
    Ok(aug)
}

/// The eigenvalues of [`closed_loop_matrix`] as `(re, im)` pairs (1/s), in nalgebra's Schur order.
pub fn closed_loop_poles(plant: &Model, ctrl: &dyn Controller, t: Real, q: &[Real]) -> Result<Vec<(Real, Real)>> {
    let acl = closed_loop_matrix(plant, ctrl, t, q)?;
    let poles = crate::checked::complex_eigenvalues("closed-loop matrix", acl)?;
    Ok(poles.iter().map(|c| (c.re, c.im)).collect())
}
