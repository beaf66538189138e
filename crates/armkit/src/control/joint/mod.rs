//! Joint-space control: one generic controller, [`JointController<L>`](JointController), over a law
//! `L:` [`JointLaw`]. The controller holds what every joint-space law shares ([`JointLoop`]: the model it
//! believes, its scratch [`Data`], the reference and the tracking errors `e = q_d - q`,
//! `e_dot = qd_d - qd` of the last call); the law holds its gains and internal state and writes
//! `tau = u(e, e_dot, q, qd, ...)`. The laws:
//!
//! - [`Pd`]: `u = Kp e + Kd e_dot`;
//! - [`PdGravity`]: `u = Kp e + Kd e_dot + g_hat(q)`;
//! - [`Pid`]: `u = Kp e + Ki int e dt + Kd e_dot` (anti-windup, limits, derivative filter);
//! - [`Decentralized`]: `u_k = [J_k qdd_d,k] + [F_k qd_d,k] + Kp_k e_k + Ki_k int e_k + Kd_k e_dot_k`;
//! - [`ComputedTorque`]: `u = H_hat(q) (qdd_d + Kd e_dot + Kp e) + h_hat(q, qd)`;
//! - [`InverseDynamicsFeedForward`]: `u = RNEA_hat(q_d, qd_d, qdd_d) + Kp e + Kd e_dot`.
//!
//! Each law's constructor (`Pd::new(model, kp, kd, reference)`, ...) returns its `JointController`.
//! Also here: the gain checks and the allocation-free matrix-vector products the laws are written with.

pub mod computed_torque;
pub mod decentralized;
pub mod equilibrium;
pub mod gains;
pub mod pd;
pub mod pid;

use std::sync::Arc;

pub use computed_torque::{ComputedTorque, InverseDynamicsFeedForward};
pub use pd::{Pd, PdGravity};

use crate::control::{ControlInput, Controller, Diagnostics, JointReference};
use crate::math::{DMat, Real};
use crate::{Data, Error, Model, Result};

/// A joint-space feedback law run by [`JointController`]: its gains, options and internal state.
pub trait JointLaw: Clone + Send + std::fmt::Debug + 'static {
    /// The law's name (e.g. `"PDGravity"`), [`Controller::name`].
    const NAME: &'static str;
    /// Writes `tau` (`nq`) from the loop's reference and errors of this call (`lp`, already updated at
    /// `input.t`) and the measurement `input`. Allocates nothing.
    fn torque(&mut self, lp: &mut JointLoop, input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()>;
    /// Clears the internal state (nothing for a stateless law).
    fn reset(&mut self) {}
    /// The internal state (see [`Controller::state`]; empty for a stateless law).
    fn state(&self) -> Vec<Real> {
        Vec::new()
    }
    /// Restores [`JointLaw::state`] (see [`Controller::set_state`]).
    fn set_state(&mut self, state: &[Real]) -> Result<()> {
        if state.is_empty() {
            Ok(())
        } else {
            Err(Error::length("controller state", 0, state.len()))
        }
    }
}

/// A joint-space controller: the shared [`JointLoop`] and a law `L` (see the module documentation).
/// `diagnostics()` reports the reference `q_d` and the error `e = q_d - q` of the last call (`nq` each).
#[derive(Clone, Debug)]
pub struct JointController<L: JointLaw> {
    lp: JointLoop,
    law: L,
}

impl<L: JointLaw> JointController<L> {
    /// The controller of `law` on the loop `lp`.
    pub fn from_parts(lp: JointLoop, law: L) -> Self {
        JointController { lp, law }
    }
    /// The law (gains, options, internal state).
    pub fn law(&self) -> &L {
        &self.law
    }
    /// The shared loop state (model, reference, errors of the last call).
    pub fn joint_loop(&self) -> &JointLoop {
        &self.lp
    }
    /// The model the controller believes.
    pub fn model(&self) -> &Arc<Model> {
        &self.lp.model
    }
}

impl<L: JointLaw> Controller for JointController<L> {
    fn name(&self) -> &'static str {
        L::NAME
    }
    fn nq(&self) -> usize {
        self.lp.nq()
    }
    fn compute(&mut self, input: &ControlInput<'_>, tau: &mut [Real]) -> Result<()> {
        self.lp.update(input, tau)?;
        self.law.torque(&mut self.lp, input, tau)?;
        check_output(L::NAME, tau)
    }
    fn reset(&mut self) {
        self.law.reset();
    }
    fn state(&self) -> Vec<Real> {
        self.law.state()
    }
    fn set_state(&mut self, state: &[Real]) -> Result<()> {
        self.law.set_state(state)
    }
    fn diagnostics(&self) -> Diagnostics<'_> {
        Diagnostics { reference: &self.lp.q_d, error: &self.lp.e, ..Diagnostics::default() }
    }
    fn set_joint_reference(&mut self, q_d: &[Real], qd_d: &[Real], qdd_d: &[Real]) -> Result<()> {
        let nq = self.lp.nq();
        for (what, x) in [("q_d", q_d), ("qd_d", qd_d), ("qdd_d", qdd_d)] {
            if x.len() != nq {
                return Err(Error::length(what, nq, x.len()));
            }
        }
        self.lp.q_d.copy_from_slice(q_d);
        self.lp.qd_d.copy_from_slice(qd_d);
        self.lp.qdd_d.copy_from_slice(qdd_d);
        self.lp.external = true;
        Ok(())
    }
}

/// A controller's output check: a non-finite torque (from finite inputs: gains or references so large that
/// the law overflows) is an `Error::NonFinite` naming the law, never a silent inf/NaN.
pub fn check_output(law: &str, tau: &[Real]) -> Result<()> {
    match tau.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(index) => Err(Error::NonFinite {
            what: format!("{law} torque from finite inputs (the law overflowed: check the gains and the reference)"),
            index,
        }),
    }
}

/// The state a joint-space law reads at each call: the believed model, its scratch `Data`, the reference
/// sample `(q_d, qd_d, qdd_d)` and the errors `e = q_d - q`, `e_dot = qd_d - qd` (all `nq`).
#[derive(Clone, Debug)]
pub struct JointLoop {
    /// The model the controller believes (the "hats" `H_hat`, `h_hat` of the notes).
    pub model: Arc<Model>,
    /// Scratch space of the model-based terms (gravity, inverse dynamics).
    pub data: Data,
    /// The reference followed.
    pub reference: JointReference,
    /// `q_d(t)` of the last call (`nq`, rad or m).
    pub q_d: Vec<Real>,
    /// `qd_d(t)` of the last call (`nq`).
    pub qd_d: Vec<Real>,
    /// `qdd_d(t)` of the last call (`nq`).
    pub qdd_d: Vec<Real>,
    /// `e = q_d - q` of the last call (`nq`).
    pub e: Vec<Real>,
    /// `e_dot = qd_d - qd` of the last call (`nq`).
    pub e_dot: Vec<Real>,
    /// An `nq` scratch vector for the laws.
    pub scratch: Vec<Real>,
    /// Whether `(q_d, qd_d, qdd_d)` were set by [`Controller::set_joint_reference`] (then `update` keeps
    /// them instead of evaluating `reference`).
    pub external: bool,
}

impl JointLoop {
    /// The loop of `model` following `reference` (`None`: hold the neutral configuration
    /// `model.neutral()`). Errors: `Error::Shape` when the reference does not have `nq` coordinates,
    /// `Error::NonFinite` for a non-finite constant reference.
    pub fn new(model: Arc<Model>, reference: Option<JointReference>) -> Result<Self> {
        let nq = model.nq;
        let reference = reference.unwrap_or_else(|| JointReference::Constant(model.neutral()));
        if reference.dof() != nq {
            return Err(Error::length("reference", nq, reference.dof()));
        }
        if let JointReference::Constant(c) = &reference {
            crate::error::check_finite("reference", c)?;
        }
        let data = Data::new(&model);
        let mut s = JointLoop {
            model,
            data,
            reference,
            q_d: vec![0.0; nq],
            qd_d: vec![0.0; nq],
            qdd_d: vec![0.0; nq],
            e: vec![0.0; nq],
            e_dot: vec![0.0; nq],
            scratch: vec![0.0; nq],
            external: false,
        };
        // the reference and error getters answer q_d(0) before the first call
        s.reference.eval(0.0, &mut s.q_d, &mut s.qd_d, &mut s.qdd_d);
        Ok(s)
    }

    /// Number of coordinates.
    #[inline]
    pub fn nq(&self) -> usize {
        self.model.nq
    }

    /// Checks the lengths of `input` and `tau`, evaluates the reference at `input.t` (unless set from outside,
    /// [`JointLoop::external`]) and the errors
    /// `e = q_d - q`, `e_dot = qd_d - qd`. Allocates nothing (except to build an error).
    pub fn update(&mut self, input: &ControlInput<'_>, tau: &[Real]) -> Result<()> {
        let nq = self.nq();
        if input.q.len() != nq {
            return Err(Error::length("q", nq, input.q.len()));
        }
        if input.qd.len() != nq {
            return Err(Error::length("qd", nq, input.qd.len()));
        }
        if tau.len() != nq {
            return Err(Error::length("tau", nq, tau.len()));
        }
        if !self.external {
            self.reference.eval(input.t, &mut self.q_d, &mut self.qd_d, &mut self.qdd_d);
        }
        for k in 0..nq {
            self.e[k] = self.q_d[k] - input.q[k];
            self.e_dot[k] = self.qd_d[k] - input.qd[k];
        }
        Ok(())
    }
}

/// `out += m x` for an `n x n` matrix `m` (column-major loop, no allocation).
#[inline]
pub fn mul_add(m: &DMat, x: &[Real], out: &mut [Real]) {
    debug_assert!(m.nrows() == out.len() && m.ncols() == x.len());
    let data = m.as_slice();
    for (j, &xj) in x.iter().enumerate() {
        if xj == 0.0 {
            continue;
        }
        let col = &data[j * out.len()..(j + 1) * out.len()];
        for (o, &mij) in out.iter_mut().zip(col) {
            *o += mij * xj;
        }
    }
}

/// A gain matrix `K` (`nq x nq`) with a fast path for the common diagonal case.
#[derive(Clone, Debug)]
pub struct Gain {
    matrix: DMat,
    diagonal: Option<Vec<Real>>,
}

impl Gain {
    /// Checks `k` (see [`check_gain`]) and records whether it is diagonal.
    pub fn new(what: &str, k: DMat, nq: usize) -> Result<Self> {
        check_gain(what, &k, nq)?;
        let is_diagonal = (0..nq).all(|j| (0..nq).all(|i| i == j || k[(i, j)] == 0.0));
        let diagonal = is_diagonal.then(|| (0..nq).map(|i| k[(i, i)]).collect());
        Ok(Gain { matrix: k, diagonal })
    }

    /// The matrix `K`.
    #[inline]
    pub fn matrix(&self) -> &DMat {
        &self.matrix
    }

    /// `out += K x` (no allocation).
    #[inline]
    pub fn mul_add(&self, x: &[Real], out: &mut [Real]) {
        match &self.diagonal {
            Some(d) => {
                for ((o, &k), &xi) in out.iter_mut().zip(d).zip(x) {
                    *o += k * xi;
                }
            }
            None => mul_add(&self.matrix, x, out),
        }
    }
}

/// Checks a gain matrix: `nq x nq`, finite, non-negative on the diagonal (`Error::Shape`,
/// `Error::NonFinite`, `Error::Invalid` naming `what`).
pub fn check_gain(what: &str, k: &DMat, nq: usize) -> Result<()> {
    if k.nrows() != nq || k.ncols() != nq {
        return Err(Error::Shape {
            what: what.into(),
            expected: format!("{nq} x {nq}"),
            got: format!("{} x {}", k.nrows(), k.ncols()),
        });
    }
    crate::error::check_finite(what, k.as_slice())?;
    if (0..nq).any(|i| k[(i, i)] < 0.0) {
        return Err(Error::invalid(what, "gains must be >= 0 on the diagonal"));
    }
    Ok(())
}

/// Checks an optional per-joint vector: `nq` entries, finite, each `> 0` (or `>= 0` when `allow_zero`).
pub fn check_positive(what: &str, x: &[Real], nq: usize, allow_zero: bool) -> Result<()> {
    crate::error::check_vector(what, x, nq)?;
    if x.iter().any(|&v| v < 0.0 || (!allow_zero && v == 0.0)) {
        let bound = if allow_zero { ">= 0" } else { "> 0" };
        return Err(Error::invalid(what, format!("every entry must be {bound}")));
    }
    Ok(())
}
