"""Threads share one Robot: batches (GIL released), single calls and mutations (add_frame, end_effector,
gravity) at the same time raise nothing and give, call by call, exactly what a single-threaded run gives
on one of the model versions the robot went through (a batch runs entirely on the model it started
with)."""

import threading

import numpy as np
import pytest

import armkit

N_THREADS = 8


def _run_threads(target, n=N_THREADS):
    errors = []
    barrier = threading.Barrier(n)

    def wrapped(t):
        try:
            barrier.wait()
            target(t)
        except BaseException as e:  # collected and reported by the main thread
            errors.append(e)

    threads = [threading.Thread(target=wrapped, args=(t,)) for t in range(n)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert not errors, errors[:3]


def _matches_one(x, candidates):
    return any(np.array_equal(x, c) for c in candidates)


def test_mutations_during_batches_are_safe_and_results_exact():
    robot = armkit.models.load("panda")
    q = robot.random_configurations(4000, seed=3)
    rng = np.random.default_rng(4)
    qd = rng.normal(size=q.shape)
    qdd = rng.normal(size=q.shape)
    tip, hand = robot.end_effector, robot.frame_names[-2]
    g0, g1 = robot.gravity.copy(), np.array([0.0, 0.0, -1.62])

    # single-threaded oracles, on a separate robot, for every model version the test produces
    ref = armkit.models.load("panda")
    fk_tip, fk_hand = ref.fk(q, frame=tip), ref.fk(q, frame=hand)
    jac_tip = ref.jacobian(q, frame=tip)
    tau = {}
    for name, g in (("g0", g0), ("g1", g1)):
        ref.gravity = g
        tau[name] = ref.inverse_dynamics(q, qd, qdd)
    mass = ref.mass_matrix(q[:200])
    t_offset = np.eye(4)
    t_offset[:3, 3] = [0.0, 0.0, 0.1]
    ref.add_frame("probe", tip, t_offset)
    fk_probe = ref.fk(q, frame="probe")

    added = []
    lock = threading.Lock()

    def worker(t):
        role = t % 4
        for rep in range(6):
            i = (97 * t + 13 * rep) % len(q)
            if role == 0:
                # batches on explicit frames: independent of every mutation
                assert np.array_equal(robot.fk(q, frame=tip), fk_tip)
                assert np.array_equal(robot.jacobian(q, frame=tip), jac_tip)
                assert np.array_equal(robot.mass_matrix(q[:200]), mass)
            elif role == 1:
                # a whole batch sees one gravity: equal to one oracle in full, never a mix
                assert _matches_one(robot.inverse_dynamics(q, qd, qdd), list(tau.values()))
                # the default frame is one of the two end effectors, for the whole batch
                assert _matches_one(robot.fk(q), [fk_tip, fk_hand])
            elif role == 2:
                # mutations while the others run
                robot.gravity = g1 if rep % 2 == 0 else g0
                robot.end_effector = hand if rep % 2 == 0 else tip
                name = f"user_{t}_{rep}"
                robot.add_frame(name, tip, t_offset)
                with lock:
                    added.append(name)
            else:
                # single calls with the GIL held, in between
                for k in range(i, i + 50):
                    k %= len(q)
                    assert np.array_equal(robot.fk(q[k], frame=tip), fk_tip[k])
                    assert _matches_one(robot.inverse_dynamics(q[k], qd[k], qdd[k]), [tau["g0"][k], tau["g1"][k]])
                with lock:
                    names = list(added)
                for name in names:
                    assert np.array_equal(robot.fk(q[i], frame=name), fk_probe[i])

    _run_threads(worker)
    # every added frame landed (no mutation lost to a concurrent one), in a consistent frame table
    frames = robot.frame_names
    assert sorted(added) == sorted(f for f in frames if f.startswith("user_"))
    assert len(set(frames)) == len(frames)
    for name in added:
        assert np.array_equal(robot.fk(q, frame=name), fk_probe)


def test_concurrent_add_frame_same_name_one_wins():
    robot = armkit.models.load("planar2r")
    wins = []

    def worker(t):
        try:
            robot.add_frame("shared", robot.end_effector, np.eye(4))
            wins.append(t)
        except armkit.ModelError as e:
            assert "exists" in str(e)

    _run_threads(worker)
    assert len(wins) == 1
    assert robot.frame_names.count("shared") == 1


def test_mutation_does_not_change_a_running_batch_model():
    # a long batch started before a gravity change returns the old gravity's torques for every row
    robot = armkit.models.load("iiwa14")
    q = robot.random_configurations(200_000, seed=1)
    zeros = np.zeros_like(q)
    expected_old = armkit.models.load("iiwa14").gravity_torques(q)
    started = threading.Event()
    out = {}

    def batch():
        started.set()
        out["tau"] = robot.gravity_torques(q)

    th = threading.Thread(target=batch)
    th.start()
    started.wait()
    robot.gravity = [0.0, 0.0, -1.0]
    th.join()
    new = robot.gravity_torques(q[:10])
    other = armkit.models.load("iiwa14")
    other.gravity = [0.0, 0.0, -1.0]
    assert np.array_equal(new, other.gravity_torques(q[:10]))
    # either the batch started on the old model (usual) or, if the mutation won the race, on the new one
    assert _matches_one(out["tau"], [expected_old, other.gravity_torques(q)])
    assert np.array_equal(robot.inverse_dynamics(q[:5], zeros[:5], zeros[:5]), new[:5])


@pytest.mark.parametrize("threads", [1, 2])
def test_set_num_threads_during_batches(threads):
    robot = armkit.models.load("ur5")
    q = robot.random_configurations(3000, seed=2)
    expected = robot.jacobian(q)

    def worker(t):
        for _ in range(4):
            if t == 0:
                armkit.set_num_threads(threads)
            assert np.array_equal(robot.jacobian(q), expected)

    try:
        _run_threads(worker, n=4)
    finally:
        armkit.set_num_threads(0)
