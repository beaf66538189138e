//! Singularity analysis of a frame Jacobian: singular values, Yoshikawa manipulability, condition number,
//! the lost task directions and the null-space joint motions, and the velocity and force manipulability
//! ellipsoids.
//!
//! The `*_of` functions take any `m x n` Jacobian; the others build the `6 x nq` frame Jacobian of
//! [`crate::algo::frame_jacobian`] first (rows `[linear; angular]`, so metres and radians mix in the
//! singular values: select rows with [`task_jacobian`] for a pure position or orientation analysis).
//! These functions use the guarded SVD and symmetric eigensolver of [`crate::checked`] (non-finite or
//! overflowing Jacobians are errors, the iterations are bounded) and allocate their results.
//!
//! Errors (every function): [`crate::Error::NonFinite`] when the Jacobian has a non-finite entry (a
//! configuration so far out that the kinematics overflow), [`crate::Error::Invalid`] when the decomposition
//! does not converge within its bound or overflows.

use crate::algo::{frame_jacobian, Reference};
use crate::checked;
use crate::data::Data;
use crate::error::Result;
use crate::math::{DMat, DVec, Real};
use crate::model::Model;

/// The rows `rows` (indices into `[vx, vy, vz, wx, wy, wz]`) of the frame Jacobian of `frame` at `q`
/// in `reference`: an `rows.len() x nq` matrix (`rows = None`: all 6).
pub fn task_jacobian(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    frame: usize,
    reference: Reference,
    rows: Option<&[usize]>,
) -> DMat {
    frame_jacobian(model, data, q, frame, reference);
    match rows {
        None => DMat::from_fn(6, model.nq, |i, k| data.jacobian[(i, k)]),
        Some(r) => DMat::from_fn(r.len(), model.nq, |i, k| data.jacobian[(r[i], k)]),
    }
}

/// The singular values of `j` (`m x n`), `min(m, n)` of them, in decreasing order.
pub fn singular_values_of(j: &DMat) -> Result<DVec> {
    let mut s = checked::svd("Jacobian", j.clone(), false, false)?.singular_values;
    s.as_mut_slice().sort_by(|a, b| b.total_cmp(a));
    Ok(s)
}

/// Yoshikawa's manipulability `w = sqrt(det(J J^T))` (the product of the `m` singular values when
/// `n >= m`, else 0 because `J J^T` is rank deficient).
pub fn manipulability_of(j: &DMat) -> Result<Real> {
    if j.ncols() < j.nrows() {
        checked::finite_matrix("Jacobian", j)?;
        return Ok(0.0);
    }
    Ok(singular_values_of(j)?.iter().product())
}

/// The condition number `sigma_max / sigma_min` (infinite when `sigma_min = 0`: at an exact
/// singularity infinity is the right answer, not an error; an empty Jacobian has condition number 1).
pub fn condition_number_of(j: &DMat) -> Result<Real> {
    let s = singular_values_of(j)?;
    let (Some(&max), Some(&min)) = (s.as_slice().first(), s.as_slice().last()) else { return Ok(1.0) };
    Ok(if min == 0.0 { Real::INFINITY } else { max / min })
}

/// The singular directions of a Jacobian `J` (`m x n`) at a tolerance `tol` on the singular values.
#[derive(Clone, Debug, PartialEq)]
pub struct SingularDirections {
    /// Lost task directions, `m x k`, orthonormal columns: the unit `u` with `|J^T u| <= tol` (task
    /// velocities the arm cannot produce, and wrenches it resists with no joint torque).
    pub task: DMat,
    /// Null-space joint motions, `n x l`, orthonormal columns: the unit `v` with `|J v| <= tol` (joint
    /// velocities that do not move the frame).
    pub joint: DMat,
}

/// The columns of the orthonormal `basis` (`d x k`) whose singular value `s` is `<= tol`, completed by an
/// orthonormal basis of the complement of `span(basis)` (eigenvectors of `I - B B^T` with eigenvalue 1).
fn small_directions(basis: &DMat, s: &DVec, tol: Real) -> Result<DMat> {
    let d = basis.nrows();
    let mut cols: Vec<DVec> =
        (0..basis.ncols()).filter(|&i| s[i] <= tol).map(|i| basis.column(i).into_owned()).collect();
    if basis.ncols() < d {
        let eig = checked::symmetric_eigen("projector", DMat::identity(d, d) - basis * basis.transpose())?;
        cols.extend((0..d).filter(|&i| eig.eigenvalues[i] > 0.5).map(|i| eig.eigenvectors.column(i).into_owned()));
    }
    Ok(DMat::from_fn(d, cols.len(), |r, c| cols[c][r]))
}

/// Lost task directions (left singular vectors of `J` with `sigma <= tol`, and the complement of the
/// range when `m > n`) and null-space joint motions (right singular vectors with `sigma <= tol`, and the
/// complement of the row space when `n > m`). Computed from the thin SVD, so accurate to `tol ~ 1e-12 |J|`.
pub fn singular_directions_of(j: &DMat, tol: Real) -> Result<SingularDirections> {
    let svd = checked::svd("Jacobian", j.clone(), true, true)?;
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else { unreachable!("checked::svd computes U and V^T when asked") };
    let v = v_t.transpose();
    let s = svd.singular_values;
    Ok(SingularDirections { task: small_directions(&u, &s, tol)?, joint: small_directions(&v, &s, tol)? })
}

/// An orthonormal basis of the null space of `J` (`n x (n - rank)`, rank at tolerance `tol` on the
/// singular values): `J N = 0`.
pub fn null_space_of(j: &DMat, tol: Real) -> Result<DMat> {
    Ok(singular_directions_of(j, tol)?.joint)
}

/// True when `J` has a singular value below `tol` among its `min(m, n)`, i.e. `rank J < min(m, n)`.
pub fn is_singular_of(j: &DMat, tol: Real) -> Result<bool> {
    Ok(singular_values_of(j)?.iter().any(|&s| s < tol))
}

/// A manipulability ellipsoid in task space: principal axes (unit columns, `m x m`) and semi-axis lengths.
#[derive(Clone, Debug, PartialEq)]
pub struct Ellipsoid {
    /// The principal axes, one unit column each (`m x m`, the left singular vectors of `J`).
    pub axes: DMat,
    /// The semi-axis length along each axis (`m`); `0` or `inf` along lost directions.
    pub lengths: DVec,
}

/// The left singular vectors of `j` (`m x m`, completed by the left null space) and the matching
/// singular values (`m`, zero for the completion).
fn left_singular(j: &DMat) -> Result<(DMat, DVec)> {
    let m = j.nrows();
    checked::finite_matrix("Jacobian", j)?;
    let eig = checked::symmetric_eigen("J J^T", j * j.transpose())?;
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let axes = DMat::from_fn(m, m, |r, c| eig.eigenvectors[(r, order[c])]);
    let sig = DVec::from_fn(m, |i, _| eig.eigenvalues[order[i]].max(0.0).sqrt());
    Ok((axes, sig))
}

/// The velocity manipulability ellipsoid `{J qd : |qd| <= 1}`: axes `u_i`, lengths `sigma_i`.
pub fn velocity_ellipsoid_of(j: &DMat) -> Result<Ellipsoid> {
    let (axes, lengths) = left_singular(j)?;
    Ok(Ellipsoid { axes, lengths })
}

/// The force manipulability ellipsoid `{F : |J^T F| <= 1}`: axes `u_i`, lengths `1 / sigma_i` (infinite
/// along a lost direction: that wrench needs no torque).
pub fn force_ellipsoid_of(j: &DMat) -> Result<Ellipsoid> {
    let (axes, s) = left_singular(j)?;
    Ok(Ellipsoid { axes, lengths: s.map(|x| if x > 0.0 { 1.0 / x } else { Real::INFINITY }) })
}

/// [`singular_values_of`] the frame Jacobian of `frame` at `q` in `reference`.
pub fn singular_values(model: &Model, data: &mut Data, q: &[Real], frame: usize, reference: Reference) -> Result<DVec> {
    singular_values_of(&task_jacobian(model, data, q, frame, reference, None))
}

/// [`manipulability_of`] the frame Jacobian (`sqrt(det(J J^T))`, independent of the reference).
pub fn manipulability(model: &Model, data: &mut Data, q: &[Real], frame: usize) -> Result<Real> {
    manipulability_of(&task_jacobian(model, data, q, frame, Reference::World, None))
}

/// [`condition_number_of`] the frame Jacobian in `reference`.
pub fn condition_number(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    frame: usize,
    reference: Reference,
) -> Result<Real> {
    condition_number_of(&task_jacobian(model, data, q, frame, reference, None))
}

/// [`singular_directions_of`] the frame Jacobian in `reference` (task directions are 6-vectors
/// `[linear; angular]` in that reference).
pub fn singular_directions(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    frame: usize,
    reference: Reference,
    tol: Real,
) -> Result<SingularDirections> {
    singular_directions_of(&task_jacobian(model, data, q, frame, reference, None), tol)
}

/// [`is_singular_of`] the frame Jacobian (the rank does not depend on the reference).
pub fn is_singular(model: &Model, data: &mut Data, q: &[Real], frame: usize, tol: Real) -> Result<bool> {
    is_singular_of(&task_jacobian(model, data, q, frame, Reference::World, None), tol)
}

/// [`null_space_of`] the frame Jacobian (the null space does not depend on the reference).
pub fn null_space(model: &Model, data: &mut Data, q: &[Real], frame: usize, tol: Real) -> Result<DMat> {
    null_space_of(&task_jacobian(model, data, q, frame, Reference::World, None), tol)
}
