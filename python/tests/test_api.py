"""Constructors and the models registry: from_urdf (text or path, base/tip), from_dh, models.load."""

import pathlib

import numpy as np
import pytest

import armkit
from conftest import ERD_ROBOTS, skip_or_fail

TWO_LINKS = """
  <robot name="two">
    <link name="base"/><link name="arm"/><link name="tool"/>
    <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
      <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="5" velocity="2"/></joint>
    <joint name="j2" type="fixed"><parent link="arm"/><child link="tool"/>
      <origin xyz="0.5 0 0"/></joint>
  </robot>"""


def test_from_urdf_text_and_path(tmp_path):
    robot = armkit.Robot.from_urdf(TWO_LINKS)  # leading whitespace before '<'
    assert robot.name == "two" and robot.nq == 1 and robot.joint_names == ["j1"]
    assert set(robot.frame_names) == {"base", "arm", "tool"}
    np.testing.assert_array_equal(robot.lower, [-1.0])
    np.testing.assert_array_equal(robot.effort_limits, [5.0])
    np.testing.assert_allclose(robot.fk([np.pi / 2], "tool")[:3, 3], [0, 0.5, 0], atol=1e-15)
    path = tmp_path / "two.urdf"
    path.write_text(TWO_LINKS)
    for arg in (str(path), path):
        np.testing.assert_array_equal(armkit.Robot.from_urdf(arg).fk([0.3], "tool"), robot.fk([0.3], "tool"))


def test_from_urdf_chain():
    path = pathlib.Path(ERD_ROBOTS) / "panda_description" / "urdf" / "panda.urdf"
    if not path.exists():
        skip_or_fail("example-robot-data not installed")
    full = armkit.Robot.from_urdf(path)
    arm = armkit.Robot.from_urdf(path, tip="panda_hand_tcp")
    assert full.nq == 8 and arm.nq == 7 and arm.end_effector == "panda_hand_tcp"
    q = arm.random_configurations(3, seed=1)
    q_full = np.hstack([q, np.zeros((3, 1))])  # the finger coordinate at its lock value 0
    np.testing.assert_allclose(arm.fk(q), full.fk(q_full, "panda_hand_tcp"), atol=1e-14)
    upper = armkit.Robot.from_urdf(path, base="panda_link4", tip="panda_hand_tcp")
    assert upper.joint_names == [f"panda_joint{i}" for i in range(5, 8)]


def test_models_registry():
    names = armkit.models.names()
    assert {"panda", "ur5", "planar2r"} <= set(names)
    for name in names:
        robot = armkit.models.load(name)
        assert robot.nq >= 2 and robot.fk(robot.neutral()).shape == (4, 4)
    assert armkit.models.load("panda").nq == 7


def test_from_dh_dict_rows_with_inertia():
    rows = [
        dict(a=0.3, alpha=0.0, d=0.1, theta=0.0, lower=-2, upper=2, velocity=1.0, effort=10.0,
             mass=2.0, com=[0.15, 0, 0], inertia=[[0.01, 0, 0], [0, 0.02, 0], [0, 0, 0.02]]),
        dict(a=0.2, mass=1.0, com=[0.1, 0, 0], inertia=[0.01, 0, 0, 0.01, 0, 0.01]),
    ]
    robot = armkit.Robot.from_dh(rows, name="two_dh")
    assert robot.name == "two_dh" and robot.joint_names == ["joint1", "joint2"]
    assert robot.frame_names[-1] == "link2" and robot.end_effector == "link2"
    np.testing.assert_array_equal(robot.lower, [-2.0, -np.inf])
    np.testing.assert_allclose(robot.fk([0.0, 0.0])[:3, 3], [0.5, 0.0, 0.1], atol=1e-15)


def test_from_dh_accepts_a_numpy_table():
    table = np.array([[0.5, 0.0, 0.0, 0.0], [0.4, 0.0, 0.0, 0.0]])
    robot = armkit.Robot.from_dh(table)
    np.testing.assert_allclose(robot.fk([0.0, 0.0])[:3, 3], [0.9, 0.0, 0.0], atol=1e-15)
    modified = armkit.Robot.from_dh(table, convention="modified")
    assert modified.nq == 2
