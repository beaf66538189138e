"""Shapes, dtypes and batching: every method takes (nq,) or (n, nq) and a batched call equals the
per-configuration calls (to 1e-15; in fact bit for bit)."""

import numpy as np
import pytest

import armkit
from conftest import all_model_robots, robot_id

ROBOTS = all_model_robots()
REFS = ["world", "local", "spatial"]


def methods(robot):
    """(name, call(q, qd, qdd), item shape) for every kinematics method."""
    nq, nf = robot.nq, len(robot.frame_names)
    return [
        ("fk", lambda q, qd, qdd: robot.fk(q), (4, 4)),
        ("fk_frame0", lambda q, qd, qdd: robot.fk(q, frame=0), (4, 4)),
        ("fk_all", lambda q, qd, qdd: robot.fk_all(q), (nf, 4, 4)),
        *[
            (f"jacobian_{r}", lambda q, qd, qdd, r=r: robot.jacobian(q, reference=r), (6, nq))
            for r in REFS
        ],
        *[
            (f"jacobian_dot_{r}", lambda q, qd, qdd, r=r: robot.jacobian_dot(q, qd, reference=r), (6, nq))
            for r in REFS
        ],
        *[
            (f"frame_velocity_{r}", lambda q, qd, qdd, r=r: robot.frame_velocity(q, qd, reference=r), (6,))
            for r in REFS
        ],
        *[
            (
                f"frame_acceleration_{r}",
                lambda q, qd, qdd, r=r: robot.frame_acceleration(q, qd, qdd, reference=r),
                (6,),
            )
            for r in REFS
        ],
        ("analytic_jacobian_rpy", lambda q, qd, qdd: robot.analytic_jacobian(q, euler="rpy"), (6, nq)),
    ]


@pytest.mark.parametrize("robot", ROBOTS, ids=robot_id)
@pytest.mark.parametrize("n", [1, 7, 1500])  # 1500 takes the parallel path
def test_batched_equals_per_call(robot, n, rng):
    q = robot.random_configurations(n, seed=n)
    qd = rng.normal(size=(n, robot.nq))
    qdd = rng.normal(size=(n, robot.nq))
    for name, call, shape in methods(robot):
        batched = call(q, qd, qdd)
        assert batched.shape == (n, *shape), name
        assert batched.dtype == np.float64 and batched.flags.c_contiguous, name
        for i in sorted({0, n // 2, n - 1}):
            single = call(q[i], qd[i], qdd[i])
            assert single.shape == shape, name
            np.testing.assert_allclose(batched[i], single, rtol=0, atol=1e-15, err_msg=name)


@pytest.mark.parametrize("robot", ROBOTS, ids=robot_id)
def test_broadcast_unbatched_arguments(robot, rng):
    q = robot.random_configurations(5, seed=3)
    qd = rng.normal(size=robot.nq)
    both = robot.frame_velocity(q, np.tile(qd, (5, 1)))
    np.testing.assert_array_equal(robot.frame_velocity(q, qd), both)
    q0 = q[0]
    np.testing.assert_array_equal(robot.jacobian_dot(q0, np.tile(qd, (5, 1)))[2], robot.jacobian_dot(q0, qd))


def test_array_likes_and_dtypes():
    robot = armkit.models.load("planar2r")
    ref = robot.fk(np.array([0.25, -0.5]))
    for q in ([0.25, -0.5], (0.25, -0.5), np.array([0.25, -0.5], dtype=np.float32),
              np.array([[0.0, 0.25], [-0.5, 0.0]])[[0, 1], [1, 0]]):
        np.testing.assert_allclose(robot.fk(q), ref, atol=1e-7)
    # non-contiguous and integer inputs are converted
    qs = np.array([[0.25, 9.0, -0.5, 9.0]] * 3)[:, ::2]
    np.testing.assert_array_equal(robot.fk(qs)[1], ref)
    assert robot.fk(np.array([1, 2])).dtype == np.float64
    assert robot.fk(np.zeros((0, 2))).shape == (0, 4, 4)


def test_outputs_are_fresh_arrays():
    robot = armkit.models.load("planar2r")
    a = robot.fk([0.1, 0.2])
    b = robot.fk([0.1, 0.2])
    a[0, 0] = 42.0
    assert b[0, 0] != 42.0


@pytest.mark.parametrize("robot", ROBOTS, ids=robot_id)
def test_properties(robot):
    nq = robot.nq
    for arr in (robot.lower, robot.upper, robot.velocity_limits, robot.effort_limits, robot.neutral()):
        assert arr.shape == (nq,) and arr.dtype == np.float64
    assert len(robot.joint_names) == nq
    assert robot.end_effector in robot.frame_names
    assert robot.frame_index(robot.end_effector) == robot.frame_names.index(robot.end_effector)
    assert np.all(robot.lower <= robot.neutral()) and np.all(robot.neutral() <= robot.upper)
    assert robot.name in repr(robot) and f"nq={nq}" in repr(robot)


@pytest.mark.parametrize("robot", ROBOTS, ids=robot_id)
def test_random_configurations_within_limits(robot):
    q = robot.random_configurations(2000, seed=7)
    assert q.shape == (2000, robot.nq)
    lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    hi = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    assert np.all(q >= lo) and np.all(q <= hi)
    np.testing.assert_array_equal(q, robot.random_configurations(2000, seed=7))
    assert not np.array_equal(q, robot.random_configurations(2000, seed=8))
    # spread over the range, not stuck in a corner
    assert np.all(q.max(axis=0) - q.min(axis=0) > 0.9 * (hi - lo))


def test_frame_argument_forms():
    robot = armkit.models.load("planar2r")
    q = [0.3, 0.4]
    by_default = robot.fk(q)
    np.testing.assert_array_equal(robot.fk(q, frame="tool"), by_default)
    np.testing.assert_array_equal(robot.fk(q, frame=robot.frame_index("tool")), by_default)
    np.testing.assert_array_equal(robot.fk(q, frame=-1), robot.fk(q, frame=len(robot.frame_names) - 1))
    np.testing.assert_array_equal(robot.fk_all(q)[robot.frame_index("link1")], robot.fk(q, "link1"))


def test_end_effector_and_add_frame():
    robot = armkit.models.load("planar2r")
    q = np.array([0.3, -1.1])
    offset = np.eye(4)
    offset[:3, 3] = [0.1, 0.2, 0.0]
    index = robot.add_frame("pen", "tool", offset)
    assert robot.frame_names[index] == "pen"
    np.testing.assert_allclose(robot.fk(q, "pen"), robot.fk(q, "tool") @ offset, atol=1e-14)
    robot.end_effector = "pen"
    assert robot.end_effector == "pen"
    np.testing.assert_array_equal(robot.fk(q), robot.fk(q, "pen"))
    assert robot.fk_all(q).shape == (len(robot.frame_names), 4, 4)
