//! The analytical dynamics derivatives on `armkit.Robot` (issue 18): `inverse_dynamics_derivatives`
//! and `forward_dynamics_derivatives`, each taking `(nq,)` inputs or `(n, nq)` batches and returning a
//! tuple of `(nq, nq)` or `(n, nq, nq)` matrices.

use numpy::PyArrayDyn;
use pyo3::prelude::*;

use armkit::algo::{self, ExternalWrench};
use armkit::math::DMat;

use crate::batch::{self, In, Out};
use crate::convert::{self, Batch};
use crate::dynamics::wrenches;
use crate::robot::Robot;

/// Writes an `nq x nq` matrix row-major (numpy's C order) into `out`.
fn write_square(m: &DMat, out: &mut [f64]) {
    let n = m.nrows();
    for r in 0..n {
        for c in 0..n {
            out[r * n + c] = m[(r, c)];
        }
    }
}

/// The three state inputs and, if given, the wrenches of one derivative call.
type StateArgs<'py> = (Batch<'py>, Batch<'py>, Batch<'py>, Option<(Vec<usize>, Batch<'py>)>);

impl Robot {
    /// Reads `(q, qd, x, f_ext)`, `x` named `x_name` in errors.
    fn state_args<'py>(
        &self,
        py: Python<'py>,
        (q, qd, x, x_name): (&Bound<'py, PyAny>, &Bound<'py, PyAny>, &Bound<'py, PyAny>, &str),
        f_ext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<StateArgs<'py>> {
        let (q, qd, x) = (self.joint_input(q, "q")?, self.joint_input(qd, "qd")?, self.joint_input(x, x_name)?);
        let w = self.f_ext_arg(py, f_ext)?;
        Ok((q, qd, x, w))
    }

    /// Runs `f(model, data, q, qd, x, f_ext, outs)` over the batch into `M` fresh `(nq, nq)` (or
    /// `(n, nq, nq)`) outputs.
    fn map_derivatives<'py, const M: usize, F>(
        &self,
        py: Python<'py>,
        (q, qd, x, w): &StateArgs<'py>,
        x_name: &str,
        f: F,
    ) -> PyResult<[Bound<'py, PyArrayDyn<f64>>; M]>
    where
        F: Fn(&armkit::Model, &mut armkit::Data, [&[f64]; 3], &[ExternalWrench], [&mut [f64]; M]) + Sync,
    {
        let nq = self.model().nq;
        let empty = Vec::new();
        let mut named: Vec<(&Batch<'py>, &str)> = vec![(q, "q"), (qd, "qd"), (x, x_name)];
        if let Some((_, wb)) = w {
            named.push((wb, "f_ext"));
        }
        let (n, batched) = convert::common_batch(&named)?;
        let outs: [Bound<'py, PyArrayDyn<f64>>; M] =
            std::array::from_fn(|_| convert::output_uninit(py, batched.then_some(n), &[nq, nq]));
        {
            // SAFETY: the outputs are fresh, distinct and not yet visible to Python.
            let bufs: [Out<'_>; M] =
                std::array::from_fn(|k| Out::of(unsafe { convert::output_slice(&outs[k]) }, nq * nq));
            let frames = w.as_ref().map(|(f, _)| f.as_slice()).unwrap_or(&[]);
            let wb = w.as_ref().map(|(_, b)| In::of(b)).unwrap_or(In::broadcast(&empty));
            batch::run(
                py,
                self,
                n,
                [In::of(q), In::of(qd), In::of(x), wb],
                bufs,
                batch::MODERATE,
                |m, d, [q, qd, x, wv], o| {
                    if frames.is_empty() {
                        f(m, d, [q, qd, x], &[], o);
                    } else {
                        f(m, d, [q, qd, x], &wrenches(frames, wv), o);
                    }
                    Ok(())
                },
            )?;
        }
        Ok(outs)
    }
}

/// Two derivative matrices.
type Pair<'py> = (Bound<'py, PyArrayDyn<f64>>, Bound<'py, PyArrayDyn<f64>>);
/// Three derivative matrices.
type Triple<'py> = (Bound<'py, PyArrayDyn<f64>>, Bound<'py, PyArrayDyn<f64>>, Bound<'py, PyArrayDyn<f64>>);

#[pymethods]
impl Robot {
    /// inverse_dynamics_derivatives(q, qd, qdd, f_ext=None) -> (dtau_dq, dtau_dqd)
    ///
    /// The analytical partial derivatives of `tau = inverse_dynamics(q, qd, qdd, f_ext)`
    /// (`H(q) qdd + C(q, qd) qd + g(q) - sum_f J_f^T F_f`, armature and mimic joints included, the
    /// external wrenches held fixed in world axes): `dtau_dq[i, k] = d tau_i / d q_k` and
    /// `dtau_dqd[i, k] = d tau_i / d qd_k` (`d tau / d qdd` is `mass_matrix(q)`), by the O(n^2)
    /// world-frame recursion of Carpentier and Mansard (RSS 2018), not finite differences.
    ///
    /// Parameters: `q`, `qd`, `qdd` (nq,) or (n, nq) (rad, rad/s, rad/s^2; m for prismatic joints);
    /// `f_ext` None or a dict `{frame: wrench}` as in `inverse_dynamics`. Returns two (nq, nq) arrays,
    /// (n, nq, nq) for a batch. Raises `ShapeError` for wrong shapes or non-finite values.
    #[pyo3(signature = (q, qd, qdd, f_ext=None))]
    fn inverse_dynamics_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        f_ext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Pair<'py>> {
        let args = self.state_args(py, (q, qd, qdd, "qdd"), f_ext)?;
        let [a, b] = self.map_derivatives(py, &args, "qdd", |m, d, [q, qd, qdd], w, [oa, ob]| {
            let (dq, dqd) = algo::inverse_dynamics_derivatives(m, d, q, qd, qdd, w);
            write_square(dq, oa);
            write_square(dqd, ob);
        })?;
        Ok((a, b))
    }

    /// forward_dynamics_derivatives(q, qd, tau, f_ext=None) -> (dqdd_dq, dqdd_dqd, dqdd_dtau)
    ///
    /// The analytical partial derivatives of `qdd = forward_dynamics(q, qd, tau, f_ext)`:
    /// `dqdd_dq = -H^-1 dtau_dq`, `dqdd_dqd = -H^-1 dtau_dqd` (inverse-dynamics derivatives at
    /// `qdd = forward_dynamics(q, qd, tau)`) and `dqdd_dtau = H(q)^-1` (Cholesky of the mass matrix).
    /// Joint damping and friction are not included (as in `forward_dynamics`).
    ///
    /// Parameters: `q`, `qd`, `tau` (nq,) or (n, nq); `f_ext` None or a dict `{frame: wrench}` as in
    /// `forward_dynamics`. Returns three (nq, nq) arrays, (n, nq, nq) for a batch. Raises `ShapeError`
    /// for wrong shapes or non-finite values.
    #[pyo3(signature = (q, qd, tau, f_ext=None))]
    fn forward_dynamics_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        f_ext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Triple<'py>> {
        let args = self.state_args(py, (q, qd, tau, "tau"), f_ext)?;
        let [a, b, c] = self.map_derivatives(py, &args, "tau", |m, d, [q, qd, tau], w, [oa, ob, oc]| {
            let (dq, dqd, dtau) = algo::forward_dynamics_derivatives(m, d, q, qd, tau, w);
            write_square(dq, oa);
            write_square(dqd, ob);
            write_square(dtau, oc);
        })?;
        Ok((a, b, c))
    }
}
