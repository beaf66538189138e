"""`armkit.trajectory.retime`: time-optimal path parameterisation under velocity, acceleration and torque
limits.

Oracles: the closed form of a straight joint line (a trapezoid in the path parameter), TOPP-RA (PyPI
`toppra`, Pham & Pham 2018) on the same clamped cubic spline with the same grid (its torque constraint fed
by armkit's own inverse dynamics, so both solve the same problem), and the limits sampled at 1 kHz.
"""

import numpy as np
import pytest

from conftest import require

import armkit
from armkit import trajectory as tr


def sample_1khz(t):
    ts = np.arange(0.0, t.duration, 1e-3)
    return ts, t.sample(ts)


def test_straight_line_is_a_trapezoid():
    """A straight joint line with v/a limits: s accelerates at A_s, cruises at V_s, decelerates:
    T = 1 / V_s + V_s / A_s (V_s = min v_max / |h|, A_s = min a_max / |h|)."""
    q0 = np.array([0.0, 0.5, -1.0])
    q1 = np.array([1.5, -0.5, 1.0])
    h = q1 - q0
    v = np.array([1.0, 2.0, 1.5])
    a = np.array([3.0, 2.0, 4.0])
    path = tr.spline([0.0, 1.0], np.array([q0, q1]), "natural")
    t = tr.retime(path, v_max=v, a_max=a, grid=400)
    vs, as_ = np.min(v / np.abs(h)), np.min(a / np.abs(h))
    assert vs**2 / as_ < 1.0  # the cruise exists
    expected = 1.0 / vs + vs / as_
    assert t.duration == pytest.approx(expected, rel=3e-3)
    assert t.duration >= expected * (1 - 1e-9)  # never faster than the optimum
    _, (q, qd, qdd) = sample_1khz(t)
    assert np.all(np.abs(qd) <= v * (1 + 1e-9))
    assert np.all(np.abs(qdd) <= a * (1 + 1e-9))
    np.testing.assert_allclose(t(t.duration)[0], q1, atol=1e-9)


def random_path(rng, robot, n=6):
    lo, hi = robot.position_limits if hasattr(robot, "position_limits") else (-np.ones(robot.nq), np.ones(robot.nq))
    lo, hi = np.maximum(lo, -2.0), np.minimum(hi, 2.0)
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    wp = mid + 0.6 * half * rng.uniform(-1, 1, (n, robot.nq))
    ss = np.linspace(0.0, 1.0, n)
    return ss, wp


def toppra_duration(toppra, ss, wp, v, a, robot=None, tau=None, grid=100):
    import toppra.constraint as constraint
    import toppra.algorithm as algo

    path = toppra.SplineInterpolator(ss, wp, bc_type="clamped")
    cons = [constraint.JointVelocityConstraint(np.vstack([-v, v]).T)]
    if a is not None:
        cons.append(constraint.JointAccelerationConstraint(np.vstack([-a, a]).T))
    if tau is not None:
        def inv_dyn(q, qd, qdd):
            return robot.inverse_dynamics(q, qd, qdd)
        cons.append(constraint.JointTorqueConstraint(inv_dyn, np.vstack([-tau, tau]).T, np.zeros(robot.nq)))
    inst = algo.TOPPRA(cons, path, gridpoints=np.linspace(0, ss[-1], grid + 1), parametrizer="ParametrizeConstAccel")
    jnt = inst.compute_trajectory(0, 0)
    return jnt.duration


@pytest.mark.parametrize("torque", [False, True])
def test_against_toppra_and_limits_at_1khz(torque):
    toppra = require("toppra")
    robot = armkit.models.load("panda")
    rng = np.random.default_rng(4)
    v = np.asarray(robot.velocity_limits, dtype=float)
    a = np.full(robot.nq, 8.0)
    tau = 0.35 * np.asarray(robot.effort_limits, dtype=float) if torque else None
    for _ in range(3):
        ss, wp = random_path(rng, robot)
        path = tr.spline(ss, wp, "clamped")
        t = tr.retime(path, robot=robot, v_max=v, a_max=a, tau_max=tau, grid=100)
        ref = toppra_duration(toppra, ss, wp, v, a, robot if torque else None, tau, grid=100)
        assert t.duration <= ref * 1.005, (t.duration, ref)
        assert t.duration >= ref * 0.95  # the same problem: not much shorter either
        _, (q, qd, qdd) = sample_1khz(t)
        assert np.all(np.abs(qd) <= v * (1 + 1e-6))
        assert np.all(np.abs(qdd) <= a * (1 + 1e-6))
        if torque:
            taus = np.array([robot.inverse_dynamics(q[i], qd[i], qdd[i]) for i in range(len(q))])
            assert np.all(np.abs(taus) <= tau * (1 + 1e-6))
        # the geometry is the path's: q(t) lies on q(s)
        s_probe = np.linspace(0, 1, 7)
        qs, _, _ = path.sample(s_probe)
        np.testing.assert_allclose(t(0.0)[0], qs[0], atol=1e-12)
        np.testing.assert_allclose(t(t.duration)[0], qs[-1], atol=1e-9)


def test_cartesian_line_under_torque_limits():
    robot = armkit.models.load("panda")
    q0 = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
    T0 = robot.fk(q0)
    T1 = T0.copy()
    T1[:3, 3] += [0.25, 0.15, -0.1]
    line = tr.line(T0, T1, 1.0)
    tau = 0.8 * np.asarray(robot.effort_limits, dtype=float)
    t = tr.retime(line, robot=robot, v_max=robot.velocity_limits, tau_max=tau, grid=60)
    _, (q, qd, qdd) = sample_1khz(t)
    taus = np.array([robot.inverse_dynamics(q[i], qd[i], qdd[i]) for i in range(len(q))])
    assert np.all(np.abs(taus) <= tau * (1 + 1e-6))
    # the tool stays on the line (IK at the grid, spline in between)
    p = np.array([robot.fk(qi)[:3, 3] for qi in q[::20]])
    d = T1[:3, 3] - T0[:3, 3]
    rel = p - T0[:3, 3]
    off = rel - np.outer(rel @ d / (d @ d), d)
    assert np.max(np.linalg.norm(off, axis=1)) < 1e-3


def test_statically_infeasible_and_bad_input():
    robot = armkit.models.load("panda")
    ss = np.linspace(0, 1, 3)
    wp = np.array([[0.0, 0.5, 0.0, -1.5, 0.0, 1.5, 0.0]] * 3) + np.linspace(0, 0.2, 3)[:, None]
    path = tr.spline(ss, wp, "clamped")
    with pytest.raises(armkit.ArmkitError, match="statically infeasible"):
        tr.retime(path, robot=robot, tau_max=np.full(7, 0.5))
    with pytest.raises(armkit.ArmkitError):
        tr.retime(path, v_max=-1.0)
    with pytest.raises(armkit.ArmkitError):
        tr.retime(path, tau_max=10.0)  # torque limits need a robot
    with pytest.raises(armkit.ArmkitError):
        tr.retime(path, v_max=[1.0, 2.0])
