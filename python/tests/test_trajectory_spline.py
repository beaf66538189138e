"""armkit.trajectory splines and LSPB through via points: scipy's CubicSpline as the oracle, continuity at
the knots, boundary conditions, the via-velocity heuristic, blends within a_max."""

import pickle

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

import armkit
from armkit import trajectory as tr

TIMES = np.array([0.0, 0.7, 1.5, 2.1, 3.4])
WAY = np.array([[0.0, 1.0], [0.8, 0.2], [0.3, -0.4], [1.1, -0.1], [1.5, 0.6]])


def inside(times, n=400, seed=1):
    rng = np.random.default_rng(seed)
    return np.sort(rng.uniform(times[0], times[-1], n))


@pytest.mark.parametrize("bc", ["natural", "clamped"])
def test_cubic_spline_matches_scipy(bc):
    traj = tr.spline(TIMES, WAY, bc)
    ref = CubicSpline(TIMES, WAY, bc_type=bc)
    ts = np.concatenate([inside(TIMES), TIMES[:-1]])
    q, qd, qdd = traj.sample(ts)
    np.testing.assert_allclose(q, ref(ts), atol=1e-12)
    np.testing.assert_allclose(qd, ref(ts, 1), atol=1e-11)
    np.testing.assert_allclose(qdd, ref(ts, 2), atol=1e-10)
    assert traj.duration == TIMES[-1] and traj.dof == 2


def test_clamped_with_end_velocities_matches_scipy():
    v0, v1 = np.array([0.5, -1.0]), np.array([0.2, 0.0])
    traj = tr.spline(TIMES, WAY, "clamped", qd0=v0, qd1=v1)
    ref = CubicSpline(TIMES, WAY, bc_type=((1, v0), (1, v1)))
    ts = inside(TIMES)
    np.testing.assert_allclose(traj.sample(ts)[0], ref(ts), atol=1e-12)
    np.testing.assert_allclose(traj.sample(ts)[1], ref(ts, 1), atol=1e-11)


def knot_jumps(traj, times, eps=1e-9):
    """Max jump of q, qd, qdd across the interior knots."""
    a = traj.sample(times[1:-1] - eps)
    b = traj.sample(times[1:-1] + eps)
    return [np.abs(x - y).max() for x, y in zip(a, b)]


@pytest.mark.parametrize("kind,order", [("natural", 2), ("clamped", 2), ("quintic", 2), ("heuristic", 1)])
def test_continuity_at_knots(kind, order):
    traj = tr.spline(TIMES, WAY, kind)
    jumps = knot_jumps(traj, TIMES)
    for k in range(order + 1):
        assert jumps[k] < 1e-6, (kind, k, jumps)
    # It passes through every waypoint.
    np.testing.assert_allclose(traj.sample(TIMES)[0], WAY, atol=1e-12)


def test_quintic_spline_boundaries_and_fd():
    traj = tr.spline(TIMES, WAY, "quintic")
    _, qd, qdd = traj(1e-12)
    assert np.abs(qd).max() < 1e-9 and np.abs(qdd).max() < 1e-9
    _, qd, qdd = traj(TIMES[-1] - 1e-12)
    assert np.abs(qd).max() < 1e-9 and np.abs(qdd).max() < 1e-9
    # Knot velocities and accelerations are those of the clamped cubic spline (interior knots).
    ref = CubicSpline(TIMES, WAY, bc_type="clamped")
    _, qd, qdd = traj.sample(TIMES[1:-1])
    np.testing.assert_allclose(qd, ref(TIMES[1:-1], 1), atol=1e-11)
    np.testing.assert_allclose(qdd, ref(TIMES[1:-1], 2), atol=1e-10)
    ts, h = inside(TIMES, 100), 1e-6
    _, qd, qdd = traj.sample(ts)
    np.testing.assert_allclose((traj.sample(ts + h)[0] - traj.sample(ts - h)[0]) / (2 * h), qd, atol=1e-7)
    np.testing.assert_allclose((traj.sample(ts + h)[1] - traj.sample(ts - h)[1]) / (2 * h), qdd, atol=1e-5)


def test_heuristic_velocities():
    traj = tr.spline(TIMES, WAY, "heuristic")
    d = np.diff(WAY, axis=0) / np.diff(TIMES)[:, None]
    expect = np.where(d[:-1] * d[1:] > 0, 0.5 * (d[:-1] + d[1:]), 0.0)
    _, qd, _ = traj.sample(TIMES[1:-1])
    np.testing.assert_allclose(qd, expect, atol=1e-12)
    # Given velocities instead, at every waypoint (ends included).
    vel = np.arange(10, dtype=float).reshape(5, 2) * 0.1
    traj = tr.spline(TIMES, WAY, "heuristic", velocities=vel)
    q, qd, _ = traj.sample(TIMES[:-1])
    np.testing.assert_allclose(q, WAY[:-1], atol=1e-12)
    np.testing.assert_allclose(qd, vel[:-1], atol=1e-12)
    np.testing.assert_allclose(traj(TIMES[-1] - 1e-12)[1], vel[-1], atol=1e-9)


def test_spline_holds_and_pickles():
    traj = tr.spline(TIMES + 0.5, WAY, "natural")
    q, qd, qdd = traj(0.1)
    np.testing.assert_array_equal(q, WAY[0])
    assert np.all(qd == 0) and np.all(qdd == 0)
    q, qd, _ = traj(10.0)
    np.testing.assert_allclose(q, WAY[-1], atol=1e-12)
    assert np.all(qd == 0)
    back = pickle.loads(pickle.dumps(traj))
    ts = inside(TIMES + 0.5, 20)
    np.testing.assert_array_equal(back.sample(ts)[0], traj.sample(ts)[0])


def test_lspb_via_points():
    a_max = np.array([4.0, 6.0])
    traj = tr.lspb_via(TIMES, WAY, a_max)
    ts = np.linspace(0, TIMES[-1], 20001)
    q, qd, qdd = traj.sample(ts)
    np.testing.assert_allclose(q[0], WAY[0], atol=1e-15)
    np.testing.assert_allclose(traj(TIMES[-1])[0], WAY[-1], atol=1e-12)
    assert np.abs(qd[0]).max() == 0.0
    assert np.all(np.abs(qdd) <= a_max * (1 + 1e-12))
    # |qdd| is either 0 (linear) or a_max (blend).
    for j in range(2):
        vals = np.abs(qdd[:, j])
        assert np.all((vals < 1e-12) | (np.abs(vals - a_max[j]) < 1e-9))
    # C1: velocity continuous (max step over dt bounded by a_max dt).
    dt = ts[1] - ts[0]
    assert np.all(np.abs(np.diff(qd, axis=0)) <= a_max * dt * (1 + 1e-6) + 1e-12)
    # Interior segments lie on the lines through consecutive via points: at the middle of interval k the
    # value is the linear interpolation, where the interval's linear part covers its middle.
    for k in range(1, len(TIMES) - 2):
        tm = 0.5 * (TIMES[k] + TIMES[k + 1])
        qm, qdm, qddm = traj(tm)
        for j in range(2):
            if abs(qddm[j]) < 1e-12:
                np.testing.assert_allclose(qm[j], 0.5 * (WAY[k, j] + WAY[k + 1, j]), atol=1e-12)
                np.testing.assert_allclose(qdm[j], (WAY[k + 1, j] - WAY[k, j]) / (TIMES[k + 1] - TIMES[k]),
                                           atol=1e-12)
    # FD of positions = velocities.
    t2, h = inside(TIMES, 100), 1e-6
    np.testing.assert_allclose((traj.sample(t2 + h)[0] - traj.sample(t2 - h)[0]) / (2 * h), traj.sample(t2)[1],
                               atol=1e-6)


def test_lspb_two_points_is_the_trapezoid():
    traj = tr.lspb_via([0.0, 2.0], [[0.0], [1.0]], 2.0)
    ref = tr.trapezoidal([0.0], [1.0], 2.0, a_max=2.0)
    ts = np.linspace(0, 2, 101)
    for x, y in zip(traj.sample(ts), ref.sample(ts)):
        np.testing.assert_allclose(x, y, atol=1e-12)


BAD = [
    (armkit.ArmkitError, lambda: tr.spline([0.0, 1.0, 1.0], np.zeros((3, 2)))),
    (armkit.ArmkitError, lambda: tr.spline([0.0, 2.0, 1.0], np.zeros((3, 2)))),
    (armkit.ArmkitError, lambda: tr.spline([0.0], np.zeros((1, 2)))),
    (armkit.ArmkitError, lambda: tr.spline([-1.0, 1.0], np.zeros((2, 2)))),
    (armkit.ShapeError, lambda: tr.spline([0.0, 1.0, 2.0], np.zeros((2, 2)))),
    (armkit.NonFiniteError, lambda: tr.spline([0.0, 1.0], [[0.0, np.nan], [1.0, 1.0]])),
    (armkit.ArmkitError, lambda: tr.spline([0.0, 1.0], np.zeros((2, 2)), "septic")),
    (armkit.ShapeError, lambda: tr.spline([0.0, 1.0], np.zeros((2, 2)), "clamped", qd0=[1.0])),
    (armkit.ArmkitError, lambda: tr.lspb_via([0.0, 1.0, 2.0], [[0.0], [5.0], [0.0]], 1.0)),
    (armkit.ArmkitError, lambda: tr.lspb_via([0.0, 1.0], [[0.0], [1.0]], 0.0)),
]


@pytest.mark.parametrize("exc,call", BAD)
def test_bad_input(exc, call):
    with pytest.raises(exc):
        call()
