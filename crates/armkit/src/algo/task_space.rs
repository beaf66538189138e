//! Operational-space (task-space) dynamics: the task inertia `Lambda = (J H^-1 J^T)^-1` of a frame,
//! for the full 6-D task or a selection of its rows, and the dynamically consistent generalised inverse
//! `J-bar = H^-1 J^T Lambda` (Khatib, "A unified approach for motion and force control of robot
//! manipulators: the operational space formulation", IEEE J. Robot. Autom. 3(1), 1987).

use crate::algo::crba::{back_substitute, cholesky_in_place, forward_substitute, mass_matrix_after_placements};
use crate::algo::jacobian::{frame_jacobian_after_fk, Reference};
use crate::algo::kinematics::forward_kinematics;
use crate::data::Data;
use crate::math::{Mat6, Real};
use crate::model::Model;

/// Which rows of a frame's 6-row Jacobian `[linear x, y, z; angular x, y, z]` a task keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TaskSelection(pub [bool; 6]);

impl TaskSelection {
    /// The full 6-D task (position and orientation).
    pub const FULL: TaskSelection = TaskSelection([true; 6]);
    /// The position of the frame's origin only (the three linear rows).
    pub const POSITION: TaskSelection = TaskSelection([true, true, true, false, false, false]);
    /// The orientation only (the three angular rows).
    pub const ORIENTATION: TaskSelection = TaskSelection([false, false, false, true, true, true]);

    /// The number of selected rows `m`.
    pub fn len(&self) -> usize {
        self.0.iter().filter(|&&b| b).count()
    }

    /// True when no row is selected.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The selected row indices in increasing order in the first `m` entries, and `m`.
    fn rows(&self) -> ([usize; 6], usize) {
        let mut rows = [0; 6];
        let mut m = 0;
        for (r, &on) in self.0.iter().enumerate() {
            if on {
                rows[m] = r;
                m += 1;
            }
        }
        (rows, m)
    }
}

/// The task-space inertia of `frame` at `q` for the rows `selection` of its Jacobian in `reference`:
///
/// `Lambda = (J_s H^-1 J_s^T)^-1` (`m x m`, `m` = the number of selected rows), and the dynamically
/// consistent inverse `J-bar = H^-1 J_s^T Lambda` (`nq x m`), with `H` the mass matrix (armature
/// included) and `J_s` the selected rows of the frame Jacobian.
///
/// Near a singularity of `J_s` the inverse is damped: with `A = J_s H^-1 J_s^T = V diag(sigma) V^T`,
/// `Lambda = V diag(sigma / (sigma^2 + damping^2)) V^T` (`damping = 0` is the exact inverse, which is
/// non-finite at a singularity; `damping` has the units of `A`'s eigenvalues).
///
/// `q` has `nq` entries. Returns `m` and fills `data.task_inertia` (top-left `m x m` block, zero
/// elsewhere), `data.jacobian_bar` (first `m` columns, zero elsewhere), `data.jacobian` (the full
/// `6 x nq` Jacobian), `data.mass_matrix` and the placements. A singular `H` (a massless subtree without
/// armature) or an `A` with non-finite entries (overflow at an absurd `q`) fills both results with NaN.
pub fn task_space_inertia(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    frame: usize,
    reference: Reference,
    selection: TaskSelection,
    damping: Real,
) -> usize {
    let nq = model.nq;
    forward_kinematics(model, data, q);
    mass_matrix_after_placements(model, data);
    frame_jacobian_after_fk(model, data, frame, reference);
    let (rows, m) = selection.rows();
    data.task_inertia.fill(0.0);
    data.jacobian_bar.fill(0.0);
    // H = L L^T
    Data::ensure_square(&mut data.scratch_qq, nq);
    data.scratch_qq.copy_from(&data.mass_matrix);
    if !cholesky_in_place(&mut data.scratch_qq) {
        data.task_inertia.fill(Real::NAN);
        data.jacobian_bar.fill(Real::NAN);
        return m;
    }
    // Y = L^-1 J_s^T (nq x m), so that A = J_s H^-1 J_s^T = Y^T Y
    for c in 0..m {
        let col = &mut data.scratch_q6.as_mut_slice()[c * nq..(c + 1) * nq];
        for k in 0..nq {
            col[k] = data.jacobian[(rows[c], k)];
        }
        forward_substitute(&data.scratch_qq, col);
    }
    // A padded to 6x6 with the identity (its unselected block decouples and is discarded below)
    let mut a = Mat6::identity();
    for r in 0..m {
        for c in 0..=r {
            let v = data.scratch_q6.column(r).dot(&data.scratch_q6.column(c));
            a[(r, c)] = v;
            a[(c, r)] = v;
        }
    }
    // Lambda = V diag(sigma / (sigma^2 + damping^2)) V^T
    let Ok(eig) = crate::checked::symmetric_eigen("J H^-1 J^T", a) else {
        // an overflowed A (a configuration far out of range) is reported like a singular H
        data.task_inertia.fill(Real::NAN);
        data.jacobian_bar.fill(Real::NAN);
        return m;
    };
    let d2 = damping * damping;
    let mut lambda = Mat6::zeros();
    for e in 0..6 {
        let s = eig.eigenvalues[e].max(0.0);
        let f = if s * s + d2 > 0.0 { s / (s * s + d2) } else { Real::INFINITY };
        let v = eig.eigenvectors.column(e);
        lambda += v * v.transpose() * f;
    }
    for r in 0..m {
        for c in 0..m {
            data.task_inertia[(r, c)] = lambda[(r, c)];
        }
    }
    // J-bar = H^-1 J_s^T Lambda = L^-T (Y Lambda)
    for c in 0..m {
        for k in 0..nq {
            let mut s = 0.0;
            for r in 0..m {
                s += data.scratch_q6[(k, r)] * data.task_inertia[(r, c)];
            }
            data.jacobian_bar[(k, c)] = s;
        }
        let col = &mut data.jacobian_bar.as_mut_slice()[c * nq..(c + 1) * nq];
        back_substitute(&data.scratch_qq, col);
    }
    m
}
