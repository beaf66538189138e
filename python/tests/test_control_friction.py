"""The controllers' believed model compensates the joint friction it carries (issue 14 item 1): with
``robot.damping = D`` and ``robot.friction = F_c``, the model-based laws add ``D qd + F_c tanh(qd / v_s)``
(``v_s = 0.01``, the simulator's regularised sign) to their torque.

Oracles: Pinocchio's RNEA on example-robot-data's stock UR5 (armature set in both) plus the friction torque
computed here in numpy; the task-space laws' torque difference between the robot with and without friction at
the same state (every other term is identical); and a simulation in which the true model has the same
friction: computed torque tracks as well as on the frictionless robot, and a controller that believes a
frictionless robot (compensation off) tracks much worse."""

import copy
import os

import numpy as np
import pytest

import armkit
from armkit import control
from conftest import require, require_erd, skip_or_fail

V_S = 0.01  # the documented velocity scale of the regularised sign
UR5 = "ur_description/urdf/ur5_robot.urdf"


def ur5_path():
    path = os.path.join(require_erd(), UR5)
    if not os.path.exists(path):
        skip_or_fail(f"example-robot-data file missing: {path}")
    return path


def friction_torque(damping, friction, qd):
    """tau_f = D qd + F_c tanh(qd / v_s), written independently of armkit."""
    return damping * qd + friction * np.tanh(qd / V_S)


@pytest.fixture(scope="module")
def ur5():
    path = ur5_path()
    robot = armkit.Robot.from_urdf(path)
    n = robot.nq
    robot.armature = np.linspace(0.05, 0.3, n)
    robot.damping = np.linspace(3.0, 0.5, n)
    robot.friction = np.linspace(2.0, 0.4, n)
    return robot, path


def states(nq):
    rng = np.random.default_rng(14)
    for _ in range(4):
        q = rng.uniform(-1.5, 1.5, nq)
        # |qd| >= 0.05 on every joint and one joint near rest (where the regularised sign is not +-1)
        qd = rng.choice([-1.0, 1.0], nq) * rng.uniform(0.05, 1.5, nq)
        qd[2] = 0.004
        yield q, qd


def test_computed_torque_and_feed_forward_add_the_friction_of_the_believed_model(ur5):
    pin = require("pinocchio")
    robot, path = ur5
    model = pin.buildModelFromUrdf(path)
    names = [model.names[i] for i in range(1, model.njoints)]
    assert names == list(robot.joint_names)
    model.armature = np.asarray(robot.armature)
    data = model.createData()
    d, f = np.asarray(robot.damping), np.asarray(robot.friction)
    kp, kd = 100.0, 20.0
    for q_d, qd_d in states(robot.nq):
        q = q_d + 0.01
        qd = qd_d - 0.02
        ct = control.ComputedTorque(robot, kp=kp, kd=kd, reference=q_d)
        nu = kp * (q_d - q) + kd * (0.0 - qd)
        expected = pin.rnea(model, data, q, qd, nu) + friction_torque(d, f, qd)
        got = ct(0.0, q, qd)
        assert np.max(np.abs(got - expected)) < 1e-9 * np.max(np.abs(expected))
        # PD + gravity: g(q) + tau_f(qd) + Kp e + Kd e'
        pdg = control.PDGravity(robot, kp=kp, kd=kd, reference=q_d)
        expected = pin.computeGeneralizedGravity(model, data, q) + friction_torque(d, f, qd) + kp * (q_d - q) - kd * qd
        assert np.max(np.abs(pdg(0.0, q, qd) - expected)) < 1e-9 * np.max(np.abs(expected))
    # the feed-forward takes the friction at the reference velocity
    traj = armkit.trajectory.quintic(robot.neutral(), robot.neutral() + 0.6, 2.0, qd0=np.full(robot.nq, 0.3))
    idff = control.InverseDynamicsFeedForward(robot, kp=np.full(robot.nq, 50.0), kd=np.full(robot.nq, 5.0),
                                              reference=traj)
    for t in (0.0, 0.3, 1.1):
        q_d, qd_d, qdd_d = traj(t)
        q, qd = q_d - 0.01, qd_d + 0.03
        expected = (pin.rnea(model, data, q_d, qd_d, qdd_d) + friction_torque(d, f, qd_d) + 50.0 * (q_d - q)
                    + 5.0 * (qd_d - qd))
        assert np.max(np.abs(idff(t, q, qd) - expected)) < 1e-9 * np.max(np.abs(expected))


@pytest.mark.parametrize("law", ["OperationalSpace", "TaskSpacePD", "IKComputedTorque", "Impedance"])
def test_task_space_laws_add_the_friction_of_the_believed_model(ur5, law):
    robot, _ = ur5
    bare = copy.copy(robot)
    bare.damping = 0.0
    bare.friction = 0.0
    d, f = np.asarray(robot.damping), np.asarray(robot.friction)
    for q, qd in states(robot.nq):
        pose = robot.fk(q)
        pose[:3, 3] += [0.01, -0.02, 0.015]
        make = {
            "OperationalSpace": lambda r: control.OperationalSpace(r, kp=100.0, kd=20.0, reference=pose),
            "TaskSpacePD": lambda r: control.TaskSpacePD(r, kp=500.0, kd=50.0, reference=pose),
            "IKComputedTorque": lambda r: control.IKComputedTorque(r, kp=100.0, kd=20.0, reference=pose),
            "Impedance": lambda r: control.Impedance(r, stiffness=np.diag([800.0] * 3 + [40.0] * 3),
                                                     damping=np.diag([60.0] * 3 + [4.0] * 3), reference=pose),
        }[law]
        with_f, without = make(robot)(0.0, q, qd), make(bare)(0.0, q, qd)
        # every other term is the same model's: the difference is exactly the friction torque
        np.testing.assert_allclose(with_f - without, friction_torque(d, f, qd), rtol=1e-9,
                                   atol=1e-9 * np.max(np.abs(with_f)))


def tracking_error(true_robot, believed_robot, traj):
    sim = armkit.Simulation(true_robot, dt=1e-3)
    ct = control.ComputedTorque(believed_robot, kp=100.0, kd=20.0, reference=traj)
    q0, qd0, _ = traj(0.0)
    log = sim.run(traj.duration + 0.5, controller=ct, q0=q0, qd0=qd0)
    return np.max(np.abs(np.asarray(log.error)))


def test_computed_torque_tracks_as_well_with_friction_as_without(ur5):
    robot, _ = ur5
    bare = copy.copy(robot)
    bare.damping = 0.0
    bare.friction = 0.0
    q0 = np.array([0.2, -1.2, 1.1, -1.4, -1.5, 0.3])
    # joint 3 reverses (Coulomb switches sign mid-motion)
    traj = armkit.trajectory.quintic(q0, q0 + np.array([0.6, -0.4, 0.5, 0.7, -0.6, 0.8]), 1.5,
                                     qd0=np.array([0.0, 0.0, -0.5, 0.0, 0.0, 0.0]))
    e_bare = tracking_error(bare, bare, traj)
    e_comp = tracking_error(robot, robot, traj)
    e_off = tracking_error(robot, bare, traj)  # the friction is real but not believed
    assert e_comp <= 2.0 * e_bare + 1e-5, (e_comp, e_bare)
    assert e_off > 20.0 * e_comp, (e_off, e_comp)
