//! `Robot` methods for control design: the linearised dynamics `robot.state_space(q, qd, tau)` and a
//! copy with a scaled link inertia (`robot.with_scaled_link(link, factor)`, the model error of the
//! "hats" of the course notes).

use numpy::PyArrayDyn;
use pyo3::prelude::*;

use armkit::math::Real;

use crate::control::matrix_to_py;
use crate::errors::{catch_panic, value_err, IntoPyResult};
use crate::robot::Robot;

/// The pair `(A, B)` of `state_space`.
type StateSpace<'py> = (Bound<'py, PyArrayDyn<f64>>, Bound<'py, PyArrayDyn<f64>>);

#[pymethods]
impl Robot {
    /// The linearised dynamics `(A, B)` of `x_dot = f(x) + g(x) u`, `x = [q; qd]`, at `(q, qd, tau)`:
    /// `A = [[0, I], [d qdd/dq, d qdd/dqd]]` `(2nq, 2nq)` and `B = [[0], [H(q)^-1]]` `(2nq, nq)`, with
    /// `qdd = forward_dynamics(q, qd, tau)` (no joint damping or friction). The derivatives of `qdd` are
    /// central differences of step 1e-6 (truncation ~1e-12, round-off ~1e-10 relative); `B` is exact.
    /// `qd` defaults to zeros and `tau` to `gravity_torques(q)` (an equilibrium). All `(nq,)`; raises
    /// `ShapeError` for wrong shapes or non-finite values.
    #[pyo3(signature = (q, qd=None, tau=None))]
    fn state_space<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: Option<&Bound<'py, PyAny>>,
        tau: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<StateSpace<'py>> {
        let model = self.model_arc();
        let nq = model.nq;
        let q = self.joint_vector(q, "q")?;
        let qd = match qd.filter(|v| !v.is_none()) {
            Some(v) => self.joint_vector(v, "qd")?,
            None => vec![0.0; nq],
        };
        let tau = match tau.filter(|v| !v.is_none()) {
            Some(v) => self.joint_vector(v, "tau")?,
            None => self.with_data(|d| armkit::algo::gravity_torques(&model, d, &q).as_slice().to_vec()),
        };
        let (a, b) = py.detach(|| catch_panic(|| armkit::control::state_space(&model, &q, &qd, &tau).py()))?;
        Ok((matrix_to_py(py, &a), matrix_to_py(py, &b)))
    }

    /// A copy of the robot whose link `link` (a link or frame name on it) has its whole inertia (mass,
    /// first moment, rotational inertia) scaled by `factor` (> 0): the same centre of mass, `factor`
    /// times the mass. The inertia is the body of the joint the frame is on, links fixed to it included
    /// (on the Panda, `panda_link7` carries the hand). `robot.with_scaled_link(last, 1.2)` is a 20 % heavier last link. Raises
    /// `UnknownNameError` for an unknown name, `ArmkitError` for a bad factor or a massless link.
    fn with_scaled_link(&self, link: &str, factor: Real) -> PyResult<Robot> {
        if !(factor.is_finite() && factor > 0.0) {
            return Err(value_err("factor must be finite and > 0"));
        }
        let mut model = self.model().clone();
        let frame = model.frame_index(link).py()?;
        let joint = model.frames[frame].joint;
        let inertia = &mut model.inertias[joint];
        if joint == 0 || inertia.mass <= 0.0 {
            return Err(value_err(format!("link '{link}' carries no mass on a moving joint")));
        }
        inertia.mass *= factor;
        inertia.h *= factor;
        inertia.i_o *= factor;
        Ok(Robot::new(model))
    }
}
