"""armkit.spatial's quaternion, rotation-vector, axis-angle, slerp and projection functions against an
independent implementation, scipy.spatial.transform.Rotation. scipy orders quaternions [x, y, z, w]
(scalar last); armkit orders them [w, x, y, z]: `to_scipy`/`from_scipy` convert. Seeded random inputs,
batched and single, including angles near 0 and near pi."""

import numpy as np
import pytest

from armkit import spatial
from conftest import require

Rotation = require("scipy.spatial.transform").Rotation


def to_scipy(q):
    """[w, x, y, z] -> [x, y, z, w]."""
    return np.roll(np.asarray(q), -1, axis=-1)


def from_scipy(q):
    """[x, y, z, w] -> [w, x, y, z]."""
    return np.roll(np.asarray(q), 1, axis=-1)


def canonical(q):
    """The sign of q with w >= 0 (q and -q are one rotation)."""
    q = np.asarray(q, dtype=float)
    return np.where(q[..., :1] < 0, -q, q)


@pytest.fixture(scope="module")
def rots():
    rng = np.random.default_rng(20261215)
    r = Rotation.random(200, random_state=rng)
    # and the hard cases: identity, tiny angles, angles near and at pi
    axes = rng.normal(size=(6, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = np.array([0.0, 1e-9, 1e-5, np.pi - 1e-7, np.pi - 1e-12, np.pi])
    extra = Rotation.from_rotvec(axes * angles[:, None])
    return Rotation.concatenate([r, extra])


def test_quaternion_and_matrix_against_scipy(rots):
    m = rots.as_matrix()
    q_scipy = from_scipy(rots.as_quat())  # [w, x, y, z]
    np.testing.assert_allclose(spatial.quat_to_matrix(q_scipy), m, atol=1e-14)
    q = spatial.matrix_to_quat(m)
    assert q.shape == (len(m), 4)
    assert np.all(q[:, 0] >= 0)
    np.testing.assert_allclose(canonical(q), canonical(q_scipy), atol=1e-12)
    # a scaled, unnormalised quaternion gives the same matrix
    np.testing.assert_allclose(spatial.quat_to_matrix(3.7 * q_scipy[0]), m[0], atol=1e-14)
    np.testing.assert_allclose(spatial.quat_normalize(3.7 * q_scipy), q_scipy, atol=1e-15)
    np.testing.assert_allclose(spatial.quat_normalize(1e-200 * q_scipy[0]), q_scipy[0], atol=1e-15)


def test_quaternion_algebra_against_scipy(rots):
    a, b = rots[:100], rots[100:200]
    qa, qb = from_scipy(a.as_quat()), from_scipy(b.as_quat())
    prod = spatial.quat_multiply(qa, qb)
    np.testing.assert_allclose(canonical(prod), canonical(from_scipy((a * b).as_quat())), atol=1e-14)
    conj = spatial.quat_conjugate(qa)
    np.testing.assert_array_equal(conj, qa * [1, -1, -1, -1])
    np.testing.assert_allclose(canonical(conj), canonical(from_scipy(a.inv().as_quat())), atol=1e-15)
    # conjugate = inverse: q q* = identity
    ident = spatial.quat_multiply(qa, spatial.quat_conjugate(qa))
    np.testing.assert_allclose(ident, np.tile([1.0, 0, 0, 0], (100, 1)), atol=1e-15)
    # single calls equal batched rows
    np.testing.assert_array_equal(spatial.quat_multiply(qa[3], qb[3]), prod[3])


def test_rotation_vectors_against_scipy(rots):
    w = rots.as_rotvec()  # |w| in [0, pi]
    m = rots.as_matrix()
    np.testing.assert_allclose(spatial.rotvec_to_matrix(w), m, atol=1e-14)
    np.testing.assert_allclose(canonical(spatial.rotvec_to_quat(w)), canonical(from_scipy(rots.as_quat())), atol=1e-14)
    got = spatial.matrix_to_rotvec(m)
    # at angle pi, w and -w are the same rotation: compare as matrices there, as vectors elsewhere
    angle = np.linalg.norm(w, axis=1)
    far = angle < np.pi - 1e-6
    np.testing.assert_allclose(got[far], w[far], atol=1e-10)
    np.testing.assert_allclose(Rotation.from_rotvec(got).as_matrix(), m, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(got, axis=1), angle, atol=1e-9)
    got_q = spatial.quat_to_rotvec(from_scipy(rots.as_quat()))
    np.testing.assert_allclose(got_q[far], w[far], atol=1e-10)
    np.testing.assert_allclose(Rotation.from_rotvec(got_q).as_matrix(), m, atol=1e-9)


def test_axis_angle_against_scipy(rots):
    rng = np.random.default_rng(3)
    axes = rng.normal(size=(50, 3)) * rng.uniform(0.1, 10, (50, 1))  # not unit: normalised by armkit
    angles = rng.uniform(-2 * np.pi, 2 * np.pi, 50)
    unit = axes / np.linalg.norm(axes, axis=1, keepdims=True)
    ref = Rotation.from_rotvec(unit * angles[:, None])
    for i in range(50):
        np.testing.assert_allclose(spatial.axis_angle_to_matrix(axes[i], angles[i]), ref[i].as_matrix(), atol=1e-14)
        np.testing.assert_allclose(canonical(spatial.axis_angle_to_quat(axes[i], angles[i])),
                                   canonical(from_scipy(ref[i].as_quat())), atol=1e-14)
    # matrix_to_axis_angle / quat_to_axis_angle: angle in [0, pi], and axis * angle is scipy's rotvec
    w = rots.as_rotvec()
    far = np.linalg.norm(w, axis=1) < np.pi - 1e-6
    for fn, x in ((spatial.matrix_to_axis_angle, rots.as_matrix()), (spatial.quat_to_axis_angle, from_scipy(rots.as_quat()))):
        axis, angle = fn(x)
        assert axis.shape == (len(w), 3) and angle.shape == (len(w),)
        assert np.all((angle >= 0) & (angle <= np.pi + 1e-12))
        np.testing.assert_allclose(angle, np.linalg.norm(w, axis=1), atol=1e-9)
        np.testing.assert_allclose((axis * angle[:, None])[far], w[far], atol=1e-10)
        big = angle > 1e-6
        np.testing.assert_allclose(np.linalg.norm(axis[big], axis=1), 1.0, atol=1e-12)
    # identity: angle 0, axis +x (documented)
    axis, angle = spatial.matrix_to_axis_angle(np.eye(3))
    assert angle == 0.0
    np.testing.assert_array_equal(axis, [1.0, 0.0, 0.0])


def test_interpolate_rotation_against_scipy_slerp(rots):
    from scipy.spatial.transform import Slerp

    a, b = rots[:100], rots[100:200]
    for t in (0.0, 0.1, 0.5, 0.9, 1.0):
        ref = np.stack([Slerp([0.0, 1.0], Rotation.concatenate([a[i], b[i]]))([t])[0].as_matrix() for i in range(100)])
        got = spatial.interpolate_rotation(a.as_matrix(), b.as_matrix(), t)
        assert got.shape == (100, 3, 3)
        # scipy's Slerp takes the short arc on the quaternions, like the geodesic Ra exp(t log(Ra^T Rb))
        np.testing.assert_allclose(got, ref, atol=1e-9)
    np.testing.assert_allclose(spatial.interpolate_rotation(a[0].as_matrix(), b[0].as_matrix(), 0.0), a[0].as_matrix(),
                               atol=1e-12)


def test_nearest_rotation_is_the_polar_factor(rots):
    rng = np.random.default_rng(9)
    m = rots.as_matrix()[:100] + 0.05 * rng.normal(size=(100, 3, 3))
    got = spatial.nearest_rotation(m)
    for i in range(100):
        # the orthogonal polar factor U V^T of the SVD (det +1), an independent construction
        u, _, vt = np.linalg.svd(m[i])
        d = np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt))])
        ref = u @ d @ vt
        np.testing.assert_allclose(got[i], ref, atol=1e-12)
        # and scipy's least-squares alignment (Kabsch) of the columns gives the same rotation
        est, _ = Rotation.align_vectors(m[i].T, np.eye(3))
        np.testing.assert_allclose(est.as_matrix(), ref, atol=1e-9)
        assert np.linalg.det(got[i]) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(spatial.nearest_rotation(rots.as_matrix()[0]), rots.as_matrix()[0], atol=1e-14)
