"""Python threads sharing ONE Robot get what a serial run gets.

- single calls from many threads at once, every family (kinematics, dynamics, redundancy, statics, IK),
  with the interpreter switching threads every microsecond so that calls interleave as densely as the
  GIL allows; `ik` releases the GIL inside the call, so single IK solves truly overlap each other and the
  other single calls;
- concurrent batches: several threads run large batched calls on the same Robot at once (each releases
  the GIL and shares the thread pool), mixed with single calls that run while the batches are in flight;
- the thread count changes the pool, not the results (set_num_threads);
- errors raised in threads leave the Robot usable.

Every expected value comes from a serial run made before the threads start. (A single call that is not
`ik` holds the GIL for its whole duration, so two such calls never run at the same instant: the robot's
scratch Data is used by one of them at a time.)"""

import sys
import threading

import numpy as np
import pytest

import armkit
from conftest import dh_arms


@pytest.fixture
def dense_switching():
    before = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    yield
    sys.setswitchinterval(before)


def run_threads(n, target):
    errors = []

    def wrap(t):
        try:
            target(t)
        except Exception as e:  # collected and reported by the main thread
            errors.append(e)

    threads = [threading.Thread(target=wrap, args=(t,)) for t in range(n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors


def single_calls(robot):
    """name -> f(q, qd, v): one single call of each family."""
    return {
        "fk": lambda q, qd, v: robot.fk(q),
        "jacobian_local": lambda q, qd, v: robot.jacobian(q, reference="local"),
        "frame_velocity": lambda q, qd, v: robot.frame_velocity(q, qd),
        "rnea": lambda q, qd, v: robot.inverse_dynamics(q, qd, qd),
        "mass_matrix": lambda q, qd, v: robot.mass_matrix(q),
        "aba": lambda q, qd, v: robot.forward_dynamics(q, qd, qd),
        "coriolis": lambda q, qd, v: robot.coriolis_matrix(q, qd),
        "diff_ik": lambda q, qd, v: robot.diff_ik(q, v, nullspace="joint_limits"),
        "manipulability": lambda q, qd, v: robot.manipulability(q),
        "singular_values": lambda q, qd, v: robot.singular_values(q),
        "torques_from_wrench": lambda q, qd, v: robot.joint_torques_from_wrench(q, v),
    }


@pytest.mark.parametrize("name", ["panda", "puma_like"])
def test_single_calls_on_one_robot_from_many_threads(name, dense_switching):
    robot = armkit.models.load(name) if name == "panda" else dh_arms()[0]
    if robot.total_mass == 0.0:
        # a massless arm has a singular H: its forward dynamics is a NonFiniteError without armature
        robot.armature = 0.05
    rng = np.random.default_rng(1)
    n = 120
    q = robot.random_configurations(n, seed=11)
    qd = rng.normal(size=q.shape)
    v = rng.uniform(-1, 1, (n, 6))
    calls = single_calls(robot)
    expected = {k: [f(q[i], qd[i], v[i]) for i in range(n)] for k, f in calls.items()}

    def worker(t):
        order = np.random.default_rng(t).permutation(n)
        for i in order:
            for k, f in calls.items():
                np.testing.assert_array_equal(f(q[i], qd[i], v[i]), expected[k][i], err_msg=f"{k} item {i}")

    run_threads(8, worker)


def test_single_ik_solves_overlap_and_match_serial(dense_switching):
    # ik releases the GIL for the solve: these calls run truly at once, and fk single calls on the same
    # robot run between and during them. No time budget binds, so each result depends on its inputs only.
    robot = armkit.models.load("ur5")
    n = 40
    targets = robot.fk(robot.random_configurations(n, seed=5))
    seeds = robot.random_configurations(n, seed=6)
    opts = dict(max_time=60.0, position_tolerance=1e-9, rotation_tolerance=1e-9)
    expected = [robot.ik(targets[i], seed=seeds[i], rng_seed=i, **opts).q for i in range(n)]
    fk_expected = robot.fk(seeds)

    def worker(t):
        for i in range(t % 4, n, 2):
            res = robot.ik(targets[i], seed=seeds[i], rng_seed=i, **opts)
            np.testing.assert_array_equal(res.q, expected[i])
            np.testing.assert_array_equal(robot.fk(seeds[i]), fk_expected[i])

    run_threads(6, worker)


def test_concurrent_batches_and_single_calls_on_one_robot(dense_switching):
    robot = dh_arms()[0]
    q = robot.random_configurations(3000, seed=11)
    qd = np.random.default_rng(1).normal(size=q.shape)
    expected = {
        "fk": robot.fk(q),
        "jac": robot.jacobian(q, reference="local"),
        "rnea": robot.inverse_dynamics(q, qd, qd),
        "h": robot.mass_matrix(q),
        "sv": robot.singular_values(q),
        "v": robot.frame_velocity(q, qd),
    }

    def worker(t):
        for rep in range(2):
            if t % 2 == 0:
                # batched calls: the GIL is released, the pool shared with the other batching threads
                np.testing.assert_array_equal(robot.fk(q), expected["fk"])
                np.testing.assert_array_equal(robot.jacobian(q, reference="local"), expected["jac"])
                np.testing.assert_array_equal(robot.inverse_dynamics(q, qd, qd), expected["rnea"])
                np.testing.assert_array_equal(robot.mass_matrix(q), expected["h"])
                np.testing.assert_array_equal(robot.singular_values(q), expected["sv"])
            else:
                # single calls while the batches are in flight
                i0 = (37 * t + rep) % 1000
                for i in range(i0, i0 + 200):
                    np.testing.assert_array_equal(robot.fk(q[i]), expected["fk"][i])
                    np.testing.assert_array_equal(robot.frame_velocity(q[i], qd[i]), expected["v"][i])
                    np.testing.assert_array_equal(robot.mass_matrix(q[i]), expected["h"][i])

    run_threads(8, worker)


def test_set_num_threads_changes_the_pool_not_the_results():
    robot = armkit.models.load("ur5")
    q = robot.random_configurations(2000, seed=3)
    qd = np.random.default_rng(4).uniform(-1, 1, size=q.shape)
    expected = robot.inverse_dynamics(q, qd, qd)
    expected_h = robot.mass_matrix(q)
    expected_m = robot.manipulability(q)
    targets = robot.fk(q[:40])
    # no wall-clock budget binds (max_time), so restarts, hence results, depend only on the seeds
    ik_expected = robot.ik_batch(targets, max_time=60.0)["q"]
    before = armkit.get_num_threads()
    try:
        for n in (1, 2, 3):
            armkit.set_num_threads(n)
            assert armkit.get_num_threads() == n
            assert np.array_equal(robot.inverse_dynamics(q, qd, qd), expected)
            assert np.array_equal(robot.mass_matrix(q), expected_h)
            assert np.array_equal(robot.manipulability(q), expected_m)
            assert np.array_equal(robot.ik_batch(targets, max_time=60.0)["q"], ik_expected)
    finally:
        armkit.set_num_threads(0)
    assert armkit.get_num_threads() == before


def test_errors_in_threads_do_not_poison_the_robot():
    robot = armkit.models.load("planar2r")
    good = robot.fk([0.1, 0.2])
    bad_batch = np.zeros((600, 2))
    bad_batch[333, 1] = np.nan

    def worker(t):
        for _ in range(100):
            with pytest.raises(armkit.NonFiniteError):
                robot.fk([np.nan, 0.0])
            with pytest.raises(armkit.NonFiniteError, match="non-finite"):
                robot.jacobian(bad_batch)
            assert np.array_equal(robot.fk([0.1, 0.2]), good)

    run_threads(4, worker)
