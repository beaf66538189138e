//! The dynamics methods of `armkit.Robot`: inverse and forward dynamics, the mass matrix and its
//! inverse, the Coriolis matrix, gravity and nonlinear effects, energies, the centre of mass and the
//! task-space inertia. Every method takes `(nq,)` inputs or `(n, nq)` batches, like the kinematics.

use numpy::PyArrayDyn;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyString};

use armkit::algo::{self, ExternalWrench, TaskSelection};
use armkit::math::{Real, Vec3};
use armkit::spatial::Force;
use armkit::{Data, Model};

use crate::batch;
use crate::convert::{self, write_matrix, Batch};
use crate::errors::value_err;
use crate::robot::{reference_arg, Robot};

/// A per-state dynamics algorithm `(model, data, q, qd, qdd or tau, f_ext) -> (nq,)`, e.g.
/// `algo::inverse_dynamics` or `algo::forward_dynamics`.
type StateAlgo = for<'a> fn(&Model, &'a mut Data, &[f64], &[f64], &[f64], &[ExternalWrench]) -> &'a armkit::math::DVec;

/// The external wrenches of one item: `frames[k]` with the 6 numbers `w[6k..6k+6]` (`[f; n]`).
pub(crate) fn wrenches(frames: &[usize], w: &[f64]) -> Vec<ExternalWrench> {
    frames
        .iter()
        .enumerate()
        .map(|(k, &frame)| {
            let x = &w[6 * k..6 * k + 6];
            ExternalWrench { frame, wrench: Force::new(Vec3::new(x[0], x[1], x[2]), Vec3::new(x[3], x[4], x[5])) }
        })
        .collect()
}

/// A `rows=` argument: "full", "position", "orientation", or a sequence of row indices in `0..6`.
fn rows_arg(rows: &Bound<'_, PyAny>) -> PyResult<TaskSelection> {
    if let Ok(s) = rows.cast::<PyString>() {
        return match &*s.to_cow()? {
            "full" => Ok(TaskSelection::FULL),
            "position" => Ok(TaskSelection::POSITION),
            "orientation" => Ok(TaskSelection::ORIENTATION),
            other => Err(value_err(format!(
                "rows: '{other}': expected 'full', 'position', 'orientation' or a sequence of row indices 0..5"
            ))),
        };
    }
    let idx: Vec<i64> = rows.extract().map_err(|_| {
        PyTypeError::new_err("rows must be 'full', 'position', 'orientation' or a sequence of row indices 0..5")
    })?;
    let mut sel = [false; 6];
    for &i in &idx {
        if !(0..6).contains(&i) {
            return Err(value_err(format!("rows: index {i} is outside 0..5 (rows are [vx, vy, vz, wx, wy, wz])")));
        }
        if sel[i as usize] {
            return Err(value_err(format!("rows: index {i} is given twice")));
        }
        sel[i as usize] = true;
    }
    if idx.is_empty() {
        return Err(value_err("rows: select at least one row"));
    }
    Ok(TaskSelection(sel))
}

/// A `damping=` argument: finite and non-negative.
fn damping_arg(damping: Real) -> PyResult<Real> {
    if damping.is_finite() && damping >= 0.0 {
        Ok(damping)
    } else {
        Err(value_err(format!("damping must be finite and >= 0, got {damping}")))
    }
}

impl Robot {
    /// Runs a per-state algorithm `f(model, data, q, qd, x, f_ext) -> (nq,)` (inverse or forward dynamics)
    /// over the batch of `(q, qd, x)`, with the wrenches of `f_ext` (see [`Robot::f_ext_arg`]) when given.
    /// `x_name` names the third input in errors (`qdd` or `tau`).
    fn map_state_with_wrenches<'py>(
        &self,
        py: Python<'py>,
        (q, qd, x, x_name): (&Batch<'py>, &Batch<'py>, &Batch<'py>, &'static str),
        f_ext: Option<(Vec<usize>, Batch<'py>)>,
        f: StateAlgo,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let nq = self.model().nq;
        match f_ext {
            None => self.map(py, [(q, "q"), (qd, "qd"), (x, x_name)], &[nq], batch::MODERATE, |m, d, [q, qd, x], o| {
                o.copy_from_slice(f(m, d, q, qd, x, &[]).as_slice());
                Ok(())
            }),
            Some((frames, w)) => self.map(
                py,
                [(q, "q"), (qd, "qd"), (x, x_name), (&w, "f_ext")],
                &[nq],
                batch::MODERATE,
                |m, d, [q, qd, x, w], o| {
                    o.copy_from_slice(f(m, d, q, qd, x, &wrenches(&frames, w)).as_slice());
                    Ok(())
                },
            ),
        }
    }

    /// Reads `f_ext`: `None`, or a dict `{frame: wrench}` with `frame` a name or index and `wrench`
    /// `(6,)` or `(n, 6)` (`[f; n]`, world axes, at the frame's origin). Returns the frames and one
    /// `(k, 6)` (or `(n, k, 6)`) array of the wrenches.
    pub(crate) fn f_ext_arg<'py>(
        &self,
        py: Python<'py>,
        f_ext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Option<(Vec<usize>, Batch<'py>)>> {
        let Some(f_ext) = f_ext.filter(|f| !f.is_none()) else { return Ok(None) };
        let dict = f_ext.cast::<PyDict>().map_err(|_| {
            PyTypeError::new_err(
                "f_ext must be None or a dict {frame (name or index): wrench [fx, fy, fz, nx, ny, nz]}",
            )
        })?;
        let mut frames = Vec::new();
        let mut items = Vec::new();
        for (key, value) in dict.iter() {
            let frame = self.frame_arg(Some(&key))?;
            let what = format!("f_ext[{}]", self.model().frames[frame].name);
            items.push(convert::batch(&value, &what, &[6])?);
            frames.push(frame);
        }
        let named: Vec<(&Batch<'py>, &str)> = items.iter().map(|b| (b, "f_ext")).collect();
        let (n, batched) = convert::common_batch(&named)?;
        let k = frames.len();
        let all = convert::output(py, batched.then_some(n), &[k, 6]);
        {
            // SAFETY: fresh array.
            let buf = unsafe { convert::output_slice(&all) };
            for i in 0..n {
                for (j, b) in items.iter().enumerate() {
                    let src = if b.batched { b.item(i) } else { b.item(0) };
                    buf[(i * k + j) * 6..(i * k + j + 1) * 6].copy_from_slice(src);
                }
            }
        }
        Ok(Some((frames, convert::batch(all.as_any(), "f_ext", &[k, 6])?)))
    }

    /// A scalar per item: a Python float unbatched, `(n,)` batched.
    pub(crate) fn map_scalar<'py, const K: usize, F>(
        &self,
        py: Python<'py>,
        xs: [(&Batch<'py>, &str); K],
        f: F,
    ) -> PyResult<Bound<'py, PyAny>>
    where
        F: Fn(&Model, &mut Data, [&[f64]; K]) -> armkit::Result<Real> + Sync,
    {
        self.map_scalar_impl(py, xs, false, f)
    }

    /// [`Robot::map_scalar`] for a scalar whose infinity is a right answer (the condition number at a
    /// singularity): only NaN is refused.
    pub(crate) fn map_scalar_allowing_infinity<'py, const K: usize, F>(
        &self,
        py: Python<'py>,
        xs: [(&Batch<'py>, &str); K],
        f: F,
    ) -> PyResult<Bound<'py, PyAny>>
    where
        F: Fn(&Model, &mut Data, [&[f64]; K]) -> armkit::Result<Real> + Sync,
    {
        self.map_scalar_impl(py, xs, true, f)
    }

    fn map_scalar_impl<'py, const K: usize, F>(
        &self,
        py: Python<'py>,
        xs: [(&Batch<'py>, &str); K],
        allow_infinity: bool,
        f: F,
    ) -> PyResult<Bound<'py, PyAny>>
    where
        F: Fn(&Model, &mut Data, [&[f64]; K]) -> armkit::Result<Real> + Sync,
    {
        let batched = convert::common_batch(&xs)?.1;
        let write = |m: &Model, d: &mut Data, x: [&[f64]; K], o: &mut [f64]| {
            o[0] = f(m, d, x)?;
            Ok(())
        };
        let out = if allow_infinity {
            self.map_allowing_infinity(py, xs, &[], batch::MODERATE, write)?
        } else {
            self.map(py, xs, &[], batch::MODERATE, write)?
        };
        if batched {
            Ok(out.into_any())
        } else {
            // SAFETY: `out` is ours and holds one scalar.
            let v = unsafe { convert::output_slice(&out) }[0];
            Ok(PyFloat::new(py, v).into_any())
        }
    }
}

impl Robot {
    /// The batched `inverse_dynamics` without external wrenches on a model without mimic joints: the
    /// `(n, nq)` batch in chunks (multiples of `algo::rnea_lanes::LANES` states) through the lane kernel
    /// `RneaLanes`, over the thread pool with the GIL released (one workspace per chunk). Every row is bit
    /// for bit the per-call result.
    fn inverse_dynamics_lanes<'py>(
        &self,
        py: Python<'py>,
        q: &Batch<'py>,
        qd: &Batch<'py>,
        qdd: &Batch<'py>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        use rayon::prelude::*;
        let (n, _) = convert::common_batch(&[(q, "q"), (qd, "qd"), (qdd, "qdd")])?;
        let model: &Model = self.model();
        let nq = model.nq;
        let out = convert::array(py, Some(n), &[nq], false)?;
        // SAFETY: `out` is fresh and not yet visible to Python.
        let tau = unsafe { convert::output_slice(&out) };
        let (q, qd, qdd) = (q.as_slice(), qd.as_slice(), qdd.as_slice());
        if n == 0 || nq == 0 {
            return Ok(out);
        }
        let lanes = algo::rnea_lanes::LANES;
        let threads = crate::threads::current();
        let mut run = || {
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                if threads < 2 || n < batch::MODERATE {
                    algo::RneaLanes::new(model).inverse_dynamics(model, q, qd, qdd, tau);
                    return;
                }
                let chunk = n.div_ceil(threads * 4).div_ceil(lanes) * lanes * nq;
                crate::threads::install(|| {
                    tau.par_chunks_mut(chunk).enumerate().for_each(|(c, t)| {
                        let r = c * chunk..c * chunk + t.len();
                        algo::RneaLanes::new(model).inverse_dynamics(model, &q[r.clone()], &qd[r.clone()], &qdd[r], t);
                    })
                })
            }))
        };
        let result = if threads < 2 || n < batch::MODERATE { run() } else { py.detach(run) };
        result.map_err(|payload| crate::errors::panic_err(&*payload))?;
        convert::check_finite_output("inverse_dynamics", tau, nq, true)?;
        Ok(out)
    }
}

#[pymethods]
impl Robot {
    /// inverse_dynamics(q, qd, qdd, f_ext=None) -> (nq,) or (n, nq)
    ///
    /// The joint torques `tau = H(q) qdd + C(q, qd) qd + g(q) - sum_f J_f(q)^T F_f` (recursive
    /// Newton-Euler). `H` includes the joint armature; gravity is `robot.gravity`; joint damping and
    /// friction are not included. `f_ext` is None or a dict `{frame: wrench}`: `frame` a name or index,
    /// `wrench` the `[fx, fy, fz, nx, ny, nz]` the environment applies at the frame's origin, in world
    /// axes (shape (6,) or (n, 6)). Alias: `rnea`.
    #[pyo3(signature = (q, qd, qdd, f_ext=None))]
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        f_ext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (q, qd, qdd) = (self.joint_input(q, "q")?, self.joint_input(qd, "qd")?, self.joint_input(qdd, "qdd")?);
        match self.f_ext_arg(py, f_ext)? {
            None if q.batched && qd.batched && qdd.batched && !self.model().has_mimic() => {
                self.inverse_dynamics_lanes(py, &q, &qd, &qdd)
            }
            w => self.map_state_with_wrenches(py, (&q, &qd, &qdd, "qdd"), w, algo::inverse_dynamics),
        }
    }

    /// rnea(q, qd, qdd, f_ext=None) -> (nq,) or (n, nq): the same as `inverse_dynamics`.
    #[pyo3(signature = (q, qd, qdd, f_ext=None))]
    fn rnea<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        f_ext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.inverse_dynamics(py, q, qd, qdd, f_ext)
    }

    /// forward_dynamics(q, qd, tau, f_ext=None) -> (nq,) or (n, nq)
    ///
    /// The joint accelerations `qdd = H^-1 (tau - C qd - g + sum_f J_f^T F_f)` (articulated-body
    /// algorithm; for a robot with mimic joints a Cholesky solve with the mass matrix). `f_ext` as in
    /// `inverse_dynamics`. Alias: `aba`.
    #[pyo3(signature = (q, qd, tau, f_ext=None))]
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        f_ext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (q, qd, tau) = (self.joint_input(q, "q")?, self.joint_input(qd, "qd")?, self.joint_input(tau, "tau")?);
        let w = self.f_ext_arg(py, f_ext)?;
        self.map_state_with_wrenches(py, (&q, &qd, &tau, "tau"), w, algo::forward_dynamics)
    }

    /// aba(q, qd, tau, f_ext=None) -> (nq,) or (n, nq): the same as `forward_dynamics`.
    #[pyo3(signature = (q, qd, tau, f_ext=None))]
    fn aba<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        f_ext: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.forward_dynamics(py, q, qd, tau, f_ext)
    }

    /// mass_matrix(q) -> (nq, nq) or (n, nq, nq)
    ///
    /// The joint-space inertia matrix `H(q)` (composite rigid body algorithm), symmetric, armature on the
    /// diagonal: the kinetic energy is `qd^T H qd / 2`. Alias: `crba`.
    fn mass_matrix<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let q = self.joint_input(q, "q")?;
        let nq = self.model().nq;
        self.map(py, [(&q, "q")], &[nq, nq], batch::MODERATE, |m, d, [q], o| {
            write_matrix(algo::mass_matrix(m, d, q), o);
            Ok(())
        })
    }

    /// crba(q) -> (nq, nq) or (n, nq, nq): the same as `mass_matrix`.
    fn crba<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.mass_matrix(py, q)
    }

    /// inverse_mass_matrix(q) -> (nq, nq) or (n, nq, nq)
    ///
    /// `H(q)^-1`, by a Cholesky factorisation of the mass matrix.
    fn inverse_mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let q = self.joint_input(q, "q")?;
        let nq = self.model().nq;
        self.map(py, [(&q, "q")], &[nq, nq], batch::MODERATE, |m, d, [q], o| {
            write_matrix(algo::inverse_mass_matrix(m, d, q), o);
            Ok(())
        })
    }

    /// coriolis_matrix(q, qd) -> (nq, nq) or (n, nq, nq)
    ///
    /// The Coriolis matrix `C(q, qd)` of the Christoffel symbols: `C qd` is the velocity term of the
    /// equations of motion and `dH/dt - 2C` is skew-symmetric.
    fn coriolis_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (q, qd) = (self.joint_input(q, "q")?, self.joint_input(qd, "qd")?);
        let nq = self.model().nq;
        self.map(py, [(&q, "q"), (&qd, "qd")], &[nq, nq], batch::MODERATE, |m, d, [q, qd], o| {
            write_matrix(algo::coriolis_matrix(m, d, q, qd), o);
            Ok(())
        })
    }

    /// gravity_torques(q) -> (nq,) or (n, nq)
    ///
    /// `g(q)`, the torques that hold the robot still against `robot.gravity` (`= dV/dq`).
    fn gravity_torques<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let q = self.joint_input(q, "q")?;
        let nq = self.model().nq;
        self.map(py, [(&q, "q")], &[nq], batch::MODERATE, |m, d, [q], o| {
            o.copy_from_slice(algo::gravity_torques(m, d, q).as_slice());
            Ok(())
        })
    }

    /// nonlinear_effects(q, qd) -> (nq,) or (n, nq)
    ///
    /// `C(q, qd) qd + g(q)`: the inverse dynamics at zero acceleration.
    fn nonlinear_effects<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (q, qd) = (self.joint_input(q, "q")?, self.joint_input(qd, "qd")?);
        let nq = self.model().nq;
        self.map(py, [(&q, "q"), (&qd, "qd")], &[nq], batch::MODERATE, |m, d, [q, qd], o| {
            o.copy_from_slice(algo::nonlinear_effects(m, d, q, qd).as_slice());
            Ok(())
        })
    }

    /// kinetic_energy(q, qd) -> float or (n,)
    ///
    /// `T = qd^T H(q) qd / 2` (J), armature included.
    fn kinetic_energy<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (q, qd) = (self.joint_input(q, "q")?, self.joint_input(qd, "qd")?);
        self.map_scalar(py, [(&q, "q"), (&qd, "qd")], |m, d, [q, qd]| Ok(algo::kinetic_energy(m, d, q, qd)))
    }

    /// potential_energy(q) -> float or (n,)
    ///
    /// `V = -sum_i m_i g . c_i` (J): the potential energy of `robot.gravity`, zero at the world origin.
    fn potential_energy<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let q = self.joint_input(q, "q")?;
        self.map_scalar(py, [(&q, "q")], |m, d, [q]| Ok(algo::potential_energy(m, d, q)))
    }

    /// center_of_mass(q) -> (3,) or (n, 3)
    ///
    /// The centre of mass of the moving bodies in the world frame (m). See `total_mass`.
    fn center_of_mass<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let q = self.joint_input(q, "q")?;
        self.map(py, [(&q, "q")], &[3], batch::CHEAP, |m, d, [q], o| {
            o.copy_from_slice(algo::center_of_mass(m, d, q).0.as_slice());
            Ok(())
        })
    }

    /// center_of_mass_jacobian(q) -> (3, nq) or (n, 3, nq)
    ///
    /// `J_com = dc/dq` in world axes: the centre of mass moves with `J_com qd`.
    fn center_of_mass_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let q = self.joint_input(q, "q")?;
        let nq = self.model().nq;
        self.map(py, [(&q, "q")], &[3, nq], batch::CHEAP, |m, d, [q], o| {
            algo::center_of_mass_jacobian(m, d, q);
            write_matrix(&d.com_jacobian, o);
            Ok(())
        })
    }

    /// The total mass of the moving bodies (kg).
    #[getter]
    fn total_mass(&self) -> Real {
        self.model().total_mass()
    }

    /// task_space_inertia(q, frame=None, rows="full", reference="world", damping=0.0) -> (m, m) or (n, m, m)
    ///
    /// The operational-space inertia `Lambda = (J_s H^-1 J_s^T)^-1` of `frame` (default: the end
    /// effector), with `J_s` the rows `rows` of its Jacobian in `reference` ('world', 'local',
    /// 'spatial'). `rows`: 'full' (6), 'position' (3 linear rows), 'orientation' (3 angular rows) or a
    /// sequence of row indices of `[vx, vy, vz, wx, wy, wz]`. With `damping > 0` the inverse is damped
    /// (`sigma / (sigma^2 + damping^2)` on the eigenvalues `sigma` of `J_s H^-1 J_s^T`), which stays finite
    /// at a singularity.
    #[pyo3(signature = (q, frame=None, rows=None, reference="world", damping=0.0))]
    fn task_space_inertia<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        rows: Option<&Bound<'py, PyAny>>,
        reference: &str,
        damping: Real,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let f = self.frame_arg(frame)?;
        let sel = match rows {
            None => TaskSelection::FULL,
            Some(r) => rows_arg(r)?,
        };
        let (r, damping) = (reference_arg(reference)?, damping_arg(damping)?);
        let q = self.joint_input(q, "q")?;
        let m = sel.len();
        self.map(py, [(&q, "q")], &[m, m], batch::MODERATE, |model, d, [q], o| {
            algo::task_space_inertia(model, d, q, f, r, sel, damping);
            write_matrix(&d.task_inertia.view((0, 0), (m, m)), o);
            Ok(())
        })
    }

    /// dynamically_consistent_inverse(q, frame=None, rows=None, reference="world", damping=0.0) -> (nq, m) or (n, nq, m)
    ///
    /// `J-bar = H^-1 J_s^T Lambda`, the dynamically consistent generalised inverse of the task Jacobian
    /// `J_s` (arguments as in `task_space_inertia`): `J_s J-bar = I` away from singularities.
    #[pyo3(signature = (q, frame=None, rows=None, reference="world", damping=0.0))]
    fn dynamically_consistent_inverse<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
        rows: Option<&Bound<'py, PyAny>>,
        reference: &str,
        damping: Real,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let f = self.frame_arg(frame)?;
        let sel = match rows {
            None => TaskSelection::FULL,
            Some(r) => rows_arg(r)?,
        };
        let (r, damping) = (reference_arg(reference)?, damping_arg(damping)?);
        let q = self.joint_input(q, "q")?;
        let (m, nq) = (sel.len(), self.model().nq);
        self.map(py, [(&q, "q")], &[nq, m], batch::MODERATE, |model, d, [q], o| {
            algo::task_space_inertia(model, d, q, f, r, sel, damping);
            write_matrix(&d.jacobian_bar.view((0, 0), (nq, m)), o);
            Ok(())
        })
    }

    /// The gravity acceleration `(3,)` in the world frame (m/s^2), default `[0, 0, -9.81]`. Settable.
    #[getter]
    fn get_gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f64>> {
        convert::vector_to_py(py, self.model().gravity.as_slice())
    }

    #[setter]
    fn set_gravity(slf: &Bound<'_, Self>, g: &Bound<'_, PyAny>) -> PyResult<()> {
        let g = convert::single(g, "gravity", &[3])?;
        let x = g.as_slice();
        let g = Vec3::new(x[0], x[1], x[2]);
        Robot::update_model(slf, |m| {
            m.gravity = g;
            Ok(())
        })
    }
}
