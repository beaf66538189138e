//! What every joint-space controller shares: the model it believes, its scratch [`Data`], the reference
//! and the tracking errors `e = q_d - q`, `e_dot = qd_d - qd` of the last call ([`JointLoop`]), and the
//! gain checks and allocation-free matrix-vector products the laws are written with.

use std::sync::Arc;

use crate::control::{ControlInput, JointReference};
use crate::math::{DMat, Real};
use crate::{Data, Error, Model, Result};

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

    /// Checks the lengths of `input` and `tau`, evaluates the reference at `input.t` and the errors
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
        self.reference.eval(input.t, &mut self.q_d, &mut self.qd_d, &mut self.qdd_d);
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

/// The common [`crate::control::Controller`] items of a joint-space law holding its [`JointLoop`] in
/// `self.lp`: `name`, `nq`, `reference` (`q_d` of the last call), `error` (`e` of the last call),
/// `box_clone`, `as_any`, and then either `reset` with nothing to clear (`stateless`) or `reset`,
/// `state`, `set_state` delegated to the [`crate::control::pid::PidLaw`] in `self.law` (`pid_law`).
macro_rules! joint_loop_items {
    ($name:literal, stateless) => {
        $crate::control::joint::joint_loop_items!($name);
        fn reset(&mut self) {}
    };
    ($name:literal, pid_law) => {
        $crate::control::joint::joint_loop_items!($name);
        fn reset(&mut self) {
            self.law.reset();
        }
        fn state(&self) -> Vec<$crate::math::Real> {
            self.law.state()
        }
        fn set_state(&mut self, state: &[$crate::math::Real]) -> $crate::Result<()> {
            self.law.set_state(state)
        }
    };
    ($name:literal) => {
        fn name(&self) -> &'static str {
            $name
        }
        fn nq(&self) -> usize {
            self.lp.nq()
        }
        fn reference(&self) -> &[$crate::math::Real] {
            &self.lp.q_d
        }
        fn error(&self) -> &[$crate::math::Real] {
            &self.lp.e
        }
        fn box_clone(&self) -> Box<dyn $crate::control::Controller> {
            Box::new(self.clone())
        }
        fn as_any(&self) -> &dyn std::any::Any {
            self
        }
    };
}
pub(crate) use joint_loop_items;

/// Declares a PD-shaped joint-space law: the struct `{ lp: JointLoop, kp: Gain, kd: Gain }` (with the
/// given docs), its constructor `new(model, kp, kd, reference)` (`Kp`, `Kd` checked by [`Gain::new`],
/// then [`JointLoop::new`]; errors `Error::Shape` / `NonFinite` / `Invalid`) and the accessors `kp()`,
/// `kd()` (`nq x nq`, documented by the given strings) and `model()`. The caller writes the
/// `Controller` impl with the law itself.
macro_rules! pd_shaped_law {
    (
        $(#[$struct_doc:meta])*
        struct $name:ident;
        $(#[$new_doc:meta])*
        fn new;
        kp: $kp_doc:literal,
        kd: $kd_doc:literal $(,)?
    ) => {
        $(#[$struct_doc])*
        #[derive(Clone, Debug)]
        pub struct $name {
            lp: $crate::control::joint::JointLoop,
            kp: $crate::control::joint::Gain,
            kd: $crate::control::joint::Gain,
        }

        impl $name {
            $(#[$new_doc])*
            pub fn new(
                model: std::sync::Arc<$crate::Model>,
                kp: $crate::math::DMat,
                kd: $crate::math::DMat,
                reference: Option<$crate::control::JointReference>,
            ) -> $crate::Result<Self> {
                use $crate::control::joint::{Gain, JointLoop};
                let nq = model.nq;
                let (kp, kd) = (Gain::new("kp", kp, nq)?, Gain::new("kd", kd, nq)?);
                Ok($name { lp: JointLoop::new(model, reference)?, kp, kd })
            }
            #[doc = $kp_doc]
            pub fn kp(&self) -> &$crate::math::DMat {
                self.kp.matrix()
            }
            #[doc = $kd_doc]
            pub fn kd(&self) -> &$crate::math::DMat {
                self.kd.matrix()
            }
            /// The model the controller believes.
            pub fn model(&self) -> &std::sync::Arc<$crate::Model> {
                &self.lp.model
            }
        }
    };
}
pub(crate) use pd_shaped_law;
