"""Many Python threads using the same Robot at once get the same results as one thread."""

import threading

import numpy as np

import armkit
from conftest import dh_arms


def test_concurrent_single_and_batched_calls():
    robot = dh_arms()[0]
    q = robot.random_configurations(3000, seed=11)
    qd = np.random.default_rng(1).normal(size=q.shape)
    expected_fk = robot.fk(q)
    expected_jac = robot.jacobian(q, reference="local")
    expected_v = robot.frame_velocity(q, qd)
    errors = []

    def worker(t):
        try:
            for rep in range(3):
                i0 = (37 * t + rep) % 100
                for i in range(i0, i0 + 60):
                    assert np.array_equal(robot.fk(q[i]), expected_fk[i])
                    assert np.array_equal(robot.jacobian(q[i], reference="local"), expected_jac[i])
                    assert np.array_equal(robot.frame_velocity(q[i], qd[i]), expected_v[i])
                # batched calls release the GIL while other threads make single calls
                assert np.array_equal(robot.fk(q), expected_fk)
                assert np.array_equal(robot.jacobian(q, reference="local"), expected_jac)
        except Exception as e:  # collected and reported by the main thread
            errors.append(e)

    threads = [threading.Thread(target=worker, args=(t,)) for t in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors


def test_errors_in_threads_do_not_poison_the_robot():
    robot = armkit.models.load("planar2r")
    good = robot.fk([0.1, 0.2])
    errors = []

    def worker():
        for _ in range(200):
            try:
                robot.fk([np.nan, 0.0])
            except armkit.ShapeError:
                pass
            if not np.array_equal(robot.fk([0.1, 0.2]), good):
                errors.append("wrong result")

    threads = [threading.Thread(target=worker) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
