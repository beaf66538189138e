"""Armature, viscous damping and Coulomb friction set from Python (issue 14): every algorithm that uses the
mass matrix includes the armature, checked against Pinocchio's ``model.armature`` and MuJoCo's
``dof_armature`` on example-robot-data's stock Panda and UR5; the setters are copy-on-write and survive
pickling; ``from_dh`` rows carry them; a robot remembers the URDF file it came from."""

import copy
import os
import pickle
import re

import numpy as np
import pytest

import armkit
from conftest import ERD_ROBOTS, require, require_erd, skip_or_fail

ARMS = {
    "panda": ("panda_description/urdf/panda.urdf", "panda_hand_tcp"),
    "ur5": ("ur_description/urdf/ur5_robot.urdf", None),
}


def erd_path(name):
    path = os.path.join(require_erd(), ARMS[name][0])
    if not os.path.exists(path):
        skip_or_fail(f"example-robot-data file missing: {path}")
    return path


def pin_pair(name, armature):
    """The Pinocchio model of the stock file (Panda: both fingers locked at 0) with `armature` set by joint
    name, and the armkit robot loaded with the same armature as a dict."""
    pin = require("pinocchio")
    path = erd_path(name)
    model = pin.buildModelFromUrdf(path)
    locked = [model.getJointId(n) for n in model.names if "finger" in n]
    if locked:
        model = pin.buildReducedModel(model, locked, pin.neutral(model))
    robot = armkit.Robot.from_urdf(path, tip=ARMS[name][1], armature=armature)
    assert list(robot.joint_names) == list(model.names)[1:]
    model.armature = np.array([armature[n] for n in robot.joint_names])
    return pin, robot, model, model.createData()


@pytest.mark.parametrize("name", ["panda", "ur5"])
def test_armature_dynamics_match_pinocchio(name):
    rng = np.random.default_rng(3)
    names = armkit.Robot.from_urdf(erd_path(name), tip=ARMS[name][1]).joint_names
    armature = {n: float(a) for n, a in zip(names, rng.uniform(0.05, 0.5, len(names)))}
    pin, robot, model, data = pin_pair(name, armature)
    assert np.array_equal(robot.armature, [armature[n] for n in names])
    for q in robot.random_configurations(5, seed=1):
        qd, qdd = rng.uniform(-1, 1, (2, robot.nq))
        h_pin = pin.crba(model, data, q)
        h_pin = np.triu(h_pin) + np.triu(h_pin, 1).T
        h = robot.mass_matrix(q)
        assert np.abs(h - h_pin).max() < 1e-12 * max(1.0, np.abs(h_pin).max())
        tau = robot.inverse_dynamics(q, qd, qdd)
        tau_pin = pin.rnea(model, data, q, qd, qdd)
        assert np.abs(tau - tau_pin).max() < 1e-11 * max(1.0, np.abs(tau_pin).max())
        a = robot.forward_dynamics(q, qd, tau)
        a_pin = pin.aba(model, data, q, qd, tau)
        assert np.abs(a - a_pin).max() < 1e-9 * max(1.0, np.abs(a_pin).max())
        assert np.abs(a - qdd).max() < 1e-9


def test_armature_is_the_diagonal_of_h_and_mujoco_agrees():
    mujoco = require("mujoco")
    from test_sim_mujoco import mujoco_model, prepared_urdf

    xml = prepared_urdf(ARMS["panda"][0])
    bare = armkit.Robot.from_urdf(xml)
    armature = np.linspace(0.1, 0.7, bare.nq)
    robot = armkit.Robot.from_urdf(xml, armature=armature)
    m = mujoco_model(xml, mujoco.mjtIntegrator.mjINT_EULER)
    m.dof_armature[:] = armature
    d = mujoco.MjData(m)
    full = np.zeros((m.nv, m.nv))
    for q in robot.random_configurations(4, seed=2):
        # H(q; A) - H(q; 0) = diag(A), exactly the armature
        assert np.allclose(robot.mass_matrix(q) - bare.mass_matrix(q), np.diag(armature), atol=1e-14, rtol=0)
        d.qpos[:] = q
        mujoco.mj_forward(m, d)
        mujoco.mj_fullM(m, d, full)  # (MuJoCo >= 3.4 signature: model, data, dense output)
        assert np.abs(robot.mass_matrix(q) - full).max() < 1e-10


def test_setters_copy_on_write_and_pickle():
    robot = armkit.models.load("panda")
    before = copy.copy(robot)
    q = robot.random_configurations(1, seed=4)[0]
    h0 = robot.mass_matrix(q)
    robot.armature = 0.2
    robot.damping = {"panda_joint2": 3.0}
    robot.friction = np.arange(7.0)
    assert np.array_equal(robot.armature, np.full(7, 0.2))
    assert np.array_equal(robot.damping, [0, 3.0, 0, 0, 0, 0, 0])
    assert np.array_equal(robot.friction, np.arange(7.0))
    assert np.allclose(robot.mass_matrix(q) - h0, 0.2 * np.eye(7), atol=1e-14, rtol=0)
    # the copy made before keeps its model
    assert np.array_equal(before.armature, np.zeros(7)) and np.array_equal(before.mass_matrix(q), h0)
    back = pickle.loads(pickle.dumps(robot))
    for prop in ("armature", "damping", "friction"):
        assert np.array_equal(getattr(back, prop), getattr(robot, prop))
    assert np.array_equal(back.mass_matrix(q), robot.mass_matrix(q))


def test_bad_values_are_refused():
    robot = armkit.models.load("ur5")
    cases = [
        (lambda: setattr(robot, "armature", -0.1), armkit.ArmkitError, "must be finite and >= 0"),
        (lambda: setattr(robot, "damping", np.zeros(5)), armkit.ShapeError, "damping"),
        (lambda: setattr(robot, "friction", {"nope": 1.0}), armkit.UnknownNameError, "'nope'"),
        (lambda: setattr(robot, "armature", np.full(6, np.nan)), armkit.NonFiniteError, "armature"),
        (lambda: setattr(robot, "armature", 1e400), armkit.NonFiniteError, "armature"),
        (lambda: armkit.Robot.from_dh([dict(a=1.0, armature=-1.0)]), armkit.ModelError, "armature"),
    ]
    for call, cls, text in cases:
        with pytest.raises(armkit.ArmkitError) as info:
            call()
        assert type(info.value) is cls, (text, type(info.value), info.value)
        assert text in str(info.value)
    assert np.array_equal(robot.armature, np.zeros(6))


def test_from_dh_rows_carry_motor_parameters():
    # Robotics-Toolbox style: armature G^2 Jm, damping G^2 B, Coulomb friction |G Tc|
    g, jm, b, tc = 100.0, 2e-4, 1.5e-3, 0.4
    rows = [dict(a=0.3, mass=1.0, com=[-0.15, 0, 0], inertia=[0.01, 0, 0, 0.01, 0, 0.01],
                 armature=g**2 * jm, damping=g**2 * b, friction=abs(g * tc)) for _ in range(2)]
    robot = armkit.Robot.from_dh(rows)
    bare = armkit.Robot.from_dh([{k: v for k, v in r.items() if k not in ("armature", "damping", "friction")}
                                 for r in rows])
    assert np.allclose(robot.armature, g**2 * jm) and np.allclose(robot.damping, g**2 * b)
    assert np.allclose(robot.friction, g * tc)
    q = np.array([0.3, -0.8])
    assert np.allclose(robot.mass_matrix(q) - bare.mass_matrix(q), g**2 * jm * np.eye(2), atol=1e-15, rtol=0)
    back = pickle.loads(pickle.dumps(robot))
    assert np.array_equal(back.armature, robot.armature) and np.array_equal(back.friction, robot.friction)


def test_from_urdf_overrides_the_files_dynamics():
    path = erd_path("ur5")
    stock = armkit.Robot.from_urdf(path)
    robot = armkit.Robot.from_urdf(path, damping=2.5, friction={"elbow_joint": 1.25})
    assert np.array_equal(robot.damping, np.full(6, 2.5))
    expected = stock.friction.copy()
    expected[list(robot.joint_names).index("elbow_joint")] = 1.25
    assert np.array_equal(robot.friction, expected)


def test_robot_remembers_its_urdf_file():
    path = erd_path("ur5")
    robot = armkit.Robot.from_urdf(path)
    assert robot.urdf_path == os.path.abspath(path)
    meshes = re.findall(r'filename="package://([^/"]+)/([^"]+)"', open(path).read())
    assert meshes, "the stock UR5 names its meshes by package://"
    roots = robot.package_roots
    for pkg, rest in meshes:
        assert os.path.isfile(os.path.join(roots[pkg], rest)), (pkg, rest, roots)
    back = pickle.loads(pickle.dumps(robot))
    assert back.urdf_path == robot.urdf_path and back.package_roots == roots
    assert armkit.Robot.from_urdf(open(path).read()).urdf_path is None
    assert armkit.models.load("panda").urdf_path is None and armkit.models.load("panda").package_roots == {}
