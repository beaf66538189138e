"""Every trajectory returns its end state at t = duration and the hold just after (issue 14 item 4), and
every trajectory pickles (issue 16: line, arc and lspb_via had no round trip). Oracles: the boundary
conditions each constructor is given, the closed forms of the laws' end accelerations, and the left limit
at duration - 1e-9."""

import pickle

import numpy as np
import pytest

import armkit
from armkit import trajectory as tr

T0 = np.eye(4)
T0[:3, 3] = [0.4, -0.1, 0.5]
T1 = np.eye(4)
T1[:3, :3] = armkit.spatial.axis_angle_to_matrix([0.0, 0.0, 1.0], 0.8)
T1[:3, 3] = [0.2, 0.3, 0.4]
TIMES = np.array([0.0, 1.0, 2.5, 3.0])
WAY = np.array([[0.0, 1.0], [1.0, 0.5], [0.5, -0.5], [2.0, 0.0]])


def joint_cases():
    q0, q1 = np.array([0.1, -0.2]), np.array([0.7, 0.4])
    return {
        "quintic qd": tr.quintic([1.0], [2.0], 10.0, qd0=[-1.0], qd1=[1.0]),
        "quintic qdd": tr.quintic(q0, q1, 2.0, qd1=[0.3, -0.2], qdd1=[0.5, 0.1]),
        "cubic qd": tr.cubic(q0, q1, 1.5, qd1=[0.4, 0.2]),
        "cubic": tr.cubic(q0, q1, 1.5),
        "minimum_jerk": tr.minimum_jerk(q0, q1, 1.2),
        "trapezoidal": tr.trapezoidal(q0, q1, v_max=0.5, a_max=1.0),
        "double_s": tr.double_s(q0, q1, v_max=1.0, a_max=2.0, j_max=10.0),
        "point_to_point": tr.point_to_point(q0, q1, 2.0, "cubic"),
        "spline natural": tr.spline(TIMES, WAY, "natural"),
        "spline clamped": tr.spline(TIMES, WAY, "clamped", qd0=[0.1, 0.0], qd1=[-0.7, 0.2]),
        "spline quintic": tr.spline(TIMES, WAY, "quintic"),
        "lspb_via": tr.lspb_via(TIMES, WAY, 20.0),
    }


def cartesian_cases():
    return {
        "line": tr.line(T0, T1, 2.0, profile="trapezoidal"),
        "arc": tr.arc(T0, T1, 2.0, via=[0.45, 0.2, 0.6], profile="cubic"),
        "via_poses": tr.via_poses(np.stack([T1, T0, T1]), times=[0.0, 1.0, 2.5], profile="trapezoidal"),
    }


def test_joint_trajectories_return_their_end_state_at_duration():
    cases = joint_cases()
    for name, traj in cases.items():
        big_t = traj.duration
        q, qd, qdd = traj(big_t)
        ql, qdl, qddl = traj(big_t - 1e-9)
        np.testing.assert_allclose(q, ql, atol=1e-8, err_msg=name)
        np.testing.assert_allclose(qd, qdl, atol=1e-7, err_msg=name)
        np.testing.assert_allclose(qdd, qddl, atol=1e-6 * max(1.0, np.abs(qdd).max()), err_msg=name)
        h = traj(big_t + 1e-9)
        np.testing.assert_array_equal(h[1], 0.0, err_msg=name)
        np.testing.assert_array_equal(h[2], 0.0, err_msg=name)
        np.testing.assert_allclose(h[0], q, atol=1e-12, err_msg=name)
    # The given end states (issue 14's examples).
    np.testing.assert_allclose(cases["quintic qd"](10.0)[:2], ([2.0], [1.0]), atol=1e-12)
    np.testing.assert_allclose(cases["quintic qdd"](2.0)[1:], ([0.3, -0.2], [0.5, 0.1]), atol=1e-12)
    np.testing.assert_allclose(cases["cubic qd"](1.5)[1], [0.4, 0.2], atol=1e-12)
    np.testing.assert_allclose(cases["spline clamped"](3.0)[1], [-0.7, 0.2], atol=1e-12)
    # The trapezoid decelerates at A = a_max / |h_max| (normalised) up to T: qdd(T) = -A h.
    h = np.array([0.6, 0.6])
    np.testing.assert_allclose(cases["trapezoidal"](cases["trapezoidal"].duration)[2], -1.0 * h / 0.6, atol=1e-12)
    # The rest-to-rest cubic ends with qdd = -6 h / T^2.
    np.testing.assert_allclose(cases["cubic"](1.5)[2], -6.0 * h / 1.5 ** 2, atol=1e-12)


def test_cartesian_trajectories_return_their_end_state_at_duration():
    for name, traj in cartesian_cases().items():
        big_t = traj.duration
        pose, twist, acc = traj(big_t)
        np.testing.assert_allclose(pose, T1, atol=1e-12, err_msg=name)
        np.testing.assert_allclose(twist, 0.0, atol=1e-12, err_msg=name)
        _, _, acc_left = traj(big_t - 1e-9)
        np.testing.assert_allclose(acc, acc_left, atol=1e-6, err_msg=name)
        assert np.abs(acc).max() > 1e-3, f"{name}: these profiles end decelerating"
        pose_h, twist_h, acc_h = traj(big_t + 1e-9)
        np.testing.assert_array_equal(twist_h, 0.0)
        np.testing.assert_array_equal(acc_h, 0.0)


@pytest.mark.parametrize("family", ["joint", "cartesian"])
def test_every_trajectory_pickles_and_evaluates_identically(family):
    cases = joint_cases() if family == "joint" else cartesian_cases()
    for name, traj in cases.items():
        back = pickle.loads(pickle.dumps(traj))
        assert type(back) is type(traj) and back.duration == traj.duration, name
        ts = np.linspace(-0.1, traj.duration + 0.1, 37)
        for a, b in zip(traj.sample(ts), back.sample(ts)):
            np.testing.assert_array_equal(a, b, err_msg=name)


ZERO_LENGTH_TIMES = np.array([-1.0, 0.0, 1e-9, 0.5, 2.0])


@pytest.mark.parametrize("name", ["cubic", "quintic", "minimum_jerk", "trapezoidal", "double_s", "point_to_point"])
def test_issue20_zero_length_joint_motion_is_a_hold(name):
    """Issue 20 leftover: ``cubic(q0, q0, v_max=...)`` (no duration, zero length) had duration 0 and sampled
    NaN velocities at t = 0 (0 / 0 in the law). A zero-length motion is a hold at q0 at every t, its
    velocity and acceleration exactly 0; an explicit duration of 0 is refused."""
    q0 = np.array([0.3, -1.2, 0.0])
    kw = dict(v_max=1.0, a_max=2.0)
    if name in ("double_s", "point_to_point"):
        kw["j_max"] = 10.0
    traj = getattr(tr, name)(q0, q0.copy(), **kw)
    assert traj.duration == 0.0
    q, qd, qdd = traj.sample(ZERO_LENGTH_TIMES)
    np.testing.assert_array_equal(q, np.tile(q0, (len(ZERO_LENGTH_TIMES), 1)))
    np.testing.assert_array_equal(qd, 0.0)
    np.testing.assert_array_equal(qdd, 0.0)
    for t in ZERO_LENGTH_TIMES:
        q, qd, qdd = traj(t)
        np.testing.assert_array_equal(q, q0)
        np.testing.assert_array_equal(qd, 0.0)
        np.testing.assert_array_equal(qdd, 0.0)
    # (the double-S law refuses a zero-length motion with a duration for its limits, normalised by |q1 - q0|)
    with pytest.raises(armkit.ArmkitError, match="duration" if name != "double_s" else "limits"):
        getattr(tr, name)(q0, q0.copy(), 0.0, **kw)


def test_issue20_zero_length_cartesian_motion_is_a_hold():
    """The Cartesian twin: a line from a pose to itself with no duration holds the pose, zero twist and
    acceleration (it sampled NaN twists at t = 0)."""
    traj = tr.line(T1, T1.copy(), v_max=0.5, a_max=1.0)
    assert traj.duration == 0.0
    for t in ZERO_LENGTH_TIMES:
        pose, twist, acc = traj(t)
        np.testing.assert_allclose(pose, T1, atol=1e-15)
        np.testing.assert_array_equal(twist, 0.0)
        np.testing.assert_array_equal(acc, 0.0)
    with pytest.raises(armkit.ArmkitError, match="duration"):
        tr.line(T1, T1.copy(), 0.0)
