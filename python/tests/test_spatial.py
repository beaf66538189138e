"""armkit.spatial: identities between the conversions, against numpy-built oracles."""

import numpy as np

from conftest import require

require("hypothesis")  # a skip without it, a failure when CI is set

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from hypothesis.extra.numpy import arrays  # noqa: E402

import armkit  # noqa: E402
from armkit import spatial  # noqa: E402

finite = st.floats(-3.0, 3.0, allow_nan=False)
vec3 = arrays(np.float64, 3, elements=finite)
vec6 = arrays(np.float64, 6, elements=finite)


def rot(axis, t):
    """Rodrigues from numpy, independent of the core."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(t) * k + (1 - np.cos(t)) * k @ k


def transform(xi):
    t = np.eye(4)
    t[:3, :3] = spatial.exp_so3(xi[3:])
    t[:3, 3] = xi[:3]
    return t


@settings(max_examples=60, deadline=None)
@given(vec3)
def test_rpy_and_zyz(angles):
    r = spatial.rpy_to_matrix(angles)
    np.testing.assert_allclose(r, rot([0, 0, 1], angles[2]) @ rot([0, 1, 0], angles[1]) @ rot([1, 0, 0], angles[0]),
                               atol=1e-12)
    np.testing.assert_allclose(spatial.rpy_to_matrix(spatial.matrix_to_rpy(r)), r, atol=1e-9)
    z = spatial.zyz_to_matrix(angles)
    np.testing.assert_allclose(z, rot([0, 0, 1], angles[0]) @ rot([0, 1, 0], angles[1]) @ rot([0, 0, 1], angles[2]),
                               atol=1e-12)
    np.testing.assert_allclose(spatial.zyz_to_matrix(spatial.matrix_to_zyz(z)), z, atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(vec3)
def test_exp_log_so3(w):
    r = spatial.exp_so3(w)
    t = np.linalg.norm(w)
    if t > 1e-9:
        np.testing.assert_allclose(r, rot(w, t), atol=1e-12)
        np.testing.assert_allclose(spatial.axis_angle_to_matrix(w, t), r, atol=1e-12)
    np.testing.assert_allclose(spatial.exp_so3(spatial.log_so3(r)), r, atol=1e-9)
    assert np.linalg.norm(spatial.log_so3(r)) <= np.pi + 1e-12
    np.testing.assert_allclose(spatial.left_jacobian_so3(w) @ spatial.left_jacobian_inv_so3(w), np.eye(3),
                               atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(vec6)
def test_exp_log_se3(xi):
    t = spatial.exp_se3(xi)
    np.testing.assert_allclose(t[3], [0, 0, 0, 1])
    np.testing.assert_allclose(spatial.exp_se3(spatial.log_se3(t)), t, atol=1e-9)
    # the translation of exp is J(w) v
    np.testing.assert_allclose(t[:3, 3], spatial.left_jacobian_so3(xi[3:]) @ xi[:3], atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(vec6, vec6, vec6)
def test_adjoint_twists_and_wrenches(xi, twist, wrench):
    t = transform(xi)
    ad = spatial.adjoint(t)
    np.testing.assert_allclose(spatial.transform_twist(t, twist), ad @ twist, atol=1e-12)
    # power is frame independent: (Ad v) . (Ad^-T f) = v . f
    f_a = spatial.transform_wrench(t, wrench)
    np.testing.assert_allclose(f_a @ (ad @ twist), wrench @ twist, atol=1e-9)
    np.testing.assert_allclose(spatial.inverse_transform(t) @ t, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(spatial.adjoint(spatial.inverse_transform(t)) @ ad, np.eye(6), atol=1e-9)


@settings(max_examples=30, deadline=None)
@given(vec3, vec3)
def test_skew(a, b):
    np.testing.assert_allclose(spatial.skew(a) @ b, np.cross(a, b), atol=1e-12)
    np.testing.assert_allclose(spatial.unskew(spatial.skew(a)), a, atol=1e-15)


def test_batched_spatial_functions(rng):
    w = rng.normal(size=(50, 3))
    r = spatial.exp_so3(w)
    assert r.shape == (50, 3, 3)
    for i in (0, 17, 49):
        np.testing.assert_array_equal(r[i], spatial.exp_so3(w[i]))
    small = np.linalg.norm(w, axis=1) < np.pi - 1e-3
    np.testing.assert_allclose(spatial.log_so3(r)[small], w[small], atol=1e-9)
    angles = rng.uniform(-1, 1, size=50)
    rs = spatial.axis_angle_to_matrix([0, 0, 1], angles)
    assert rs.shape == (50, 3, 3)
    np.testing.assert_allclose(rs[3], rot([0, 0, 1], angles[3]), atol=1e-12)


def test_spatial_exports():
    assert {"rpy_to_matrix", "exp_se3", "log_se3", "adjoint", "transform_wrench", "skew"} <= set(spatial.__all__)
    assert isinstance(armkit.__version__, str)
