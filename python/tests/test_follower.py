"""`armkit.control.TargetFollower` (issue 19, online trajectory generation) inside `Simulation.run`.

The target jumps three times mid-motion, by a schedule and from a Python thread while `run()` is going.
Checked on the logged reference `[q_d, qd_d, qdd_d]` at every 1 ms step: the velocity, acceleration and
jerk limits (jerk as the difference of consecutive accelerations over dt: exact for piecewise-constant
jerk), continuity across each change, tracking bounded, the final state the last target; the re-plan after
the last jump reaches its target when Ruckig (the independent oracle, same start state and limits) says.
"""

import copy
import pickle
import threading

import numpy as np
import pytest

import armkit
from armkit.control import ComputedTorque, TargetFollower
from conftest import require

IDEAL = dict(integrator="rk4", damping=0.0, friction=0.0, limits=False, saturate=False)
DT = 1e-3
V = np.array([1.0, 0.9, 1.2, 1.0, 1.5, 1.5, 2.0])
A = np.array([3.0, 2.5, 3.0, 3.5, 4.0, 4.0, 5.0])
J = np.array([15.0, 12.0, 20.0, 20.0, 30.0, 30.0, 40.0])


@pytest.fixture(scope="module")
def panda():
    return armkit.models.load("panda")


def limits(robot):
    """Per-coordinate limits: the arm's seven joints, then any finger coordinates."""
    n = robot.nq
    pad = lambda x, f: np.concatenate([x, np.full(n - 7, f)])  # noqa: E731
    return pad(V, 0.1), pad(A, 0.5), pad(J, 5.0)


def configs(robot):
    home = robot.neutral().copy()
    home[:7] = [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.7]
    targets = []
    for arm in ([0.8, 0.2, -0.5, -1.4, 0.6, 2.2, 0.0], [-0.6, -0.6, 0.4, -2.4, -0.5, 1.4, 1.2],
                [0.3, 0.1, 0.2, -1.7, 0.3, 2.0, 0.3], [-0.2, -0.1, -0.3, -2.2, 0.1, 1.6, 0.9]):
        q = home.copy()
        q[:7] = arm
        targets.append(q)
    return home, targets


def follower(robot, **kw):
    v, a, j = limits(robot)
    inner = ComputedTorque(robot, kp=400.0, kd=40.0)
    return TargetFollower(robot, inner, v_max=v, a_max=a, j_max=j, **kw)


def check_reference(robot, log):
    """The limits at every step, continuity, and tracking; returns (q_d, qd_d, qdd_d)."""
    n = robot.nq
    v, a, j = limits(robot)
    ref = np.asarray(log.reference)
    q_d, qd_d, qdd_d = ref[:, :n], ref[:, n:2 * n], ref[:, 2 * n:]
    assert np.all(np.abs(qd_d) <= v * (1 + 1e-9))
    assert np.all(np.abs(qdd_d) <= a * (1 + 1e-9))
    jerk = np.diff(qdd_d, axis=0) / DT
    assert np.all(np.abs(jerk) <= j * (1 + 1e-6)), np.max(np.abs(jerk) / j)
    # continuity: consecutive samples within what the limits allow in one step
    assert np.all(np.abs(np.diff(qd_d, axis=0)) <= a * DT * (1 + 1e-6))
    assert np.all(np.abs(np.diff(q_d, axis=0)) <= v * DT * (1 + 1e-6))
    # tracking (computed torque with the exact model, zero-order hold at 1 kHz): measured 1.1e-4 rad
    err = np.abs(np.asarray(log.q) - q_d)
    assert np.max(err) < 1e-3, np.max(err)
    return q_d, qd_d, qdd_d


def ruckig_time(ruckig, start, target, robot):
    n = robot.nq
    v, a, j = limits(robot)
    inp = ruckig.InputParameter(n)
    inp.current_position, inp.current_velocity, inp.current_acceleration = (list(x) for x in start)
    inp.target_position = list(target)
    inp.target_velocity = [0.0] * n
    inp.target_acceleration = [0.0] * n
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = list(v), list(a), list(j)
    traj = ruckig.Trajectory(n)
    assert ruckig.Ruckig(n).calculate(inp, traj) in (ruckig.Result.Working, ruckig.Result.Finished)
    return traj.duration


def test_scheduled_jumps_keep_every_limit_and_end_at_the_last_target(panda):
    ruckig = require("ruckig")
    home, targets = configs(panda)
    jumps = [0.0, 0.5, 1.1, 1.6]
    f = follower(panda, q0=home, schedule=list(zip(jumps, targets)))
    sim = armkit.Simulation(panda, dt=DT, **IDEAL)
    log = sim.run(6.0, controller=f, q0=home)
    q_d, qd_d, qdd_d = check_reference(panda, log)
    assert f.replans == 4
    # every jump is mid-motion: the reference still moves when the next target arrives
    t = np.asarray(log.t)
    for tj in jumps[1:]:
        k = np.searchsorted(t, tj - 1e-9)
        assert np.max(np.abs(qd_d[k - 1])) > 0.05
    assert np.max(np.abs(q_d[-1] - targets[-1])) < 1e-9
    assert np.max(np.abs(qd_d[-1])) < 1e-12 and np.max(np.abs(qdd_d[-1])) < 1e-12
    assert np.max(np.abs(sim.q - targets[-1])) < 1e-12  # measured 9e-15
    # the last re-plan (from the moving reference state) arrives when Ruckig's plan would
    k = np.searchsorted(t, jumps[-1] - 1e-9)
    start = (q_d[k], qd_d[k], qdd_d[k])
    t_ruckig = ruckig_time(ruckig, start, targets[-1], panda)
    arrived = np.all(np.abs(q_d - targets[-1]) < 1e-12, axis=1) & np.all(np.abs(qd_d) < 1e-12, axis=1)
    t_arrive = t[np.argmax(arrived[k:]) + k] - t[k]
    assert t_ruckig - 2 * DT <= t_arrive <= t_ruckig * (1 + 1e-6) + 2 * DT, (t_arrive, t_ruckig)


def test_targets_set_from_a_thread_while_run_is_going(panda):
    home, targets = configs(panda)
    f = follower(panda, q0=home)
    f.set_target(targets[0])
    sim = armkit.Simulation(panda, dt=DT, **IDEAL)
    done = threading.Event()
    posted = []

    def writer():
        # each new target once the loop's clock (read lock-free) has passed its time
        for when, q in zip([0.5, 1.0, 1.5], targets[1:]):
            while not done.is_set() and not (f.time >= when):
                pass
            if done.is_set():
                return
            f.set_target(q)
            posted.append(f.time)

    th = threading.Thread(target=writer)
    th.start()
    try:
        log = sim.run(8.0, controller=f, q0=home)
    finally:
        done.set()
        th.join()
    assert len(posted) == 3 and posted[-1] < 7.0, posted
    q_d, qd_d, _ = check_reference(panda, log)
    assert f.replans == 4 and f.targets_posted == 4
    assert np.max(np.abs(q_d[-1] - targets[-1])) < 1e-9
    assert np.max(np.abs(sim.q - targets[-1])) < 1e-12  # measured 9e-15


def test_pickle_and_copy_continue_identically(panda):
    home, targets = configs(panda)
    f = follower(panda, q0=home, schedule=[(0.0, targets[0]), (0.3, targets[1])])
    sim = armkit.Simulation(panda, dt=DT, **IDEAL)
    sim.run(0.4, controller=f, q0=home)
    g, h = pickle.loads(pickle.dumps(f)), copy.deepcopy(f)
    q, qd = sim.q, sim.qd
    for t in (0.41, 0.7, 1.5):
        tau = f(t, q, qd)
        assert np.array_equal(tau, g(t, q, qd)) and np.array_equal(tau, h(t, q, qd))


def test_bad_inputs_raise_armkit_errors(panda):
    home, _ = configs(panda)
    n = panda.nq
    f = follower(panda, q0=home)
    with pytest.raises(armkit.NonFiniteError):
        f.set_target(np.full(n, np.nan))
    with pytest.raises(armkit.ShapeError):
        f.set_target(np.zeros(n + 1))
    with pytest.raises(armkit.ArmkitError, match="v_max"):
        f.set_target(home, qd=np.full(n, 10.0))
    assert f.targets_posted == 0
    lqr = armkit.control.LQR(panda, reference=home, Q=1.0, R=1.0)
    with pytest.raises(armkit.ArmkitError, match="joint-space reference"):
        TargetFollower(panda, lqr, v_max=1.0, a_max=1.0, j_max=1.0)
    with pytest.raises(armkit.ArmkitError):
        follower(panda, schedule=[(0.0, home, np.full(n, 5.0))])
    with pytest.raises(armkit.ArmkitError):
        TargetFollower(panda, ComputedTorque(panda, kp=1.0, kd=1.0), v_max=1.0, a_max=1.0, j_max=np.inf)
