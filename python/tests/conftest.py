"""Shared fixtures: the robots under test (embedded ones, DH arms, example-robot-data URDFs) and
finite-difference oracles built only from `fk`."""

import importlib
import os
import sys
import sysconfig

import numpy as np
import pytest

import armkit


def in_ci():
    """True when the environment variable CI is set (to anything but "", "0", "false" or "no")."""
    return os.environ.get("CI", "").strip().lower() not in ("", "0", "false", "no")


def require(module):
    """`import module` for a test module or a test: a skip when it is missing on a developer's machine, a
    failure when CI is set (CI installs every test dependency: a missing one must not pass as skipped).
    Use at module level (`pin = require("pinocchio")`) or inside a test."""
    try:
        return importlib.import_module(module)
    except ImportError as e:
        if in_ci():
            pytest.fail(f"{module} is required when CI is set, and it does not import: {e}", pytrace=False)
        pytest.skip(f"{module} is not installed", allow_module_level=True)


def skip_or_fail(reason):
    """A skip on a developer's machine, a failure when CI is set (for missing data files)."""
    if in_ci():
        pytest.fail(f"{reason} (CI is set: every test dependency must be installed)", pytrace=False)
    pytest.skip(reason, allow_module_level=True)


def find_erd_robots():
    """example-robot-data's robots/ folder (under cmeel.prefix in a site-packages directory)."""
    for base in [sysconfig.get_paths()["purelib"], *sys.path]:
        d = os.path.join(base, "cmeel.prefix", "share", "example-robot-data", "robots")
        if os.path.isdir(d):
            return d
    return os.path.join(sysconfig.get_paths()["purelib"], "cmeel.prefix", "share", "example-robot-data", "robots")


ERD_ROBOTS = find_erd_robots()

# Fixed-base arms of example-robot-data: (id, relative path, tip or None). panda and ur5 must load.
ERD_ARMS = [
    ("panda", "panda_description/urdf/panda.urdf", None),
    ("panda_tcp", "panda_description/urdf/panda.urdf", "panda_hand_tcp"),
    ("ur5", "ur_description/urdf/ur5_robot.urdf", None),
    ("ur3", "ur_description/urdf/ur3_robot.urdf", None),
    ("ur10", "ur_description/urdf/ur10_robot.urdf", None),
    ("kinova", "kinova_description/robots/kinova.urdf", None),
    ("xarm7", "xarm_description/urdf/xarm7.urdf", None),
    ("z1", "z1_description/urdf/z1.urdf", None),
    ("so100", "so_arm_description/urdf/so100.urdf", None),
    ("double_pendulum", "double_pendulum_description/urdf/double_pendulum.urdf", None),
    ("talos_left_arm", "talos_data/robots/talos_left_arm.urdf", None),
]
REQUIRED = {"panda", "panda_tcp", "ur5"}


def require_erd():
    """example-robot-data's robots/ folder; a skip without it (a failure when CI is set)."""
    if not os.path.isdir(ERD_ROBOTS):
        skip_or_fail(f"example-robot-data's robots are not at {ERD_ROBOTS}")
    return ERD_ROBOTS


def load_erd(case_id):
    """The armkit robot of an ERD_ARMS entry. Without example-robot-data: a skip, a failure when CI is
    set. An optional arm that this version of example-robot-data lacks, or that armkit does not load, is
    skipped (the required ones fail)."""
    _, rel, tip = next(c for c in ERD_ARMS if c[0] == case_id)
    path = os.path.join(require_erd(), rel)
    if not os.path.exists(path):
        if case_id in REQUIRED:
            pytest.fail(f"example-robot-data file missing: {path}")
        pytest.skip(f"{path} not installed")
    try:
        return armkit.Robot.from_urdf(path, tip=tip), path, tip
    except armkit.ArmkitError as e:
        if case_id in REQUIRED:
            raise
        pytest.skip(f"armkit does not load {rel}: {e}")


# A 4-joint arm whose inertials sit off the link origins and are rotated (rpy), with mixed axes,
# a prismatic joint and a fixed link that carries mass.
OFFCENTRE_URDF = """<?xml version="1.0"?>
<robot name="offcentre">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0.03 -0.02 0.12" rpy="0.3 -0.2 0.7"/><mass value="2.1"/>
    <inertia ixx="0.021" ixy="0.001" ixz="-0.002" iyy="0.018" iyz="0.0015" izz="0.012"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.15 0.01 -0.03" rpy="-0.5 0.4 0.1"/><mass value="1.4"/>
    <inertia ixx="0.004" ixy="0.0003" ixz="0.0" iyy="0.011" iyz="-0.0004" izz="0.010"/></inertial></link>
  <link name="l3"><inertial><origin xyz="-0.02 0.07 0.05" rpy="1.1 0.0 -0.6"/><mass value="0.9"/>
    <inertia ixx="0.003" ixy="0.0" ixz="0.0002" iyy="0.002" iyz="0.0" izz="0.0025"/></inertial></link>
  <link name="l3b"><inertial><origin xyz="0.05 0.0 0.02" rpy="0.2 0.9 0.0"/><mass value="0.35"/>
    <inertia ixx="0.0008" ixy="0.0" ixz="0.0" iyy="0.0006" iyz="0.0" izz="0.0005"/></inertial></link>
  <link name="l4"><inertial><origin xyz="0.0 0.01 0.06" rpy="0.0 -0.3 0.8"/><mass value="0.5"/>
    <inertia ixx="0.0009" ixy="0.0001" ixz="0.0" iyy="0.0011" iyz="0.0" izz="0.0006"/></inertial></link>
  <link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0.2"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="50" velocity="3"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.02 0.0 0.25" rpy="1.5707963267948966 0 0.1"/><axis xyz="0 0.6 0.8"/><limit lower="-2" upper="2" effort="50" velocity="3"/></joint>
  <joint name="j3" type="prismatic"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.3 0.0 0.0" rpy="0 0.3 0"/><axis xyz="1 0 0"/><limit lower="-0.1" upper="0.2" effort="50" velocity="1"/></joint>
  <joint name="j3b" type="fixed"><parent link="l3"/><child link="l3b"/><origin xyz="0.1 0.05 0.0" rpy="0.4 0 0"/></joint>
  <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/>
    <origin xyz="0.05 0.1 0.02" rpy="0 -0.4 0.9"/><axis xyz="-1 0 0"/><limit lower="-3" upper="3" effort="10" velocity="3"/></joint>
  <joint name="jt" type="fixed"><parent link="l4"/><child link="tool"/><origin xyz="0 0 0.1" rpy="0 0 0"/></joint>
</robot>
"""


def planar3r():
    """A planar 3R arm from a DH table (links 0.5, 0.4, 0.3 m)."""
    return armkit.Robot.from_dh(
        [(0.5, 0.0, 0.0, 0.0), (0.4, 0.0, 0.0, 0.0), (0.3, 0.0, 0.0, 0.0)], name="dh_planar3r"
    )


def dh_arms():
    """DH arms covering both conventions, prismatic joints, offsets and limits."""
    puma_like = [
        dict(a=0.0, alpha=np.pi / 2, d=0.67, theta=0.0, lower=-2.8, upper=2.8),
        dict(a=0.43, alpha=0.0, d=0.0, theta=0.1, lower=-2.0, upper=2.0),
        dict(a=0.02, alpha=-np.pi / 2, d=0.15, theta=0.0),
        dict(a=0.0, alpha=np.pi / 2, d=0.43, theta=0.0),
        dict(a=0.0, alpha=-np.pi / 2, d=0.0, theta=0.0),
        dict(a=0.0, alpha=0.0, d=0.06, theta=0.3),
    ]
    scara = [
        dict(a=0.35, alpha=0.0, d=0.4, theta=0.0),
        dict(a=0.3, alpha=np.pi, d=0.0, theta=0.0),
        dict(a=0.0, alpha=0.0, d=0.1, theta=0.0, type="prismatic", lower=0.0, upper=0.3),
        dict(a=0.0, alpha=0.0, d=0.05, theta=0.0),
    ]
    craig = [
        dict(a=0.0, alpha=0.0, d=0.3, theta=0.0),
        dict(a=0.1, alpha=-np.pi / 2, d=0.0, theta=-0.2),
        dict(a=0.45, alpha=0.0, d=0.05, theta=0.0),
        dict(a=0.05, alpha=-np.pi / 2, d=0.4, theta=0.0),
        dict(a=0.0, alpha=np.pi / 2, d=0.0, theta=0.0),
        dict(a=0.0, alpha=-np.pi / 2, d=0.0, theta=0.0, type="prismatic", lower=-0.1, upper=0.1),
    ]
    return [
        armkit.Robot.from_dh(puma_like, name="puma_like"),
        armkit.Robot.from_dh(scara, name="scara"),
        armkit.Robot.from_dh(craig, convention="modified", name="craig_like"),
        planar3r(),
    ]


def embedded_robots():
    return [armkit.models.load(n) for n in armkit.models.names()]


def all_model_robots():
    """Embedded robots and DH arms (no file needed)."""
    return embedded_robots() + dh_arms()


def robot_id(r):
    return r.name


def unskew(s):
    return 0.5 * np.array([s[2, 1] - s[1, 2], s[0, 2] - s[2, 0], s[1, 0] - s[0, 1]])


def fd_jacobian_world(robot, q, frame=None, h=1e-6):
    """[d p / dq; w per unit qd] from central differences of fk (world axes, origin velocity)."""
    jac = np.zeros((6, robot.nq))
    for k in range(robot.nq):
        dq = np.zeros(robot.nq)
        dq[k] = h
        tp, tm = robot.fk(q + dq, frame), robot.fk(q - dq, frame)
        jac[:3, k] = (tp[:3, 3] - tm[:3, 3]) / (2 * h)
        rdot = (tp[:3, :3] - tm[:3, :3]) / (2 * h)
        r = robot.fk(q, frame)[:3, :3]
        jac[3:, k] = unskew(rdot @ r.T)
    return jac


def world_to_reference(jac_world, pose, reference):
    """Re-expresses a world-reference Jacobian (or twist) in 'local' or 'spatial'."""
    r, p = pose[:3, :3], pose[:3, 3]
    lin, ang = jac_world[:3], jac_world[3:]
    if reference == "world":
        return jac_world
    if reference == "local":
        return np.concatenate([r.T @ lin, r.T @ ang])
    # spatial: velocity of the body point at the world origin, v_0 = v_p - w x p = v_p + p x w
    return np.concatenate([lin + np.cross(p, ang.T).T, ang])


@pytest.fixture(scope="session")
def rng():
    return np.random.default_rng(20261213)
