"""Sharing the control half between threads: a Robot is shared by simulations, batches and mutations;
a Simulation or a controller that is running refuses a second thread with a clear error instead of
blocking or corrupting; trajectories are immutable and evaluate concurrently. Every result equals a
single-threaded run."""

import threading

import numpy as np

import armkit
from armkit import control, trajectory


def _threads(target, n=8):
    errors, barrier = [], threading.Barrier(n)

    def run(t):
        try:
            barrier.wait()
            target(t)
        except BaseException as e:  # reported by the main thread
            errors.append(e)

    ts = [threading.Thread(target=run, args=(t,)) for t in range(n)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    assert not errors, errors[:3]


def test_eight_threads_mix_simulations_batches_and_mutations_on_one_robot():
    robot = armkit.models.load("panda")
    ref = armkit.models.load("panda")
    q0 = robot.neutral() + 0.05
    Q = robot.random_configurations(3000, seed=1)
    Z = np.zeros_like(Q)
    # single-threaded oracles
    sim_ref = armkit.Simulation(ref, dt=1e-3, integrator="rk4")
    expected_log = sim_ref.run(0.2, controller=control.PDGravity(ref, kp=80.0, kd=8.0, reference=q0), q0=q0)
    expected_batch = sim_ref.run_batch(0.05, np.stack([q0, q0 + 0.1, q0 - 0.1]))
    expected_tau = ref.inverse_dynamics(Q, Z, Z)
    expected_fk = ref.fk(Q, frame="panda_link8") if "panda_link8" in ref.frame_names else ref.fk(Q, frame=0)
    fk_frame = "panda_link8" if "panda_link8" in ref.frame_names else 0

    def worker(t):
        for rep in range(3):
            role = t % 4
            if role == 0:
                # each thread its own Simulation and controller, on the shared robot
                sim = armkit.Simulation(robot, dt=1e-3, integrator="rk4")
                ctrl = control.PDGravity(robot, kp=80.0, kd=8.0, reference=q0)
                log = sim.run(0.2, controller=ctrl, q0=q0)
                assert np.array_equal(log.q, expected_log.q) and np.array_equal(log.tau, expected_log.tau)
            elif role == 1:
                sim = armkit.Simulation(robot, dt=1e-3, integrator="rk4")
                b = sim.run_batch(0.05, np.stack([q0, q0 + 0.1, q0 - 0.1]))
                assert np.array_equal(b.q, expected_batch.q)
            elif role == 2:
                assert np.array_equal(robot.inverse_dynamics(Q, Z, Z), expected_tau)
                assert np.array_equal(robot.fk(Q, frame=fk_frame), expected_fk)
            else:
                # mutations that leave the other threads' results unchanged
                robot.add_frame(f"probe_{t}_{rep}", robot.end_effector, np.eye(4))
                robot.end_effector = robot.end_effector

    _threads(worker)
    assert sum(f.startswith("probe_") for f in robot.frame_names) == 2 * 3


RUNNING_HERE = "this Simulation is running in this thread: its own callback cannot call it"
RUNNING_ELSEWHERE = "this Simulation is running in another thread"


def test_a_running_simulation_refuses_its_own_callback_with_the_exact_error():
    robot = armkit.models.load("panda")
    sim = armkit.Simulation(robot, dt=1e-3)
    seen = []

    def law(t, q, qd, sensors):
        for call in (lambda: sim.step(np.zeros(7)), lambda: sim.q, lambda: sim.run(0.01)):
            try:
                call()
                seen.append("accepted")
            except armkit.ArmkitError as e:
                seen.append(str(e))
        return np.zeros(7)

    log = sim.run(0.002, controller=law, q0=robot.neutral())
    assert seen == [RUNNING_HERE] * 6 and len(log) == 2


def test_a_running_simulation_refuses_a_second_thread_with_the_exact_error():
    # the run is parked inside its callback until the second thread has tried: a version that blocks the
    # second thread on the lock instead of refusing never sets `tried` and the run ends without a refusal
    robot = armkit.models.load("panda")
    sim = armkit.Simulation(robot, dt=1e-3)
    inside, tried, seen = threading.Event(), threading.Event(), []

    def law(t, q, qd, sensors):
        if not inside.is_set():
            inside.set()
            tried.wait(20.0)
        return np.zeros(7)

    def second():
        inside.wait(20.0)
        try:
            sim.step(np.zeros(7))
            seen.append("accepted")
        except armkit.ArmkitError as e:
            seen.append(str(e))
        tried.set()

    th = threading.Thread(target=second)
    th.start()
    log = sim.run(0.003, controller=law, q0=robot.neutral())
    th.join()
    assert seen == [RUNNING_ELSEWHERE] and len(log) == 3
    sim.step(np.zeros(7))  # free again afterwards


def test_a_controller_running_in_a_simulation_refuses_direct_calls():
    # called from a wrench function while the simulation runs it
    robot = armkit.models.load("panda")
    ctrl = control.PDGravity(robot, kp=50.0, kd=5.0)
    seen = []

    def wrench(t):
        try:
            ctrl(0.0, robot.neutral(), np.zeros(7))
            seen.append("accepted")
        except armkit.ArmkitError as e:
            seen.append(str(e))
        return np.zeros(6)

    sim = armkit.Simulation(robot, dt=1e-3, disturbances=[armkit.sim.WrenchFunction(None, wrench)])
    log = sim.run(0.002, controller=ctrl, q0=robot.neutral())
    assert len(seen) == 2 and all("in use" in m for m in seen) and len(log) == 2


def test_trajectories_are_shared_read_only():
    traj = trajectory.quintic(np.zeros(7), np.linspace(0.1, 0.7, 7), 2.0)
    ts = np.linspace(0.0, 2.0, 20001)
    expected = traj.sample(ts)

    def worker(t):
        for _ in range(3):
            got = traj.sample(ts)
            assert all(np.array_equal(a, b) for a, b in zip(got, expected))

    _threads(worker)
