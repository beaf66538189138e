"""armkit.trajectory Cartesian paths: endpoints, the path geometry (line, circle), the orientation geodesic
(scipy's Rotation as the oracle), twists and accelerations against finite differences of the poses, and
limits."""

import pickle

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import armkit
from armkit import trajectory as tr


def pose(rotvec, p):
    T = np.eye(4)
    T[:3, :3] = Rotation.from_rotvec(rotvec).as_matrix()
    T[:3, 3] = p
    return T


T0 = pose([0.3, -0.2, 0.5], [0.4, -0.1, 0.6])
T1 = pose([-1.2, 0.9, 0.4], [0.1, 0.5, 0.3])


def fd_check(traj, n=80, h=1e-6, seed=0):
    """Twist vs central differences of the poses; acceleration vs central differences of the twist."""
    rng = np.random.default_rng(seed)
    ts = rng.uniform(0.02, 0.98, n) * traj.duration
    T, tw, acc = traj.sample(ts)
    Tp, twp, _ = traj.sample(ts + h)
    Tm, twm, _ = traj.sample(ts - h)
    v_fd = (Tp[:, :3, 3] - Tm[:, :3, 3]) / (2 * h)
    w_fd = np.array([Rotation.from_matrix(a[:3, :3] @ b[:3, :3].T).as_rotvec() for a, b in zip(Tp, Tm)]) / (2 * h)
    np.testing.assert_allclose(tw[:, :3], v_fd, atol=1e-7)
    np.testing.assert_allclose(tw[:, 3:], w_fd, atol=1e-7)
    np.testing.assert_allclose(acc, (twp - twm) / (2 * h), atol=1e-5)


PROFILES = ["cubic", "quintic", "minimum_jerk", "trapezoidal"]


@pytest.mark.parametrize("profile", PROFILES)
def test_line(profile):
    traj = tr.line(T0, T1, 2.0, profile=profile)
    assert isinstance(traj, armkit.trajectory.CartesianTrajectory)
    T, tw, acc = traj(0.0)
    assert T.shape == (4, 4) and tw.shape == (6,) and acc.shape == (6,)
    np.testing.assert_array_equal(T, T0)
    np.testing.assert_array_equal(traj(2.0)[0], T1)
    np.testing.assert_array_equal(traj(5.0)[0], T1)
    np.testing.assert_array_equal(traj(-1.0)[0], T0)
    assert np.all(traj(5.0)[1] == 0) and np.all(traj(-1.0)[2] == 0)
    ts = np.linspace(0, 2, 201)
    T, tw, acc = traj.sample(ts)
    assert T.shape == (201, 4, 4) and tw.shape == (201, 6)
    p0, p1 = T0[:3, 3], T1[:3, 3]
    d = p1 - p0
    # On the line.
    rel = T[:, :3, 3] - p0
    s = rel @ d / (d @ d)
    assert np.abs(rel - np.outer(s, d)).max() < 1e-12
    # Orientation = the geodesic R0 exp(s log(R0^T R1)) at the same s.
    wb = Rotation.from_matrix(T0[:3, :3].T @ T1[:3, :3]).as_rotvec()
    for k in range(0, 201, 10):
        R = T0[:3, :3] @ Rotation.from_rotvec(s[k] * wb).as_matrix()
        np.testing.assert_allclose(T[k, :3, :3], R, atol=1e-12)
    fd_check(traj)


def test_line_hits_linear_limits():
    traj = tr.line(T0, T1, profile="trapezoidal", v_max=0.2, a_max=0.5)
    ts = np.linspace(0, traj.duration, 5001)
    _, tw, acc = traj.sample(ts)
    speed = np.linalg.norm(tw[:, :3], axis=1)
    accel = np.linalg.norm(acc[:, :3], axis=1)
    assert speed.max() <= 0.2 * (1 + 1e-12) and speed.max() > 0.2 * (1 - 1e-9)
    assert accel.max() <= 0.5 * (1 + 1e-12) and accel.max() > 0.5 * (1 - 1e-9)
    L = np.linalg.norm(T1[:3, 3] - T0[:3, 3])
    assert abs(traj.duration - (L / 0.2 + 0.2 / 0.5)) < 1e-12


def test_line_hits_angular_limit_when_rotation_dominates():
    A = pose([0, 0, 0], [0, 0, 0])
    B = pose([0, 0, 2.0], [0.01, 0, 0])
    traj = tr.line(A, B, profile="quintic", v_max=1.0, w_max=0.5, dw_max=2.0)
    _, tw, acc = traj.sample(np.linspace(0, traj.duration, 4001))
    w = np.linalg.norm(tw[:, 3:], axis=1)
    assert w.max() <= 0.5 * (1 + 1e-12) and w.max() > 0.5 * 0.999
    assert np.linalg.norm(acc[:, 3:], axis=1).max() <= 2.0 * (1 + 1e-12)
    traj = tr.line(A, B, profile="double_s", v_max=1.0, a_max=1.0, j_max=5.0, w_max=0.5, dw_max=2.0)
    assert np.linalg.norm(traj.sample(np.linspace(0, traj.duration, 999))[1][:, 3:], axis=1).max() <= 0.5 + 1e-12
    fd_check(traj)


def circumcentre(a, b, c):
    """Centre of the circle through three points, by solving the perpendicular-bisector equations."""
    n = np.cross(b - a, c - a)
    M = np.array([b - a, c - a, n])
    rhs = np.array([(b @ b - a @ a) / 2, (c @ c - a @ a) / 2, n @ a])
    return np.linalg.solve(M, rhs)


@pytest.mark.parametrize("profile", ["quintic", "trapezoidal"])
def test_arc_through_via(profile):
    via = np.array([0.5, 0.4, 0.5])
    traj = tr.arc(T0, T1, 3.0, via=via, profile=profile)
    c = circumcentre(T0[:3, 3], via, T1[:3, 3])
    r = np.linalg.norm(T0[:3, 3] - c)
    ts = np.linspace(0, 3.0, 20001)
    T, tw, acc = traj.sample(ts)
    p = T[:, :3, 3]
    assert np.abs(np.linalg.norm(p - c, axis=1) - r).max() < 1e-12 * max(1.0, r)
    n = np.cross(via - T0[:3, 3], T1[:3, 3] - T0[:3, 3])
    assert np.abs((p - c) @ n / np.linalg.norm(n)).max() < 1e-12
    # Passes through the via point, ends exactly at T1 (position on the circle through it).
    spacing = np.linalg.norm(np.diff(p, axis=0), axis=1).max()
    assert np.linalg.norm(p - via, axis=1).min() <= spacing
    np.testing.assert_allclose(traj(3.0)[0][:3, 3], T1[:3, 3], atol=1e-12)
    np.testing.assert_array_equal(traj(3.0)[0][:3, :3], T1[:3, :3])
    np.testing.assert_array_equal(traj(0.0)[0], T0)
    fd_check(traj)


def test_arc_about_centre_and_axis():
    c = np.array([0.2, 0.0, 0.5])
    A = pose([0, 0, 0], c + [0.3, 0, 0])
    B = pose([0, 0, 1.0], c + [0, 0.3, 0])
    short = tr.arc(A, B, 2.0, centre=c)
    long = tr.arc(A, B, 2.0, centre=c, axis=[0, 0, -1])
    for traj, angle in [(short, np.pi / 2), (long, 3 * np.pi / 2)]:
        T, tw, _ = traj.sample(np.linspace(0, 2.0, 2001))
        assert np.abs(np.linalg.norm(T[:, :3, 3] - c, axis=1) - 0.3).max() < 1e-12
        assert np.abs(T[:, 2, 3] - c[2]).max() < 1e-15
        # Path length = r * angle: integrate the speed.
        speed = np.linalg.norm(tw[:, :3], axis=1)
        length = np.trapezoid(speed, dx=2.0 / 2000) if hasattr(np, "trapezoid") else np.trapz(speed, dx=2.0 / 2000)
        assert abs(length - 0.3 * angle) < 1e-5
        fd_check(traj)
    full = tr.arc(A, A, 2.0, centre=c, axis=[0, 0, 1])
    T, _, _ = full.sample(np.array([0.5, 1.0]))
    np.testing.assert_allclose(T[1, :3, 3], c - [0.3, 0, 0], atol=1e-12)


def test_via_poses():
    poses = np.stack([T0, pose([0.1, 0.1, 0.1], [0.3, 0.3, 0.3]), T1])
    traj = tr.via_poses(poses, [0.0, 1.0, 2.5], profile="quintic")
    assert traj.duration == 2.5
    T, tw, acc = traj.sample(np.array([0.0, 1.0, 2.5]))
    for k in range(3):
        np.testing.assert_allclose(T[k], poses[k], atol=1e-15)
        assert np.abs(tw[k]).max() < 1e-12
    fd_check(traj, seed=3)
    timed = tr.via_poses(poses, profile="trapezoidal", v_max=0.5, a_max=1.0, w_max=1.0, dw_max=2.0)
    _, tw, _ = timed.sample(np.linspace(0, timed.duration, 3001))
    assert np.linalg.norm(tw[:, :3], axis=1).max() <= 0.5 * (1 + 1e-12)
    assert np.linalg.norm(tw[:, 3:], axis=1).max() <= 1.0 * (1 + 1e-12)
    back = pickle.loads(pickle.dumps(timed))
    np.testing.assert_array_equal(back(0.7)[0], timed(0.7)[0])


BAD = [
    (armkit.ArmkitError, lambda: tr.line(T0 * 1.1, T1, 1.0)),
    (armkit.ShapeError, lambda: tr.line(T0[:3, :3], T1, 1.0)),
    (armkit.NonFiniteError, lambda: tr.line(np.full((4, 4), np.nan), T1, 1.0)),
    (armkit.ArmkitError, lambda: tr.line(T0, T1, 0.0)),
    (armkit.ArmkitError, lambda: tr.line(T0, T1)),
    (armkit.ArmkitError, lambda: tr.line(T0, T1, v_max=-1.0, a_max=1.0, profile="trapezoidal")),
    (armkit.ArmkitError, lambda: tr.arc(T0, T1, 1.0)),
    (armkit.ArmkitError, lambda: tr.arc(T0, T1, 1.0, centre=[0, 0, 0])),
    (armkit.ArmkitError, lambda: tr.arc(T0, T1, 1.0, via=0.5 * (T0[:3, 3] + T1[:3, 3]))),
    (armkit.ArmkitError, lambda: tr.via_poses(T0[None], [0.0])),
    (armkit.ArmkitError, lambda: tr.via_poses(np.stack([T0, T1]), [1.0, 0.5])),
    (armkit.ShapeError, lambda: tr.via_poses(np.stack([T0, T1]), [0.0, 1.0, 2.0])),
]


@pytest.mark.parametrize("exc,call", BAD)
def test_bad_input(exc, call):
    with pytest.raises(exc):
        call()
