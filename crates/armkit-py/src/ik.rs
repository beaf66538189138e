//! Inverse kinematics, redundancy, singularity analysis and statics methods of `armkit.Robot`.

use numpy::{PyArray1, PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

use armkit::algo::{self, redundancy, singularity};
use armkit::ik::{self, analytic::AnalyticIk, IkMode, IkOptions, IkWorkspace};
use armkit::math::{DMat, DVec, Real, Vec6};
use armkit::spatial::{Force, Se3};

use crate::batch::{self, In, Out};
use crate::convert;
use crate::errors::{shape_err, value_err, IntoPyResult};
use crate::robot::{reference_arg, Robot};

/// Two arrays returned together (axes and lengths, task and joint directions).
type ArrayPair<'py> = (Bound<'py, PyArrayDyn<f64>>, Bound<'py, PyArrayDyn<f64>>);

/// The outcome of `Robot.ik`: `q` (nq,) within limits, `success`, `iterations`, `restarts`,
/// `position_error` (m) and `rotation_error` (rad) of the masked task axes at `q`.
#[pyclass(module = "armkit", name = "IkResult", get_all, frozen)]
pub struct PyIkResult {
    /// The configuration found, `(nq,)` (the best one when `success` is False).
    q: Py<PyArrayDyn<f64>>,
    /// True when both tolerances are met.
    success: bool,
    /// Solver iterations, all runs together.
    iterations: usize,
    /// Random restarts used.
    restarts: usize,
    /// Norm of the masked position error, m.
    position_error: f64,
    /// Norm of the masked rotation error, rad.
    rotation_error: f64,
}

#[pymethods]
impl PyIkResult {
    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "IkResult(success={}, q={}, iterations={}, restarts={}, position_error={:.3e}, rotation_error={:.3e})",
            if self.success { "True" } else { "False" },
            self.q.bind(py).repr().map(|r| r.to_string()).unwrap_or_default(),
            self.iterations,
            self.restarts,
            self.position_error,
            self.rotation_error
        )
    }

    fn __bool__(&self) -> bool {
        self.success
    }
}

/// Builds the core options from the keyword arguments shared by `ik`, `ik_batch` and `ik_all`.
#[allow(clippy::too_many_arguments)]
fn options(
    mode: &str,
    position_tolerance: f64,
    rotation_tolerance: f64,
    max_time: Option<f64>,
    max_restarts: usize,
    max_iterations: usize,
    rng_seed: u64,
    weights: Option<Vec<f64>>,
    error_frame: &str,
) -> PyResult<IkOptions> {
    let mode: IkMode = mode.parse().py()?;
    let error_frame = match error_frame {
        "world" => ik::ErrorFrame::World,
        "local" => ik::ErrorFrame::Local,
        _ => return Err(value_err(format!("error_frame: '{error_frame}': expected 'world' or 'local'"))),
    };
    if max_time.is_some_and(|t| !(t.is_finite() && t > 0.0)) {
        return Err(value_err("max_time must be None or a positive number of seconds"));
    }
    let weights = match weights {
        None => [1.0; 6],
        Some(w) => <[f64; 6]>::try_from(w.as_slice())
            .map_err(|_| shape_err(format!("weights: expected 6 values, got {}", w.len())))?,
    };
    Ok(IkOptions {
        mode,
        weights,
        error_frame,
        position_tolerance,
        rotation_tolerance,
        max_time: max_time.map(std::time::Duration::from_secs_f64),
        max_iterations,
        max_restarts,
        rng_seed,
        ..IkOptions::default()
    })
}

#[pymethods]
impl Robot {
    /// ik(target, frame=None, seed=None, *, mode="pose", position_tolerance=1e-6, rotation_tolerance=1e-6,
    ///    max_time=None, max_restarts=1000, max_iterations=10000, rng_seed=0, weights=None,
    ///    error_frame="world") -> IkResult
    ///
    /// Numerical inverse kinematics of `frame` (default: the end effector) for `target`, a (4, 4)
    /// `world_from_frame` transform: projected Levenberg-Marquardt within the joint limits, from `seed`
    /// (nq,) (default: mid-limits), then random restarts (deterministic for `rng_seed`) until
    /// `max_iterations` iterations or `max_restarts` restarts in all, and, when `max_time` is given, within
    /// `max_time` seconds (the default budget counts iterations only, so the result never depends on the
    /// machine's load). `mode`: "pose", "position" or "orientation"; `weights`: 6 per-axis weights
    /// `[x, y, z, rx, ry, rz]` in `error_frame` axes ("world" or "local"), 0 masks an axis. The returned
    /// `q` is always within the limits; an unreachable target gives `success=False`.
    #[pyo3(signature = (target, frame=None, seed=None, *, mode="pose", position_tolerance=1e-6,
        rotation_tolerance=1e-6, max_time=None, max_restarts=1000, max_iterations=10000, rng_seed=0,
        weights=None, error_frame="world"))]
    #[allow(clippy::too_many_arguments)]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        target: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        seed: Option<&Bound<'py, PyAny>>,
        mode: &str,
        position_tolerance: f64,
        rotation_tolerance: f64,
        max_time: Option<f64>,
        max_restarts: usize,
        max_iterations: usize,
        rng_seed: u64,
        weights: Option<Vec<f64>>,
        error_frame: &str,
    ) -> PyResult<PyIkResult> {
        let f = self.frame_arg(frame)?;
        let x = convert::pose(target, "target")?;
        let seed = seed.map(|s| self.joint_vector(s, "seed")).transpose()?;
        let o = options(
            mode,
            position_tolerance,
            rotation_tolerance,
            max_time,
            max_restarts,
            max_iterations,
            rng_seed,
            weights,
            error_frame,
        )?;
        let model = self.model_arc();
        let r = py.detach(|| {
            let mut ws = IkWorkspace::new(&model);
            ik::solve(&model, &mut ws, &x, f, seed.as_deref(), &o)
        });
        let r = r.py()?;
        Ok(PyIkResult {
            q: convert::vector_to_py(py, &r.q).unbind(),
            success: r.success,
            iterations: r.iterations,
            restarts: r.restarts,
            position_error: r.position_error,
            rotation_error: r.rotation_error,
        })
    }

    /// ik_batch(targets, seeds=None, frame=None, *, mode="pose", position_tolerance=1e-6,
    ///          rotation_tolerance=1e-6, max_time=None, max_restarts=1000, max_iterations=10000, rng_seed=0,
    ///          weights=None, error_frame="world") -> dict
    ///
    /// `ik` for every transform of `targets` (n, 4, 4), in parallel with the GIL released; `seeds` is
    /// (nq,) (shared) or (n, nq). The options mean what they mean for `ik`: `mode` ("pose", "position",
    /// "orientation"), `position_tolerance` (m) and `rotation_tolerance` (rad), the budget per target
    /// (`max_iterations`, `max_restarts`, and a wall-clock `max_time` in seconds only when given), `weights`
    /// (6 per-axis weights in `error_frame` axes, "world" or "local"). Returns a dict of arrays: `q` (n, nq), `success` (n,) bool,
    /// `iterations` (n,), `restarts` (n,), `position_error` (n,), `rotation_error` (n,). Target `i` uses
    /// `rng_seed + i`, so the result does not depend on the thread count.
    #[pyo3(signature = (targets, seeds=None, frame=None, *, mode="pose", position_tolerance=1e-6,
        rotation_tolerance=1e-6, max_time=None, max_restarts=1000, max_iterations=10000, rng_seed=0,
        weights=None, error_frame="world"))]
    #[allow(clippy::too_many_arguments)]
    fn ik_batch<'py>(
        &self,
        py: Python<'py>,
        targets: &Bound<'py, PyAny>,
        seeds: Option<&Bound<'py, PyAny>>,
        frame: Option<&Bound<'py, PyAny>>,
        mode: &str,
        position_tolerance: f64,
        rotation_tolerance: f64,
        max_time: Option<f64>,
        max_restarts: usize,
        max_iterations: usize,
        rng_seed: u64,
        weights: Option<Vec<f64>>,
        error_frame: &str,
    ) -> PyResult<Bound<'py, PyDict>> {
        let f = self.frame_arg(frame)?;
        let nq = self.model().nq;
        let t = convert::batch(targets, "targets", &[4, 4])?;
        let n = t.n;
        let xs: Vec<Se3> = (0..n).map(|i| convert::read_se3(t.item(i))).collect::<armkit::Result<_>>().py()?;
        let seeds = match seeds {
            None => None,
            Some(s) => {
                let b = self.joint_input(s, "seeds")?;
                if b.batched && b.n != n {
                    return Err(shape_err(format!("seeds: {} items for {n} targets", b.n)));
                }
                Some((b.as_slice().to_vec(), b.batched))
            }
        };
        let o = options(
            mode,
            position_tolerance,
            rotation_tolerance,
            max_time,
            max_restarts,
            max_iterations,
            rng_seed,
            weights,
            error_frame,
        )?;
        let model = self.model_arc();
        let mut q_out = vec![0.0; n * nq];
        let mut stats: Vec<Option<ik::IkStats>> = vec![None; n];
        let result: armkit::Result<()> = py.detach(|| {
            crate::threads::install(|| {
                let chunk = n.div_ceil(crate::threads::current() * 4).max(1);
                q_out.par_chunks_mut(chunk * nq).zip(stats.par_chunks_mut(chunk)).enumerate().try_for_each(
                    |(c, (qs, st))| {
                        let mut ws = IkWorkspace::new(&model);
                        for (j, s) in st.iter_mut().enumerate() {
                            let i = c * chunk + j;
                            let seed = seeds
                                .as_ref()
                                .map(|(v, batched)| if *batched { &v[i * nq..(i + 1) * nq] } else { &v[..] });
                            let oi = IkOptions { rng_seed: o.rng_seed.wrapping_add(i as u64), ..o.clone() };
                            *s = Some(ik::solve_in_place(&model, &mut ws, &xs[i], f, seed, &oi)?);
                            qs[j * nq..(j + 1) * nq].copy_from_slice(ws.solution());
                        }
                        Ok(())
                    },
                )
            })
        });
        result.py()?;
        let stats: Vec<ik::IkStats> = stats.into_iter().map(|s| s.expect("every item solved")).collect();
        let d = PyDict::new(py);
        let q = PyArray1::from_vec(py, q_out).reshape([n, nq])?;
        d.set_item("q", q)?;
        d.set_item("success", PyArray1::from_iter(py, stats.iter().map(|s| s.success)))?;
        d.set_item("iterations", PyArray1::from_iter(py, stats.iter().map(|s| s.iterations as i64)))?;
        d.set_item("restarts", PyArray1::from_iter(py, stats.iter().map(|s| s.restarts as i64)))?;
        d.set_item("position_error", PyArray1::from_iter(py, stats.iter().map(|s| s.position_error)))?;
        d.set_item("rotation_error", PyArray1::from_iter(py, stats.iter().map(|s| s.rotation_error)))?;
        Ok(d)
    }

    /// ik_all(target, frame=None, *, attempts=200, cluster_tolerance=1e-3, position_tolerance=1e-6,
    ///        rotation_tolerance=1e-6, rng_seed=0) -> (k, nq)
    ///
    /// Every distinct solution within limits found by `attempts` solves from random seeds, clustered by
    /// joint-space distance (revolute differences wrapped, so `q` and `q + 2 pi` are one solution).
    #[pyo3(signature = (target, frame=None, *, attempts=200, cluster_tolerance=1e-3, position_tolerance=1e-6,
        rotation_tolerance=1e-6, rng_seed=0))]
    #[allow(clippy::too_many_arguments)]
    fn ik_all<'py>(
        &self,
        py: Python<'py>,
        target: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        attempts: usize,
        cluster_tolerance: f64,
        position_tolerance: f64,
        rotation_tolerance: f64,
        rng_seed: u64,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let f = self.frame_arg(frame)?;
        let x = convert::pose(target, "target")?;
        let o = IkOptions { position_tolerance, rotation_tolerance, rng_seed, ..IkOptions::default() };
        let model = self.model_arc();
        let sols = py
            .detach(|| {
                let mut ws = IkWorkspace::new(&model);
                ik::solve_all(&model, &mut ws, &x, f, &o, attempts, cluster_tolerance)
            })
            .py()?;
        let m = DMat::from_fn(sols.len(), model.nq, |r, c| sols[r][c]);
        convert::matrix_to_py(py, &m)
    }

    /// ik_analytic(target, frame=None, *, aliases=False, copies=None) -> (k, 6)
    ///
    /// Closed-form IK for a 6R arm whose geometry is detected from the model: axes 2, 3, 4 parallel (the
    /// UR family) or a spherical wrist with axes 2, 3 parallel (PUMA, KUKA KR). Rows are joint vectors
    /// (rad) whose FK is `target`, a (4, 4) `world_from_frame` transform.
    /// - default: the distinct closed-form branches (at most 8) that the joint limits admit, one row each:
    ///   every joint at the `+-2 pi` alias nearest its value wrapped to (-pi, pi] (that value itself when
    ///   it is within limits), like the 8 rows `ik_all` finds on a UR5;
    /// - `aliases=True`: every in-limit solution, each branch with all the `+-2 pi` aliases the limits
    ///   admit (8 branches x 2^6 = 512 rows on a UR5 with +-2 pi limits);
    /// - `copies=False` (the former spelling): the branches wrapped to (-pi, pi], not filtered by limits;
    ///   `copies=True` is `aliases=True`.
    /// Raises ArmkitError for another geometry, ShapeError for a target that is not one (4, 4) transform.
    #[pyo3(signature = (target, frame=None, *, aliases=false, copies=None))]
    fn ik_analytic<'py>(
        &self,
        py: Python<'py>,
        target: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        aliases: bool,
        copies: Option<bool>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let f = self.frame_arg(frame)?;
        let x = convert::pose(target, "target")?;
        let solver = AnalyticIk::new(self.model(), f).py()?;
        let sols: Vec<Vec<Real>> = match (aliases, copies) {
            (true, _) | (false, Some(true)) => solver.solve(&x).py()?,
            (false, Some(false)) => solver.branches(&x).iter().map(|b| b.to_vec()).collect(),
            (false, None) => solver.solve_distinct(&x).py()?,
        };
        let m = DMat::from_fn(sols.len(), 6, |r, c| sols[r][c]);
        convert::matrix_to_py(py, &m)
    }

    /// diff_ik(q, v, frame=None, reference="world", *, damping=0.0, weights=None, nullspace=None,
    ///         gain=1.0, q_ref=None, qd0=None) -> (nq,) or (n, nq)
    ///
    /// `qd = J# v + (I - J+ J) qd0`: the joint velocity for the frame twist `v` (6,) `[linear; angular]`
    /// in `reference`, with the damped (`damping` = lambda) pseudo-inverse weighted by the joint weights
    /// `weights` (nq,) and the exact null-space projection of a secondary joint velocity `qd0`, which the
    /// frame never feels (`J (I - J+ J) = 0`). `nullspace` names the secondary task:
    /// - an array (nq,): `qd0` itself;
    /// - `"posture"`: `qd0 = -gain (q - q_ref)` (`q_ref` defaults to the mid-limit configuration);
    /// - `"joint_limits"`: `qd0 = -gain grad H_lim(q)`, away from the limits (Liégeois' measure);
    /// - `"manipulability"`: `qd0 = +gain grad w(q)`, Yoshikawa's manipulability of the frame.
    /// `qd0=` is accepted as a synonym of an array `nullspace`.
    ///
    /// Batch axis: `q`, `v`, `weights`, an array `nullspace` and `q_ref` each take a leading axis of `n`
    /// items (or none: broadcast); the result is then `(n, nq)`, each row equal to the single call, computed
    /// on all cores with the GIL released.
    #[pyo3(signature = (q, v, frame=None, reference="world", *, damping=0.0, weights=None, nullspace=None,
                        gain=1.0, q_ref=None, qd0=None))]
    #[allow(clippy::too_many_arguments)]
    fn diff_ik<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        reference: &str,
        damping: f64,
        weights: Option<&Bound<'py, PyAny>>,
        nullspace: Option<&Bound<'py, PyAny>>,
        gain: f64,
        q_ref: Option<&Bound<'py, PyAny>>,
        qd0: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let f = self.frame_arg(frame)?;
        let r = reference_arg(reference)?;
        let q = self.joint_input(q, "q")?;
        let v = convert::batch(v, "v", &[6])?;
        let w = weights.map(|w| self.joint_input(w, "weights")).transpose()?;
        if !gain.is_finite() {
            return Err(value_err("gain must be finite"));
        }
        let task = match (nullspace, qd0) {
            (Some(_), Some(_)) => return Err(value_err("give either nullspace= or qd0=, not both")),
            (Some(n), None) => Some(n),
            (None, Some(z)) => Some(z),
            (None, None) => None,
        };
        let model = self.model();
        let nq = model.nq;
        let (kind, z) = match task {
            None => (Secondary::None, None),
            Some(t) => match t.extract::<String>() {
                Ok(name) => match name.as_str() {
                    "posture" => (Secondary::Posture, None),
                    "joint_limits" => (Secondary::JointLimits, None),
                    "manipulability" => (Secondary::Manipulability, None),
                    other => {
                        return Err(value_err(format!(
                        "nullspace '{other}': expected 'posture', 'joint_limits', 'manipulability' or an array (nq,)"
                    )))
                    }
                },
                Err(_) => (Secondary::Array, Some(self.joint_input(t, "nullspace")?)),
            },
        };
        let q_ref = match (kind, q_ref) {
            (Secondary::Posture, Some(x)) => Some(self.joint_input(x, "q_ref")?),
            _ => None,
        };
        let mid: Vec<Real> =
            (0..nq).map(|k| if model.is_bounded(k) { 0.5 * (model.lower[k] + model.upper[k]) } else { 0.0 }).collect();
        let mut named: Vec<(&convert::Batch<'py>, &str)> = vec![(&q, "q"), (&v, "v")];
        for (b, what) in [(&w, "weights"), (&z, "nullspace"), (&q_ref, "q_ref")] {
            if let Some(b) = b {
                named.push((b, what));
            }
        }
        let (n, batched) = convert::common_batch(&named)?;
        let none: [f64; 0] = [];
        let ins = [
            In::of(&q),
            In::of(&v),
            w.as_ref().map(In::of).unwrap_or(In::broadcast(&none)),
            z.as_ref().map(In::of).unwrap_or(In::broadcast(&none)),
            q_ref.as_ref().map(In::of).unwrap_or(In::broadcast(&mid)),
        ];
        let out = convert::output(py, batched.then_some(n), &[nq]);
        {
            // SAFETY: `out` is fresh and not yet visible to Python.
            let buf = unsafe { convert::output_slice(&out) };
            batch::run(py, self, n, ins, [Out::of(buf, nq)], batch::CHEAP, |m, d, [q, v, w, z, q_ref], [o]| {
                let v = Vec6::from_column_slice(v);
                let qd0: Option<DVec> = match kind {
                    Secondary::None => None,
                    Secondary::Array => Some(DVec::from_column_slice(z)),
                    Secondary::Posture => Some(-gain * redundancy::posture_gradient(q, q_ref)),
                    Secondary::JointLimits => Some(-gain * redundancy::joint_limit_gradient(m, q)),
                    Secondary::Manipulability => Some(gain * redundancy::manipulability_gradient(m, d, q, f, None)?),
                };
                let w = (!w.is_empty()).then_some(w);
                let qd = redundancy::diff_ik(m, d, q, &v, f, r, damping, w, qd0.as_ref().map(|x| x.as_slice()))?;
                o.copy_from_slice(qd.as_slice());
                Ok(())
            })?;
        }
        Ok(out)
    }

    /// condition_number(q, frame=None, reference="world") -> float or (n,)
    ///
    /// `sigma_max / sigma_min` of the frame Jacobian (inf at a singularity). `q` (nq,) or (n, nq).
    #[pyo3(signature = (q, frame=None, reference="world"))]
    fn condition_number<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        reference: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let f = self.frame_arg(frame)?;
        let r = reference_arg(reference)?;
        let q = self.joint_input(q, "q")?;
        self.map_scalar_allowing_infinity(py, [(&q, "q")], |m, d, [q]| singularity::condition_number(m, d, q, f, r))
    }

    /// null_space(q, frame=None, tol=1e-6) -> (nq, k), or a list of n such arrays
    ///
    /// An orthonormal basis of the null space of the world-reference frame Jacobian: joint motions
    /// `qd` with `|J qd| <= tol |qd|` (k = nq - rank J). Batch axis: `q` (n, nq) gives a list of n arrays
    /// (a list, not one array, because k varies with q), computed on all cores with the GIL released.
    #[pyo3(signature = (q, frame=None, tol=1e-6))]
    fn null_space<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        tol: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let f = self.frame_arg(frame)?;
        let q = self.joint_input(q, "q")?;
        let nq = self.model().nq;
        let (basis, k) = self.variable_columns(py, &q, nq, |m, d, q| singularity::null_space(m, d, q, f, tol))?;
        let mats: Vec<_> =
            (0..q.n).map(|i| columns_to_py(py, &basis[i * nq * nq..], nq, k[i] as usize)).collect::<PyResult<_>>()?;
        if q.batched {
            Ok(pyo3::types::PyList::new(py, mats)?.into_any())
        } else {
            Ok(mats.into_iter().next().expect("one item").into_any())
        }
    }

    /// velocity_ellipsoid(q, frame=None, reference="world") -> (axes (6, 6), lengths (6,))
    ///
    /// The velocity manipulability ellipsoid `{J qd : |qd| <= 1}`: principal axes as unit columns and
    /// their semi-axis lengths (the singular values of J, 0 along lost directions). `q` (n, nq) gives
    /// `(axes (n, 6, 6), lengths (n, 6))`.
    #[pyo3(signature = (q, frame=None, reference="world"))]
    fn velocity_ellipsoid<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        reference: &str,
    ) -> PyResult<ArrayPair<'py>> {
        self.ellipsoid(py, q, frame, reference, false)
    }

    /// force_ellipsoid(q, frame=None, reference="world") -> (axes (6, 6), lengths (6,))
    ///
    /// The force manipulability ellipsoid `{F : |J^T F| <= 1}`: the same axes as the velocity ellipsoid,
    /// lengths `1 / sigma` (inf along a lost direction, where a wrench needs no joint torque). `q` (n, nq)
    /// gives `(axes (n, 6, 6), lengths (n, 6))`.
    #[pyo3(signature = (q, frame=None, reference="world"))]
    fn force_ellipsoid<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        reference: &str,
    ) -> PyResult<ArrayPair<'py>> {
        self.ellipsoid(py, q, frame, reference, true)
    }

    /// singular_values(q, frame=None, reference="world") -> (min(6, nq),) or (n, min(6, nq))
    ///
    /// Singular values of the 6 x nq frame Jacobian, in decreasing order (rows mix m/s and rad/s).
    #[pyo3(signature = (q, frame=None, reference="world"))]
    fn singular_values<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        reference: &str,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let f = self.frame_arg(frame)?;
        let r = reference_arg(reference)?;
        let q = self.joint_input(q, "q")?;
        let k = self.model().nq.min(6);
        self.map(py, [(&q, "q")], &[k], batch::CHEAP, |m, d, [q], o| {
            o.copy_from_slice(singularity::singular_values(m, d, q, f, r)?.as_slice());
            Ok(())
        })
    }

    /// manipulability(q, frame=None) -> float or (n,)
    ///
    /// Yoshikawa's manipulability `sqrt(det(J J^T))` of the frame Jacobian. `q` (nq,) or (n, nq).
    #[pyo3(signature = (q, frame=None))]
    fn manipulability<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let f = self.frame_arg(frame)?;
        let q = self.joint_input(q, "q")?;
        self.map_scalar(py, [(&q, "q")], |m, d, [q]| singularity::manipulability(m, d, q, f))
    }

    /// singular_directions(q, frame=None, reference="world", tol=1e-6) -> (task (6, k), joint (nq, l)),
    /// or a list of n such pairs
    ///
    /// Lost task directions (unit columns `u` with `|J^T u| <= tol`) and null-space joint motions (unit
    /// columns `v` with `|J v| <= tol`). Batch axis: `q` (n, nq) gives a list of n pairs (k and l vary
    /// with q), computed on all cores with the GIL released.
    #[pyo3(signature = (q, frame=None, reference="world", tol=1e-6))]
    fn singular_directions<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        reference: &str,
        tol: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let f = self.frame_arg(frame)?;
        let r = reference_arg(reference)?;
        let q = self.joint_input(q, "q")?;
        let nq = self.model().nq;
        let (n, ts, js) = (q.n, 36, nq * nq);
        let mut task = vec![0.0; n * ts];
        let mut joint = vec![0.0; n * js];
        let mut counts = vec![0.0; n * 2];
        batch::run(
            py,
            self,
            n,
            [In::of(&q)],
            [Out::of(&mut task, ts), Out::of(&mut joint, js), Out::of(&mut counts, 2)],
            batch::CHEAP,
            |m, d, [q], [t, j, c]| {
                let s = singularity::singular_directions(m, d, q, f, r, tol)?;
                write_columns(&s.task, t);
                write_columns(&s.joint, j);
                c[0] = s.task.ncols() as f64;
                c[1] = s.joint.ncols() as f64;
                Ok(())
            },
        )?;
        let pairs: Vec<_> = (0..n)
            .map(|i| {
                let t = columns_to_py(py, &task[i * ts..], 6, counts[2 * i] as usize)?;
                let j = columns_to_py(py, &joint[i * js..], nq, counts[2 * i + 1] as usize)?;
                Ok((t, j))
            })
            .collect::<PyResult<_>>()?;
        if q.batched {
            Ok(pyo3::types::PyList::new(py, pairs)?.into_any())
        } else {
            Ok(pairs.into_iter().next().expect("one item").into_pyobject(py)?.into_any())
        }
    }

    /// is_singular(q, frame=None, tol=1e-6) -> bool, or (n,) bool
    ///
    /// True when the frame Jacobian has a singular value below `tol` (rank < min(6, nq)).
    #[pyo3(signature = (q, frame=None, tol=1e-6))]
    fn is_singular<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        tol: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let f = self.frame_arg(frame)?;
        let q = self.joint_input(q, "q")?;
        let out = self.map(py, [(&q, "q")], &[], batch::CHEAP, |m, d, [q], o| {
            o[0] = if singularity::is_singular(m, d, q, f, tol)? { 1.0 } else { 0.0 };
            Ok(())
        })?;
        if q.batched {
            out.call_method1("astype", ("bool",))
        } else {
            // SAFETY: `out` is ours and holds one scalar.
            let v = unsafe { convert::output_slice(&out) }[0];
            Ok(pyo3::types::PyBool::new(py, v != 0.0).to_owned().into_any())
        }
    }

    /// joint_torques_from_wrench(q, wrench, frame=None, reference="world") -> (nq,) or (n, nq)
    ///
    /// `tau = J^T F` for the wrench `F = [f; n]` (6,) applied at `frame`, expressed like the Jacobian's
    /// twists in `reference` ("world": force and moment about the frame origin in world axes). `q` (n, nq)
    /// and/or `wrench` (n, 6) give `(n, nq)` (the other one broadcast).
    #[pyo3(signature = (q, wrench, frame=None, reference="world"))]
    fn joint_torques_from_wrench<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        wrench: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        reference: &str,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let f = self.frame_arg(frame)?;
        let r = reference_arg(reference)?;
        let q = self.joint_input(q, "q")?;
        let w = convert::batch(wrench, "wrench", &[6])?;
        let nq = self.model().nq;
        self.map(py, [(&q, "q"), (&w, "wrench")], &[nq], batch::CHEAP, |m, d, [q, w], o| {
            let w = Force::from_vec(&Vec6::from_column_slice(w));
            algo::joint_torques_from_wrench_into(m, d, q, &w, f, r, o)
        })
    }
}

/// The secondary task of `diff_ik`.
#[derive(Clone, Copy)]
enum Secondary {
    None,
    Array,
    Posture,
    JointLimits,
    Manipulability,
}

/// Writes the columns of `m` one after the other (column-major) into `out`.
fn write_columns(m: &DMat, out: &mut [f64]) {
    out[..m.len()].copy_from_slice(m.as_slice());
}

/// The `rows x cols` matrix stored column-major at the start of `buf`, as a new (rows, cols) array.
fn columns_to_py<'py>(py: Python<'py>, buf: &[f64], rows: usize, cols: usize) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    convert::matrix_to_py(py, &DMat::from_column_slice(rows, cols, &buf[..rows * cols]))
}

impl Robot {
    /// Per item of `q`, a matrix of `rows` rows and at most `rows` columns (`f`'s result): the buffers
    /// (column-major, `rows * rows` scalars per item) and each item's column count.
    fn variable_columns<F>(
        &self,
        py: Python<'_>,
        q: &convert::Batch<'_>,
        rows: usize,
        f: F,
    ) -> PyResult<(Vec<f64>, Vec<f64>)>
    where
        F: Fn(&armkit::Model, &mut armkit::Data, &[f64]) -> armkit::Result<DMat> + Sync,
    {
        let n = q.n;
        let mut buf = vec![0.0; n * rows * rows];
        let mut cols = vec![0.0; n];
        batch::run(
            py,
            self,
            n,
            [In::of(q)],
            [Out::of(&mut buf, rows * rows), Out::of(&mut cols, 1)],
            batch::CHEAP,
            |m, d, [q], [b, c]| {
                let x = f(m, d, q)?;
                write_columns(&x, b);
                c[0] = x.ncols() as f64;
                Ok(())
            },
        )?;
        Ok((buf, cols))
    }

    /// The velocity (`force = false`) or force manipulability ellipsoid of a frame's Jacobian, per item of `q`.
    fn ellipsoid<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        reference: &str,
        force: bool,
    ) -> PyResult<ArrayPair<'py>> {
        let f = self.frame_arg(frame)?;
        let r = reference_arg(reference)?;
        let q = self.joint_input(q, "q")?;
        let lead = q.lead();
        let axes = convert::output(py, lead, &[6, 6]);
        let lengths = convert::output(py, lead, &[6]);
        {
            // SAFETY: both arrays are fresh and not yet visible to Python.
            let (a, l) = unsafe { (convert::output_slice(&axes), convert::output_slice(&lengths)) };
            batch::run(
                py,
                self,
                q.n,
                [In::of(&q)],
                [Out::of(a, 36), Out::of(l, 6)],
                batch::CHEAP,
                |m, d, [q], [a, l]| {
                    let j = singularity::task_jacobian(m, d, q, f, r, None);
                    let e = if force {
                        singularity::force_ellipsoid_of(&j)?
                    } else {
                        singularity::velocity_ellipsoid_of(&j)?
                    };
                    for row in 0..6 {
                        for col in 0..6 {
                            a[row * 6 + col] = e.axes[(row, col)];
                        }
                    }
                    l.copy_from_slice(e.lengths.as_slice());
                    Ok(())
                },
            )?;
        }
        Ok((axes, lengths))
    }
}
