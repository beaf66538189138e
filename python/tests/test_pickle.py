"""pickle, copy.copy, copy.deepcopy and multiprocessing (spawn) on Robot: a round trip gives a robot whose
every result is bit-identical to the original's, with its user frames, end effector and gravity."""

import copy
import multiprocessing as mp
import pickle

import numpy as np
import pytest

import armkit
from conftest import dh_arms


def _offset(x, y, z):
    t = np.eye(4)
    t[:3, 3] = [x, y, z]
    c, s = np.cos(0.3), np.sin(0.3)
    t[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    return t


def _mutated(robot):
    robot.add_frame("tool", robot.end_effector, _offset(0.01, 0.02, 0.1))
    robot.add_frame("tool_tip", "tool", _offset(0.0, 0.0, 0.05))
    robot.end_effector = "tool_tip"
    robot.gravity = [0.3, -0.2, -9.7]
    return robot


def _signature(robot):
    """Every observable of a robot that a round trip must keep, bit for bit."""
    q = robot.random_configurations(20, seed=5)
    rng = np.random.default_rng(6)
    qd, qdd = rng.normal(size=q.shape), rng.normal(size=q.shape)
    return {
        "names": (robot.name, robot.joint_names, robot.frame_names, robot.end_effector),
        "limits": np.concatenate([robot.lower, robot.upper, robot.velocity_limits, robot.effort_limits]),
        "gravity": robot.gravity,
        "fk": robot.fk(q),
        "fk_all": robot.fk_all(q),
        "jac": robot.jacobian(q, reference="local"),
        "tau": robot.inverse_dynamics(q, qd, qdd),
        "H": robot.mass_matrix(q),
        # (a massless chain has a singular H: its forward dynamics raises NonFiniteError)
        "qdd": robot.forward_dynamics(q, qd, qdd) if robot.total_mass > 0 else None,
        "joint_properties": np.concatenate([robot.armature, robot.damping, robot.friction]),
    }


def _assert_identical(a, b):
    assert a.keys() == b.keys()
    for k in a:
        if isinstance(a[k], np.ndarray):
            assert a[k].shape == b[k].shape and np.array_equal(a[k], b[k], equal_nan=True), k
        else:
            assert a[k] == b[k], k


def _urdf_robot():
    xml = """<robot name="two"><link name="base"/>
      <link name="a"><inertial><origin xyz="0.1 0 0"/><mass value="1.5"/>
        <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial></link>
      <link name="b"><inertial><origin xyz="0 0.1 0.05"/><mass value="0.7"/>
        <inertia ixx="0.004" ixy="0.0001" ixz="0" iyy="0.005" iyz="0" izz="0.006"/></inertial></link>
      <link name="tcp"/>
      <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0 0 0.3" rpy="0.1 0 0"/>
        <axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="10" velocity="3"/></joint>
      <joint name="j2" type="prismatic"><parent link="a"/><child link="b"/><origin xyz="0.2 0 0"/>
        <axis xyz="0 1 0"/><limit lower="-0.1" upper="0.4" effort="50" velocity="1"/></joint>
      <joint name="fix" type="fixed"><parent link="b"/><child link="tcp"/><origin xyz="0 0 0.1"/></joint>
    </robot>"""
    return armkit.Robot.from_urdf(xml, tip="tcp")


ROBOTS = [
    ("embedded", lambda: armkit.models.load("panda")),
    ("dh", lambda: dh_arms()[0]),
    ("urdf", _urdf_robot),
    ("urdf_chain", lambda: armkit.Robot.from_urdf(_urdf_robot_xml_chain(), base="a", tip="tcp")),
]


def _urdf_robot_xml_chain():
    return """<robot name="tree"><link name="root"/><link name="a"/><link name="b"/><link name="tcp"/>
      <link name="side"/>
      <joint name="j0" type="revolute"><parent link="root"/><child link="a"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1"/></joint>
      <joint name="j1" type="continuous"><parent link="a"/><child link="b"/><origin xyz="0 0 0.2"/>
        <axis xyz="0 1 0"/></joint>
      <joint name="j2" type="revolute"><parent link="b"/><child link="tcp"/><origin xyz="0.3 0 0"/>
        <axis xyz="1 0 0"/><limit lower="0.2" upper="1"/></joint>
      <joint name="js" type="revolute"><parent link="a"/><child link="side"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1"/></joint>
    </robot>"""


@pytest.mark.parametrize("kind,make", ROBOTS, ids=[r[0] for r in ROBOTS])
@pytest.mark.parametrize("mutate", [False, True], ids=["plain", "mutated"])
def test_pickle_round_trip_is_bit_identical(kind, make, mutate):
    robot = make()
    if mutate:
        _mutated(robot)
    expected = _signature(robot)
    for protocol in (2, pickle.HIGHEST_PROTOCOL):
        back = pickle.loads(pickle.dumps(robot, protocol=protocol))
        assert type(back) is armkit.Robot
        _assert_identical(_signature(back), expected)


@pytest.mark.parametrize("how", [copy.copy, copy.deepcopy])
def test_copies_are_identical_and_independent(how):
    robot = _mutated(armkit.models.load("iiwa14"))
    expected = _signature(robot)
    twin = how(robot)
    _assert_identical(_signature(twin), expected)
    # mutating the copy leaves the original untouched, and the other way round
    twin.gravity = [0.0, 0.0, 0.0]
    twin.add_frame("only_in_twin", "tool", np.eye(4))
    robot.end_effector = "tool"
    assert "only_in_twin" not in robot.frame_names
    assert twin.end_effector == "tool_tip"
    assert np.array_equal(robot.gravity, expected["gravity"])
    after = _signature(robot)
    assert np.array_equal(after["tau"], expected["tau"])  # gravity unchanged in the original
    assert after["names"][3] == "tool" and twin.end_effector == "tool_tip"
    assert not np.array_equal(_signature(twin)["tau"], expected["tau"])


def test_pickle_keeps_mutations_in_order_after_copy():
    robot = _mutated(armkit.models.load("ur5"))
    twin = copy.copy(robot)
    twin.add_frame("extra", "tool_tip", _offset(0.1, 0, 0))
    back = pickle.loads(pickle.dumps(twin))
    assert back.frame_names == twin.frame_names
    q = twin.random_configurations(5, seed=1)
    assert np.array_equal(back.fk(q, frame="extra"), twin.fk(q, frame="extra"))


def test_pickle_format_errors_are_clear():
    robot = armkit.models.load("planar2r")
    fn, (state,) = robot.__reduce__()
    bad = dict(state, format=999)
    with pytest.raises(ValueError, match="newer than this armkit"):
        fn(bad)
    bad = dict(state)
    del bad["frames"]
    with pytest.raises(ValueError, match="missing 'frames'"):
        fn(bad)
    with pytest.raises(ValueError, match="unknown source kind"):
        fn(dict(state, source=("mjcf", "x")))


def _worker_signature(robot):
    # runs in a spawned interpreter: the robot arrived by pickle
    return _signature(robot)


def test_multiprocessing_spawn():
    robot = _mutated(armkit.models.load("panda"))
    expected = _signature(robot)
    ctx = mp.get_context("spawn")
    with ctx.Pool(1) as pool:
        got = pool.apply(_worker_signature, (robot,))
    _assert_identical(got, expected)
