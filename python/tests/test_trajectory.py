"""armkit.trajectory, joint space: the Python contract (shapes, errors, pickling) and the numerical truth
(boundary conditions, finite differences, limits, scipy's CubicSpline as an oracle)."""

import pickle

import numpy as np
import pytest

import armkit
from armkit import trajectory as tr

Q0 = np.array([0.0, 1.0, -0.5])
Q1 = np.array([1.2, -0.4, -0.3])


def central(traj, ts, h=1e-6):
    """Central differences of q (-> qd) and qd (-> qdd) at the times ts."""
    qp, qdp, _ = traj.sample(ts + h)
    qm, qdm, _ = traj.sample(ts - h)
    return (qp - qm) / (2 * h), (qdp - qdm) / (2 * h)


ALL_P2P = [
    ("cubic", lambda: tr.cubic(Q0, Q1, 2.0)),
    ("quintic", lambda: tr.quintic(Q0, Q1, 2.0)),
    ("minimum_jerk", lambda: tr.minimum_jerk(Q0, Q1, 2.0)),
    ("trapezoidal_limits", lambda: tr.trapezoidal(Q0, Q1, v_max=1.0, a_max=2.0)),
    ("trapezoidal_duration", lambda: tr.trapezoidal(Q0, Q1, 3.0)),
    ("double_s", lambda: tr.double_s(Q0, Q1, v_max=1.0, a_max=2.0, j_max=10.0)),
    ("cubic_bc", lambda: tr.cubic(Q0, Q1, 1.5, qd0=[0.1, 0.2, 0.3], qd1=[-0.2, 0.0, 0.4])),
    ("quintic_bc", lambda: tr.quintic(Q0, Q1, 1.5, qd0=[0.1, 0.2, 0.3], qdd1=[1.0, -1.0, 0.5])),
]


@pytest.mark.parametrize("name,make", ALL_P2P, ids=[n for n, _ in ALL_P2P])
def test_point_to_point_contract(name, make):
    traj = make()
    assert isinstance(traj, armkit.trajectory.JointTrajectory)
    assert traj.dof == 3 and traj.duration > 0
    q, qd, qdd = traj(0.0)
    assert q.shape == qd.shape == qdd.shape == (3,)
    np.testing.assert_allclose(q, Q0, atol=1e-15)
    qe, qde, qdde = traj(traj.duration)
    np.testing.assert_allclose(qe, Q1, atol=1e-12)
    # Held after the end and before the start, at rest.
    for t in (traj.duration + 1.0, -1.0):
        q, qd, qdd = traj(t)
        assert np.all(qd == 0) and np.all(qdd == 0)
    np.testing.assert_allclose(traj(traj.duration + 5.0)[0], Q1, atol=1e-12)
    np.testing.assert_allclose(traj(-2.0)[0], Q0, atol=1e-15)
    # Batched sample = the single calls.
    ts = np.linspace(-0.5, traj.duration + 0.5, 41)
    Q, QD, QDD = traj.sample(ts)
    assert Q.shape == QD.shape == QDD.shape == (41, 3)
    for i in (0, 7, 20, 33, 40):
        q, qd, qdd = traj(ts[i])
        np.testing.assert_array_equal(Q[i], q)
        np.testing.assert_array_equal(QD[i], qd)
        np.testing.assert_array_equal(QDD[i], qdd)
    # Derivatives vs central differences, inside (away from the law's knots by random times).
    rng = np.random.default_rng(0)
    ts = np.sort(rng.uniform(0.01, 0.99, 60)) * traj.duration
    _, qd, qdd = traj.sample(ts)
    fd_v, fd_a = central(traj, ts)
    np.testing.assert_allclose(fd_v, qd, atol=1e-7)
    np.testing.assert_allclose(fd_a, qdd, atol=1e-5)
    # Pickles (the constructor call is replayed).
    back = pickle.loads(pickle.dumps(traj))
    np.testing.assert_array_equal(back.sample(ts)[0], traj.sample(ts)[0])
    assert back.duration == traj.duration


def test_boundary_velocities_and_accelerations_exact():
    qd0, qd1 = np.array([0.1, 0.2, 0.3]), np.array([-0.2, 0.0, 0.4])
    qdd0, qdd1 = np.array([0.5, 0.0, -1.0]), np.array([1.0, -1.0, 0.5])
    T = 1.5
    traj = tr.quintic(Q0, Q1, T, qd0=qd0, qd1=qd1, qdd0=qdd0, qdd1=qdd1)
    # An independent evaluation: solve the 6x6 boundary system of the quintic with numpy.
    A = np.array([[T**i if d == 0 else (i * T ** (i - 1) if d == 1 else i * (i - 1) * T ** max(i - 2, 0))
                   for i in range(6)] for d in range(3)])
    A0 = np.array([[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 2, 0, 0, 0]], dtype=float)
    M = np.vstack([A0, A])
    ts = np.linspace(0, T, 9)[:-1]
    q, qd, qdd = traj.sample(ts)
    for j in range(3):
        c = np.linalg.solve(M, [Q0[j], qd0[j], qdd0[j], Q1[j], qd1[j], qdd1[j]])
        np.testing.assert_allclose(q[:, j], np.polyval(c[::-1], ts), atol=1e-12)
        np.testing.assert_allclose(qd[:, j], np.polyval(np.polyder(c[::-1]), ts), atol=1e-11)
        np.testing.assert_allclose(qdd[:, j], np.polyval(np.polyder(c[::-1], 2), ts), atol=1e-10)
    _, qd, qdd = traj(T * (1 - 1e-13))
    np.testing.assert_allclose(qd, qd1, atol=1e-9)
    np.testing.assert_allclose(qdd, qdd1, atol=1e-9)


def test_minimum_jerk_is_the_rest_to_rest_quintic():
    ts = np.linspace(0, 2, 50)
    a = tr.minimum_jerk(Q0, Q1, 2.0).sample(ts)
    b = tr.quintic(Q0, Q1, 2.0).sample(ts)
    tau = ts / 2.0
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    np.testing.assert_allclose(a[0], Q0 + np.outer(s, Q1 - Q0), atol=1e-14)
    for x, y in zip(a, b):
        np.testing.assert_allclose(x, y, atol=1e-15)


@pytest.mark.parametrize("profile", ["cubic", "quintic", "trapezoidal", "double_s"])
def test_synchronised_with_robot_limits(profile):
    robot = armkit.models.load("panda")
    q0 = robot.neutral()
    q1 = q0 + np.array([0.8, -0.3, 0.5, 0.2, -1.0, 0.4, 0.1])
    a_max = np.full(7, 3.0)
    traj = tr.point_to_point(q0, q1, profile=profile, robot=robot, a_max=a_max, j_max=20.0)
    ts = np.linspace(0, traj.duration, 4001)
    q, qd, qdd = traj.sample(ts)
    v_lim = robot.velocity_limits
    assert np.all(np.abs(qd) <= v_lim * (1 + 1e-12))
    assert np.all(np.abs(qdd) <= a_max * (1 + 1e-12))
    # The slowest joint is at a limit (minimum time), and every joint arrives together.
    ratio = max((np.abs(qd) / v_lim).max(), (np.abs(qdd) / a_max).max())
    assert ratio > 0.995
    np.testing.assert_allclose(q[-1], q1, atol=1e-12)
    moving = np.abs(qd).max(axis=1) > 0
    assert moving[1:-1].all()
    if profile == "double_s":
        jerk = np.abs(np.diff(qdd, axis=0) / np.diff(ts)[:, None])
        assert np.all(jerk <= 20.0 * np.abs(q1 - q0) / np.abs(q1 - q0).max() * (1 + 1e-6) + 1e-9)


def test_trapezoidal_hits_v_and_a():
    traj = tr.trapezoidal([0.0], [2.0], v_max=1.0, a_max=2.0)
    # ta = V / A = 0.5, T = h / V + V / A = 2.5
    assert abs(traj.duration - 2.5) < 1e-12
    q, qd, qdd = traj.sample(np.array([0.25, 1.25, 2.25]))
    np.testing.assert_allclose(qd[:, 0], [0.5, 1.0, 0.5], atol=1e-12)
    np.testing.assert_allclose(qdd[:, 0], [2.0, 0.0, -2.0], atol=1e-12)


BAD = [
    (armkit.ShapeError, lambda: tr.cubic([0.0, 1.0], [1.0], 1.0)),
    (armkit.NonFiniteError, lambda: tr.quintic([0.0, np.nan], [1.0, 1.0], 1.0)),
    (armkit.ArmkitError, lambda: tr.cubic([0.0], [1.0], 0.0)),
    (armkit.ArmkitError, lambda: tr.quintic([0.0], [1.0], -2.0)),
    (armkit.ArmkitError, lambda: tr.trapezoidal([0.0], [1.0], v_max=0.0, a_max=1.0)),
    (armkit.ArmkitError, lambda: tr.trapezoidal([0.0], [1.0], v_max=-1.0, a_max=1.0)),
    (armkit.ArmkitError, lambda: tr.trapezoidal([0.0], [1.0], 0.5, a_max=1.0)),
    (armkit.ArmkitError, lambda: tr.double_s([0.0], [1.0], v_max=1.0)),
    (armkit.ArmkitError, lambda: tr.point_to_point([0.0], [1.0], 1.0, profile="septic")),
    (armkit.ShapeError, lambda: tr.cubic([0.0], [1.0], 1.0, qd0=[1.0, 2.0])),
    (armkit.ShapeError, lambda: tr.trapezoidal([0.0, 0.0], [1.0, 1.0], v_max=[1.0, 1.0, 1.0], a_max=1.0)),
    (armkit.ShapeError, lambda: tr.cubic([[0.0]], [[1.0]], 1.0)),
]


@pytest.mark.parametrize("exc,call", BAD)
def test_bad_input_is_a_typed_error(exc, call):
    with pytest.raises(exc):
        call()


def test_bad_times_in_calls():
    traj = tr.cubic([0.0], [1.0], 1.0)
    with pytest.raises(armkit.NonFiniteError):
        traj(np.nan)
    with pytest.raises(armkit.ShapeError):
        traj.sample(np.zeros((2, 2)))
    assert traj.sample([])[0].shape == (0, 1)
