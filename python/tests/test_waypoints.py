"""`armkit.trajectory.state_to_state(..., via=...)` (issue 19, waypoints) on random 7-DoF cases.

Ruckig's community version has no intermediate waypoints, so the oracle compares legs: stopping at each
waypoint, every leg's duration equals Ruckig's rest-to-rest duration between the same waypoints (never
longer than x (1 + 1e-6)); passing through is never slower than stopping, meets every waypoint and
boundary state exactly, and keeps every limit at 1 kHz (jerk as the difference of accelerations).
(The pass-through velocities against a brute-force choice: crates/armkit/tests/waypoints.rs.)
"""

import pickle

import numpy as np
import pytest

import armkit
from armkit import trajectory as tr
from conftest import require

DOF = 7
CASES = 12


def case(rng):
    m = int(rng.integers(1, 4))
    points = np.cumsum(rng.uniform(-1.0, 1.5, (m + 2, DOF)), axis=0)
    v = rng.uniform(0.5, 2.0, DOF)
    a = rng.uniform(1.0, 5.0, DOF)
    j = rng.uniform(5.0, 40.0, DOF)
    return points, v, a, j


def plan(points, v, a, j, pass_through):
    return tr.state_to_state(points[0], points[-1], via=points[1:-1], v_max=v, a_max=a, j_max=j,
                             pass_through=pass_through)


def ruckig_rest_to_rest(ruckig, p0, p1, v, a, j):
    inp = ruckig.InputParameter(DOF)
    inp.current_position, inp.target_position = list(p0), list(p1)
    inp.current_velocity = inp.current_acceleration = [0.0] * DOF
    inp.target_velocity = inp.target_acceleration = [0.0] * DOF
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = list(v), list(a), list(j)
    traj = ruckig.Trajectory(DOF)
    assert ruckig.Ruckig(DOF).calculate(inp, traj) in (ruckig.Result.Working, ruckig.Result.Finished)
    return traj.duration


def check_limits(t, v, a, j):
    dt = 1e-3
    ts = np.append(np.arange(0.0, t.duration, dt), t.duration)
    _, qd, qdd = t.sample(ts)
    assert np.all(np.abs(qd) <= v * (1 + 1e-9))
    assert np.all(np.abs(qdd) <= a * (1 + 1e-9))
    h = np.diff(ts)[:, None]
    assert np.all(np.abs(np.diff(qdd, axis=0)) <= j * h * (1 + 1e-6) + 1e-12)
    assert np.all(np.abs(np.diff(qd, axis=0)) <= a * h * (1 + 1e-6) + 1e-12)


def waypoint_times(t, points, tol):
    """The times at which the trajectory passes each waypoint (searched on a fine grid, then checked)."""
    ts = np.linspace(0.0, t.duration, 20001)
    q, _, _ = t.sample(ts)
    out = []
    for p in points:
        k = int(np.argmin(np.max(np.abs(q - p), axis=1)))
        out.append(ts[k])
        assert np.max(np.abs(q[k] - p)) < tol
    return out


def test_stop_at_each_leg_equals_ruckig():
    ruckig = require("ruckig")
    rng = np.random.default_rng(19)
    for _ in range(CASES):
        points, v, a, j = case(rng)
        t = plan(points, v, a, j, False)
        legs = [ruckig_rest_to_rest(ruckig, points[k], points[k + 1], v, a, j) for k in range(len(points) - 1)]
        assert t.duration <= sum(legs) * (1 + 1e-6)
        assert t.duration >= sum(legs) * (1 - 1e-6)
        # at each leg's end (Ruckig's cumulative time) the waypoint, at rest
        q, qd, qdd = t.sample(np.cumsum(legs))
        assert np.allclose(q, points[1:], atol=1e-6) and np.max(np.abs(qd)) < 1e-5
        check_limits(t, v, a, j)


def test_pass_through_is_never_slower_and_exact():
    rng = np.random.default_rng(20)
    ratios = []
    for _ in range(CASES):
        points, v, a, j = case(rng)
        stop = plan(points, v, a, j, False)
        t = plan(points, v, a, j, True)
        assert t.duration <= stop.duration * (1 + 1e-12)
        ratios.append(t.duration / stop.duration)
        q, qd, qdd = t.sample(np.array([0.0, t.duration]))
        assert np.array_equal(q[0], points[0]) and np.max(np.abs(q[1] - points[-1])) < 1e-12
        assert np.max(np.abs(qd)) < 1e-12 and np.max(np.abs(qdd)) < 1e-12
        waypoint_times(t, points[1:-1], tol=1e-3)
        check_limits(t, v, a, j)
    # random monotone-ish paths: passing through is clearly faster on average (measured mean 0.81)
    assert np.mean(ratios) < 0.9, ratios


def test_moving_start_and_pickle():
    rng = np.random.default_rng(21)
    points, v, a, j = case(rng)
    qd0 = 0.5 * v * rng.uniform(-1, 1, DOF)
    t = tr.state_to_state(points[0], points[-1], qd0=qd0, via=points[1:-1], v_max=v, a_max=a, j_max=j,
                          pass_through=True)
    q, qd, _ = t.sample(np.array([0.0]))
    assert np.array_equal(q[0], points[0]) and np.allclose(qd[0], qd0, atol=1e-15)
    u = pickle.loads(pickle.dumps(t))
    assert u.duration == t.duration


def test_bad_inputs():
    z = np.zeros(3)
    with pytest.raises(armkit.ShapeError):
        tr.state_to_state(z, z + 1, via=np.zeros((2, 4)), v_max=1, a_max=1, j_max=1)
    with pytest.raises(armkit.NonFiniteError):
        tr.state_to_state(z, z + 1, via=np.full((1, 3), np.nan), v_max=1, a_max=1, j_max=1)
    with pytest.raises(armkit.ArmkitError):
        tr.state_to_state(z, z + 1, via=np.ones((1, 3)), v_max=1, a_max=1, j_max=1, synchronize="phase")
    with pytest.raises(armkit.ArmkitError):
        tr.state_to_state(z, z + 1, via=np.ones((1, 3)), v_max=1, a_max=1, j_max=np.inf)
