//! `armkit.spatial`: the core's rotation and rigid-motion functions, over numpy arrays.
//!
//! Each function maps items of a fixed shape to items of a fixed shape (e.g. `(3,)` -> `(3, 3)`) and, like
//! every armkit function, accepts a leading batch axis. These are tens of nanoseconds per item, so they
//! run inline with the GIL held. Rotation matrices and 4x4 transforms are checked (orthonormal, det 1,
//! bottom row `[0 0 0 1]`, to 1e-6) and rejected with `armkit.ArmkitError` otherwise.

use numpy::PyArrayDyn;
use pyo3::prelude::*;

use armkit::math::{Mat3, Vec3, Vec6};
use armkit::spatial::rotation as rot;
use armkit::spatial::{Force, Motion, Se3};

use crate::convert::{self, Batch};
use crate::errors::{catch_panic, to_py, to_py_at};

type Out<'py> = PyResult<Bound<'py, PyArrayDyn<f64>>>;

/// Maps `f` over the items of `x` (item shape `item_in`) into a new array of item shape `item_out`.
fn map1<'py>(
    py: Python<'py>,
    x: &Bound<'py, PyAny>,
    what: &str,
    item_in: &[usize],
    item_out: &[usize],
    f: impl Fn(&[f64], &mut [f64]) -> armkit::Result<()>,
) -> Out<'py> {
    let b = convert::batch(x, what, item_in)?;
    map_batches(py, &[(&b, what)], item_out, |i, o| f(b.item(i), o))
}

/// Maps `f` over two inputs (broadcasting an unbatched one).
fn map2<'py>(
    py: Python<'py>,
    (x, wx, sx): (&Bound<'py, PyAny>, &str, &[usize]),
    (y, wy, sy): (&Bound<'py, PyAny>, &str, &[usize]),
    item_out: &[usize],
    f: impl Fn(&[f64], &[f64], &mut [f64]) -> armkit::Result<()>,
) -> Out<'py> {
    let a = convert::batch(x, wx, sx)?;
    let b = convert::batch(y, wy, sy)?;
    let pick = |z: &Batch<'_>, i: usize| if z.batched { i } else { 0 };
    map_batches(py, &[(&a, wx), (&b, wy)], item_out, |i, o| f(a.item(pick(&a, i)), b.item(pick(&b, i)), o))
}

fn map_batches<'py>(
    py: Python<'py>,
    inputs: &[(&Batch<'py>, &str)],
    item_out: &[usize],
    f: impl Fn(usize, &mut [f64]) -> armkit::Result<()>,
) -> Out<'py> {
    let (n, batched) = convert::common_batch(inputs)?;
    let out = convert::output(py, batched.then_some(n), item_out);
    let stride: usize = item_out.iter().product();
    catch_panic(|| {
        // SAFETY: `out` is fresh and not yet visible to Python.
        let buf = unsafe { convert::output_slice(&out) };
        for (i, o) in buf.chunks_exact_mut(stride.max(1)).enumerate().take(n) {
            f(i, o).map_err(|e| if batched { to_py_at(e, i) } else { to_py(e) })?;
        }
        Ok(())
    })?;
    Ok(out)
}

fn vec3(x: &[f64]) -> Vec3 {
    Vec3::new(x[0], x[1], x[2])
}

fn vec6(x: &[f64]) -> Vec6 {
    Vec6::from_column_slice(&x[..6])
}

fn write_mat3(m: &Mat3, out: &mut [f64]) {
    for r in 0..3 {
        for c in 0..3 {
            out[3 * r + c] = m[(r, c)];
        }
    }
}

fn write_vec(v: &[f64], out: &mut [f64]) {
    out[..v.len()].copy_from_slice(v);
}

/// A row-major 3x3 input checked to be a rotation (orthonormal, det 1, to 1e-6).
fn read_rotation(x: &[f64]) -> armkit::Result<Mat3> {
    let m = Mat3::from_row_slice(&x[..9]);
    if !rot::is_rotation(&m, 1e-6) {
        let ortho = (m.transpose() * m - Mat3::identity()).abs().max();
        let det = m.determinant();
        return Err(armkit::Error::invalid(
            "rotation matrix",
            format!("not a rotation (|R^T R - I| = {ortho:.2e}, det = {det:.6})"),
        ));
    }
    Ok(m)
}

fn unit_axis(x: &[f64]) -> armkit::Result<Vec3> {
    let a = vec3(x);
    let n = a.norm();
    if n < 1e-12 {
        return Err(armkit::Error::invalid("axis", "has zero length"));
    }
    Ok(a / n)
}

/// rpy_to_matrix(rpy) -> (3, 3): `R = Rz(yaw) Ry(pitch) Rx(roll)` for `rpy = (roll, pitch, yaw)` (URDF).
#[pyfunction]
fn rpy_to_matrix<'py>(py: Python<'py>, rpy: &Bound<'py, PyAny>) -> Out<'py> {
    map1(py, rpy, "rpy", &[3], &[3, 3], |x, o| {
        write_mat3(&rot::rpy_to_matrix(x[0], x[1], x[2]), o);
        Ok(())
    })
}

/// matrix_to_rpy(r) -> (3,): `(roll, pitch, yaw)`, pitch in [-pi/2, pi/2]; roll = 0 at gimbal lock.
/// `r`: a rotation matrix `(3, 3)` or a batch `(..., 3, 3)`.
#[pyfunction]
fn matrix_to_rpy<'py>(py: Python<'py>, r: &Bound<'py, PyAny>) -> Out<'py> {
    map1(py, r, "R", &[3, 3], &[3], |x, o| {
        let (a, b, c) = rot::matrix_to_rpy(&read_rotation(x)?);
        write_vec(&[a, b, c], o);
        Ok(())
    })
}

/// zyz_to_matrix(zyz) -> (3, 3): `R = Rz(a) Ry(b) Rz(c)` for `zyz = (a, b, c)`.
#[pyfunction]
fn zyz_to_matrix<'py>(py: Python<'py>, zyz: &Bound<'py, PyAny>) -> Out<'py> {
    map1(py, zyz, "zyz", &[3], &[3, 3], |x, o| {
        write_mat3(&rot::zyz_to_matrix(x[0], x[1], x[2]), o);
        Ok(())
    })
}

/// matrix_to_zyz(r) -> (3,): `(a, b, c)` with `b` in [0, pi]; c = 0 when b is 0 or pi.
/// `r`: a rotation matrix `(3, 3)` or a batch `(..., 3, 3)`.
#[pyfunction]
fn matrix_to_zyz<'py>(py: Python<'py>, r: &Bound<'py, PyAny>) -> Out<'py> {
    map1(py, r, "R", &[3, 3], &[3], |x, o| {
        let (a, b, c) = rot::matrix_to_zyz(&read_rotation(x)?);
        write_vec(&[a, b, c], o);
        Ok(())
    })
}

/// axis_angle_to_matrix(axis, angle) -> (3, 3): Rodrigues' rotation by `angle` (rad) about `axis`
/// (normalised here; a zero axis is an error). `angle` is a scalar or `(n,)`.
#[pyfunction]
fn axis_angle_to_matrix<'py>(py: Python<'py>, axis: &Bound<'py, PyAny>, angle: &Bound<'py, PyAny>) -> Out<'py> {
    map2(py, (axis, "axis", &[3]), (angle, "angle", &[]), &[3, 3], |a, t, o| {
        write_mat3(&rot::axis_angle_to_matrix(&unit_axis(a)?, t[0]), o);
        Ok(())
    })
}

fn quat(x: &[f64]) -> [f64; 4] {
    [x[0], x[1], x[2], x[3]]
}

/// rotvec_to_matrix(w) -> (3, 3): the rotation by `|w|` about `w / |w|` (the same as `exp_so3`).
#[pyfunction]
fn rotvec_to_matrix<'py>(py: Python<'py>, w: &Bound<'py, PyAny>) -> Out<'py> {
    map1(py, w, "w", &[3], &[3, 3], |x, o| {
        write_mat3(&rot::rotvec_to_matrix(&vec3(x)), o);
        Ok(())
    })
}

/// matrix_to_rotvec(r) -> (3,): the rotation vector, `|w|` in [0, pi] (the same as `log_so3`).
/// `r`: a rotation matrix `(3, 3)` or a batch `(..., 3, 3)`.
#[pyfunction]
fn matrix_to_rotvec<'py>(py: Python<'py>, r: &Bound<'py, PyAny>) -> Out<'py> {
    map1(py, r, "R", &[3, 3], &[3], |x, o| {
        write_vec(rot::matrix_to_rotvec(&read_rotation(x)?).as_slice(), o);
        Ok(())
    })
}

/// `[axis; angle]` of `R` (the Python wrapper splits it): angle in [0, pi], axis +x at angle 0.
#[pyfunction]
fn _matrix_to_axis_angle<'py>(py: Python<'py>, r: &Bound<'py, PyAny>) -> Out<'py> {
    map1(py, r, "R", &[3, 3], &[4], |x, o| {
        let (a, t) = rot::matrix_to_axis_angle(&read_rotation(x)?);
        write_vec(&[a.x, a.y, a.z, t], o);
        Ok(())
    })
}

/// `[axis; angle]` of a quaternion `[w, x, y, z]` (the Python wrapper splits it).
#[pyfunction]
fn _quat_to_axis_angle<'py>(py: Python<'py>, q: &Bound<'py, PyAny>) -> Out<'py> {
    map1(py, q, "quat", &[4], &[4], |x, o| {
        let (a, t) = rot::quat_to_axis_angle(quat(x))?;
        write_vec(&[a.x, a.y, a.z, t], o);
        Ok(())
    })
}

/// quat_to_matrix(quat) -> (3, 3): the rotation of a quaternion `[w, x, y, z]` (normalised first; the zero
/// quaternion is an error). `q` and `-q` give the same matrix.
#[pyfunction]
fn quat_to_matrix<'py>(py: Python<'py>, q: &Bound<'py, PyAny>) -> Out<'py> {
    map1(py, q, "quat", &[4], &[3, 3], |x, o| {
        write_mat3(&rot::quat_to_matrix(quat(x))?, o);
        Ok(())
    })
}

/// matrix_to_quat(r) -> (4,): the unit quaternion `[w, x, y, z]` of `R`, canonical sign (`w >= 0`).
/// `r`: a rotation matrix `(3, 3)` or a batch `(..., 3, 3)`.
#[pyfunction]
fn matrix_to_quat<'py>(py: Python<'py>, r: &Bound<'py, PyAny>) -> Out<'py> {
    map1(py, r, "R", &[3, 3], &[4], |x, o| {
        write_vec(&rot::quat_canonical(rot::matrix_to_quat(&read_rotation(x)?)), o);
        Ok(())
    })
}

/// quat_multiply(a, b) -> (4,): the Hamilton product `a * b` (`[w, x, y, z]`), the rotation `R(a) R(b)`.
#[pyfunction]
fn quat_multiply<'py>(py: Python<'py>, a: &Bound<'py, PyAny>, b: &Bound<'py, PyAny>) -> Out<'py> {
    map2(py, (a, "a", &[4]), (b, "b", &[4]), &[4], |x, y, o| {
        write_vec(&rot::quat_mul(quat(x), quat(y)), o);
        Ok(())
    })
}

/// quat_conjugate(q) -> (4,): `[w, -x, -y, -z]`, the inverse rotation of a unit quaternion.
/// `q`: a quaternion `[w, x, y, z]` `(4,)` or a batch `(..., 4)`.
#[pyfunction]
fn quat_conjugate<'py>(py: Python<'py>, q: &Bound<'py, PyAny>) -> Out<'py> {
    map1(py, q, "quat", &[4], &[4], |x, o| {
        write_vec(&rot::quat_conj(quat(x)), o);
        Ok(())
    })
}

/// quat_normalize(quat) -> (4,): `q / |q|` (robust to tiny and huge scales; the zero quaternion is an error).
#[pyfunction]
fn quat_normalize<'py>(py: Python<'py>, q: &Bound<'py, PyAny>) -> Out<'py> {
    map1(py, q, "quat", &[4], &[4], |x, o| {
        write_vec(&rot::quat_normalize(quat(x))?, o);
        Ok(())
    })
}

/// axis_angle_to_quat(axis, angle) -> (4,): `[cos(t/2), sin(t/2) a]` (axis normalised here).
#[pyfunction]
fn axis_angle_to_quat<'py>(py: Python<'py>, axis: &Bound<'py, PyAny>, angle: &Bound<'py, PyAny>) -> Out<'py> {
    map2(py, (axis, "axis", &[3]), (angle, "angle", &[]), &[4], |a, t, o| {
        write_vec(&rot::axis_angle_to_quat(&unit_axis(a)?, t[0]), o);
        Ok(())
    })
}

/// rotvec_to_quat(w) -> (4,): the unit quaternion of the rotation vector `w`.
#[pyfunction]
fn rotvec_to_quat<'py>(py: Python<'py>, w: &Bound<'py, PyAny>) -> Out<'py> {
    map1(py, w, "w", &[3], &[4], |x, o| {
        write_vec(&rot::rotvec_to_quat(&vec3(x)), o);
        Ok(())
    })
}

/// quat_to_rotvec(q) -> (3,): the rotation vector (`|w|` in [0, pi]) of a quaternion.
/// `q`: a unit quaternion `[w, x, y, z]` `(4,)` or a batch `(..., 4)`.
#[pyfunction]
fn quat_to_rotvec<'py>(py: Python<'py>, q: &Bound<'py, PyAny>) -> Out<'py> {
    map1(py, q, "quat", &[4], &[3], |x, o| {
        write_vec(rot::quat_to_rotvec(quat(x))?.as_slice(), o);
        Ok(())
    })
}

/// interpolate_rotation(ra, rb, t) -> (3, 3): the geodesic `Ra exp(t log(Ra^T Rb))` (slerp), `t` in [0, 1].
/// `ra`, `rb`: the end rotations, each a rotation matrix `(3, 3)` or a batch `(..., 3, 3)`; `t`: the fraction of the way from `ra` to `rb`.
#[pyfunction]
fn interpolate_rotation<'py>(py: Python<'py>, ra: &Bound<'py, PyAny>, rb: &Bound<'py, PyAny>, t: f64) -> Out<'py> {
    if !t.is_finite() {
        return Err(crate::errors::shape_err("t: must be finite"));
    }
    map2(py, (ra, "Ra", &[3, 3]), (rb, "Rb", &[3, 3]), &[3, 3], |a, b, o| {
        write_mat3(&rot::interpolate_rotation(&read_rotation(a)?, &read_rotation(b)?, t), o);
        Ok(())
    })
}

/// nearest_rotation(m) -> (3, 3): the rotation closest to a 3x3 matrix in the Frobenius norm.
/// `m`: any 3x3 matrix `(3, 3)` or a batch `(..., 3, 3)` (the polar factor of its SVD).
#[pyfunction]
fn nearest_rotation<'py>(py: Python<'py>, m: &Bound<'py, PyAny>) -> Out<'py> {
    map1(py, m, "M", &[3, 3], &[3, 3], |x, o| {
        write_mat3(&rot::nearest_rotation(&Mat3::from_row_slice(&x[..9]))?, o);
        Ok(())
    })
}

/// exp_so3(w) -> (3, 3): the rotation by `|w|` about `w / |w|` (a rotation vector).
#[pyfunction]
fn exp_so3<'py>(py: Python<'py>, w: &Bound<'py, PyAny>) -> Out<'py> {
    map1(py, w, "w", &[3], &[3, 3], |x, o| {
        write_mat3(&rot::exp_so3(&vec3(x)), o);
        Ok(())
    })
}

/// log_so3(r) -> (3,): the rotation vector `w`, `|w|` in [0, pi], with `exp_so3(w) = R`.
/// `r`: a rotation matrix `(3, 3)` or a batch `(..., 3, 3)`.
#[pyfunction]
fn log_so3<'py>(py: Python<'py>, r: &Bound<'py, PyAny>) -> Out<'py> {
    map1(py, r, "R", &[3, 3], &[3], |x, o| {
        write_vec(rot::log_so3(&read_rotation(x)?).as_slice(), o);
        Ok(())
    })
}

/// left_jacobian_so3(w) -> (3, 3): `J(w) = I + (1 - cos t)/t^2 [w] + (t - sin t)/t^3 [w]^2`, `t = |w|`.
#[pyfunction]
fn left_jacobian_so3<'py>(py: Python<'py>, w: &Bound<'py, PyAny>) -> Out<'py> {
    map1(py, w, "w", &[3], &[3, 3], |x, o| {
        write_mat3(&rot::left_jacobian_so3(&vec3(x)), o);
        Ok(())
    })
}

/// left_jacobian_inv_so3(w) -> (3, 3): the inverse of `left_jacobian_so3(w)`.
#[pyfunction]
fn left_jacobian_inv_so3<'py>(py: Python<'py>, w: &Bound<'py, PyAny>) -> Out<'py> {
    map1(py, w, "w", &[3], &[3, 3], |x, o| {
        write_mat3(&rot::left_jacobian_inv_so3(&vec3(x)), o);
        Ok(())
    })
}

/// exp_se3(xi) -> (4, 4): the transform reached by following the constant body twist `xi = [v; w]` for
/// unit time: `[exp(w), J(w) v; 0 1]`.
#[pyfunction]
fn exp_se3<'py>(py: Python<'py>, xi: &Bound<'py, PyAny>) -> Out<'py> {
    map1(py, xi, "xi", &[6], &[4, 4], |x, o| {
        convert::write_se3(&Se3::exp(&vec6(x)), o);
        Ok(())
    })
}

/// log_se3(t) -> (6,): the twist `[v; w]` with `exp_se3(xi) = T`, `|w| <= pi`.
/// `t`: a homogeneous transform `(4, 4)` or a batch `(..., 4, 4)`.
#[pyfunction]
fn log_se3<'py>(py: Python<'py>, t: &Bound<'py, PyAny>) -> Out<'py> {
    map1(py, t, "T", &[4, 4], &[6], |x, o| {
        write_vec(convert::read_se3(x)?.log().as_slice(), o);
        Ok(())
    })
}

/// skew(v) -> (3, 3): the cross-product matrix, `skew(a) @ b == cross(a, b)`.
#[pyfunction]
fn skew<'py>(py: Python<'py>, v: &Bound<'py, PyAny>) -> Out<'py> {
    map1(py, v, "v", &[3], &[3, 3], |x, o| {
        write_mat3(&armkit::math::skew(&vec3(x)), o);
        Ok(())
    })
}

/// unskew(s) -> (3,): the vector of the skew-symmetric part `(S - S^T) / 2` of a 3x3 matrix.
/// `s`: a 3x3 matrix `(3, 3)` or a batch `(..., 3, 3)`.
#[pyfunction]
fn unskew<'py>(py: Python<'py>, s: &Bound<'py, PyAny>) -> Out<'py> {
    map1(py, s, "S", &[3, 3], &[3], |x, o| {
        write_vec(armkit::math::unskew(&Mat3::from_row_slice(&x[..9])).as_slice(), o);
        Ok(())
    })
}

/// adjoint(T) -> (6, 6): `Ad_T = [R, [t]x R; 0, R]`, mapping a twist `[v; w]` in frame b to frame a for
/// `T = a_from_b`. Wrenches map by `Ad_T^-T` (see `transform_wrench`).
#[pyfunction]
fn adjoint<'py>(py: Python<'py>, t: &Bound<'py, PyAny>) -> Out<'py> {
    map1(py, t, "T", &[4, 4], &[6, 6], |x, o| {
        let a = convert::read_se3(x)?.adjoint();
        for r in 0..6 {
            for c in 0..6 {
                o[6 * r + c] = a[(r, c)];
            }
        }
        Ok(())
    })
}

/// transform_twist(T, twist) -> (6,): a twist `[v; w]` in frame b re-expressed in frame a (`T = a_from_b`):
/// `w_a = R w_b`, `v_a = R v_b + t x w_a`.
#[pyfunction]
fn transform_twist<'py>(py: Python<'py>, t: &Bound<'py, PyAny>, twist: &Bound<'py, PyAny>) -> Out<'py> {
    map2(py, (t, "T", &[4, 4]), (twist, "twist", &[6]), &[6], |x, v, o| {
        let m = Motion::from_vec(&vec6(v));
        convert::write_motion(&convert::read_se3(x)?.act_motion(&m), o);
        Ok(())
    })
}

/// transform_wrench(T, wrench) -> (6,): a wrench `[f; n]` in frame b re-expressed in frame a
/// (`T = a_from_b`): `f_a = R f_b`, `n_a = R n_b + t x f_a`.
#[pyfunction]
fn transform_wrench<'py>(py: Python<'py>, t: &Bound<'py, PyAny>, wrench: &Bound<'py, PyAny>) -> Out<'py> {
    map2(py, (t, "T", &[4, 4]), (wrench, "wrench", &[6]), &[6], |x, w, o| {
        let f = convert::read_se3(x)?.act_force(&Force::from_vec(&vec6(w)));
        write_vec(f.to_vec().as_slice(), o);
        Ok(())
    })
}

/// inverse_transform(T) -> (4, 4): `T^-1 = [R^T, -R^T t; 0 1]`.
#[pyfunction]
fn inverse_transform<'py>(py: Python<'py>, t: &Bound<'py, PyAny>) -> Out<'py> {
    map1(py, t, "T", &[4, 4], &[4, 4], |x, o| {
        convert::write_se3(&convert::read_se3(x)?.inverse(), o);
        Ok(())
    })
}

/// Adds the spatial functions to the extension module (the Python module `armkit.spatial` re-exports them).
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(rpy_to_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(matrix_to_rpy, m)?)?;
    m.add_function(wrap_pyfunction!(zyz_to_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(matrix_to_zyz, m)?)?;
    m.add_function(wrap_pyfunction!(axis_angle_to_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(rotvec_to_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(matrix_to_rotvec, m)?)?;
    m.add_function(wrap_pyfunction!(_matrix_to_axis_angle, m)?)?;
    m.add_function(wrap_pyfunction!(_quat_to_axis_angle, m)?)?;
    m.add_function(wrap_pyfunction!(quat_to_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(matrix_to_quat, m)?)?;
    m.add_function(wrap_pyfunction!(quat_multiply, m)?)?;
    m.add_function(wrap_pyfunction!(quat_conjugate, m)?)?;
    m.add_function(wrap_pyfunction!(quat_normalize, m)?)?;
    m.add_function(wrap_pyfunction!(axis_angle_to_quat, m)?)?;
    m.add_function(wrap_pyfunction!(rotvec_to_quat, m)?)?;
    m.add_function(wrap_pyfunction!(quat_to_rotvec, m)?)?;
    m.add_function(wrap_pyfunction!(interpolate_rotation, m)?)?;
    m.add_function(wrap_pyfunction!(nearest_rotation, m)?)?;
    m.add_function(wrap_pyfunction!(exp_so3, m)?)?;
    m.add_function(wrap_pyfunction!(log_so3, m)?)?;
    m.add_function(wrap_pyfunction!(left_jacobian_so3, m)?)?;
    m.add_function(wrap_pyfunction!(left_jacobian_inv_so3, m)?)?;
    m.add_function(wrap_pyfunction!(exp_se3, m)?)?;
    m.add_function(wrap_pyfunction!(log_se3, m)?)?;
    m.add_function(wrap_pyfunction!(skew, m)?)?;
    m.add_function(wrap_pyfunction!(unskew, m)?)?;
    m.add_function(wrap_pyfunction!(adjoint, m)?)?;
    m.add_function(wrap_pyfunction!(transform_twist, m)?)?;
    m.add_function(wrap_pyfunction!(transform_wrench, m)?)?;
    m.add_function(wrap_pyfunction!(inverse_transform, m)?)?;
    Ok(())
}
