"""pickle / copy of controllers (with their internal state), trajectories and simulation logs: a round
trip continues bit for bit where the original is."""

import copy
import pickle

import numpy as np
import pytest

import armkit
from armkit import control, trajectory


def _drive(ctrl, robot, steps, t0=0.0, seed=0):
    """Calls the controller `steps` times along a fixed pseudo-random state sequence; returns the torques."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(steps):
        q = robot.neutral() + 0.1 * rng.normal(size=robot.nq)
        qd = 0.2 * rng.normal(size=robot.nq)
        out.append(ctrl(t0 + 1e-3 * k, q, qd))
    return np.array(out)


def _controllers(robot):
    q1 = robot.neutral() + 0.2
    traj = trajectory.quintic(robot.neutral(), q1, 1.0)
    return [
        control.PID(robot, kp=100.0, ki=20.0, kd=10.0, reference=q1, anti_windup="clamping", derivative_filter=0.01),
        control.PDGravity(robot, kp=np.full(robot.nq, 50.0), kd=5.0, reference=traj),
        control.ComputedTorque(robot, kp=100.0, kd=20.0, reference=traj),
    ]


@pytest.mark.parametrize("how", ["pickle", "copy", "deepcopy"])
def test_controller_round_trip_keeps_the_internal_state(how):
    robot = armkit.models.load("panda")
    robot.gravity = [0.0, 0.0, -9.7]
    for ctrl in _controllers(robot):
        _drive(ctrl, robot, 50)  # build up state (a PID's integral and filter)
        state = ctrl.get_state()
        twin = {
            "pickle": lambda c: pickle.loads(pickle.dumps(c)),
            "copy": copy.copy,
            "deepcopy": copy.deepcopy,
        }[how](ctrl)
        assert type(twin) is type(ctrl) and twin.name == ctrl.name
        assert np.array_equal(twin.get_state(), state)
        # both continue identically from where the original was
        a = _drive(ctrl, robot, 30, t0=0.05, seed=1)
        b = _drive(twin, robot, 30, t0=0.05, seed=1)
        assert np.array_equal(a, b), ctrl.name
        # and they are independent: resetting one does not touch the other
        before = ctrl.get_state()
        twin.reset()
        assert np.array_equal(ctrl.get_state(), before)


def test_pid_integral_survives_pickling():
    robot = armkit.models.load("iiwa14")
    pid = control.PID(robot, kp=50.0, ki=30.0, kd=5.0, reference=robot.neutral() + 0.3)
    _drive(pid, robot, 100)
    integral = pid.get_state()[: robot.nq]
    assert np.abs(integral).max() > 0
    back = pickle.loads(pickle.dumps(pid))
    assert np.array_equal(back.get_state()[: robot.nq], integral)


def test_trajectories_pickle_and_copy_bit_identically():
    q0, q1 = np.zeros(7), np.linspace(0.1, 0.7, 7)
    ts = np.linspace(0.0, 2.0, 101)
    for traj in [trajectory.quintic(q0, q1, 1.5), trajectory.trapezoidal(q0, q1, v_max=1.0, a_max=2.0)]:
        expected = traj.sample(ts)
        for twin in (pickle.loads(pickle.dumps(traj)), copy.copy(traj), copy.deepcopy(traj)):
            got = twin.sample(ts)
            for a, b in zip(expected, got):
                assert np.array_equal(a, b)


def test_simulation_log_pickles():
    robot = armkit.models.load("panda")
    sim = armkit.Simulation(robot, dt=1e-3, integrator="rk4")
    ctrl = control.PDGravity(robot, kp=50.0, kd=5.0, reference=robot.neutral() + 0.1)
    log = sim.run(0.05, controller=ctrl, q0=robot.neutral())
    back = pickle.loads(pickle.dumps(log))
    assert back.keys() == log.keys()
    for k in log.keys():
        assert np.array_equal(getattr(back, k), getattr(log, k)), k


def test_simulation_refuses_pickling_with_a_clear_error():
    robot = armkit.models.load("planar2r")
    sim = armkit.Simulation(robot)
    with pytest.raises(TypeError):
        pickle.dumps(sim)
