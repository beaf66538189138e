"""Models against independent oracles built from their sources.

- DH robots (both conventions, revolute and prismatic joints, nonzero `theta` offsets, per-row mass,
  centre of mass and inertia in both spellings) against a Pinocchio model assembled by hand from the same
  table: every link frame's pose, and RNEA, CRBA, ABA and g(q) at random states.
- A planar 2R arm from DH rows with point masses against its textbook closed-form M(q) and g(q).
- The embedded Panda against its source, example-robot-data's panda.urdf with the fingers made massless
  (models/README.md), loaded by Pinocchio with the finger joints locked: M(q), g(q), RNEA and the link
  frames at random states; the embedded UR5's tool0 against ur5_robot.urdf's in that file's base frame.

Tolerances: rounding of the two libraries' different operation orders (1e-10 on poses, 1e-9 relative on
torques and inertias)."""

import os
import re

import numpy as np
import pytest

import armkit
from conftest import ERD_ROBOTS, require, skip_or_fail

pin = require("pinocchio")


def rz(t):
    return pin.SE3(pin.utils.rotate("z", t), np.zeros(3))


def rx(t):
    return pin.SE3(pin.utils.rotate("x", t), np.zeros(3))


def tz(d):
    return pin.SE3(np.eye(3), np.array([0.0, 0.0, d]))


def tx(a):
    return pin.SE3(np.eye(3), np.array([a, 0.0, 0.0]))


def inertia_matrix(row):
    i = row.get("inertia", np.zeros(6))
    i = np.asarray(i, dtype=float)
    if i.shape == (3, 3):
        return i
    ixx, ixy, ixz, iyy, iyz, izz = i
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def pin_from_dh(rows, convention):
    """Pinocchio's model of a DH table, joint by joint: standard F_i = F_{i-1} Rz(theta + q) Tz(d) Tx(a)
    Rx(alpha) (joint i moves about z of F_{i-1}); modified (Craig) F_i = F_{i-1} Rx(alpha) Tx(a)
    Rz(theta + q) Tz(d). Body i's inertia (mass, com, inertia about the com, in F_i) is attached through
    the placement of F_i in joint i's frame. Returns the model and the placement of F_i in each joint frame."""
    model = pin.Model()
    parent, placement = 0, pin.SE3.Identity()
    body_in_joint = []
    for row in rows:
        a, alpha, d, theta = (row.get(k, 0.0) for k in ("a", "alpha", "d", "theta"))
        prismatic = row.get("type", "revolute") == "prismatic"
        joint = pin.JointModelPZ() if prismatic else pin.JointModelRZ()
        if convention == "standard":
            joint_placement = placement
            x = rz(theta) * tz(d) * tx(a) * rx(alpha)  # F_i in joint i's frame
        else:
            joint_placement = placement * rx(alpha) * tx(a)
            x = rz(theta) * tz(d)
        jid = model.addJoint(parent, joint, joint_placement, f"j{len(body_in_joint) + 1}")
        if "mass" in row:
            inertia = pin.Inertia(row["mass"], np.asarray(row.get("com", np.zeros(3)), float), inertia_matrix(row))
            model.appendBodyToJoint(jid, inertia, x)
        body_in_joint.append(x)
        parent = jid
        # the next joint hangs off F_i (standard) / is placed from F_i (modified)
        placement = x
    return model, body_in_joint


ROWS_STANDARD = [
    dict(a=0.05, alpha=np.pi / 2, d=0.4, theta=0.3, mass=3.2, com=[0.01, -0.05, 0.02],
         inertia=[0.03, 0.001, -0.002, 0.025, 0.0015, 0.02], lower=-3, upper=3),
    dict(a=0.42, alpha=0.0, d=0.0, theta=-1.1, mass=2.5, com=[-0.2, 0.0, 0.03],
         inertia=np.array([[0.01, 0.0005, 0.0], [0.0005, 0.04, -0.001], [0.0, -0.001, 0.035]]), lower=-2, upper=2),
    dict(a=0.0, alpha=-np.pi / 2, d=0.12, theta=0.0, type="prismatic", lower=-0.1, upper=0.25, mass=1.1,
         com=[0.0, 0.02, -0.05], inertia=[0.004, 0.0, 0.0002, 0.005, 0.0, 0.003]),
    dict(a=0.03, alpha=np.pi / 2, d=0.38, theta=0.7, mass=1.4, com=[0.0, 0.0, -0.1],
         inertia=[0.006, 0.0, 0.0, 0.006, 0.0, 0.002], lower=-3, upper=3),
    dict(a=0.0, alpha=-np.pi / 2, d=0.0, theta=-0.4, mass=0.6, com=[0.0, 0.03, 0.0],
         inertia=[0.001, 0.0, 0.0, 0.0008, 0.0, 0.0009], lower=-2, upper=2),
    dict(a=0.0, alpha=0.0, d=0.09, theta=1.9, mass=0.3, com=[0.0, 0.0, 0.02],
         inertia=[0.0002, 0.0, 0.0, 0.0002, 0.0, 0.0003], lower=-3, upper=3),
]


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_dh_robot_kinematics_and_dynamics_match_pinocchio_built_by_hand(convention):
    robot = armkit.Robot.from_dh(ROWS_STANDARD, convention=convention, name=f"dh_{convention}")
    model, body_in_joint = pin_from_dh(ROWS_STANDARD, convention)
    data = model.createData()
    assert robot.nq == model.nq == len(ROWS_STANDARD)
    np.testing.assert_allclose(robot.total_mass, sum(r["mass"] for r in ROWS_STANDARD), atol=1e-14)
    rng = np.random.default_rng(17)
    q = robot.random_configurations(8, seed=3)
    q[0] = 0.0  # the offsets alone
    for i in range(len(q)):
        qd, qdd = rng.uniform(-1, 1, robot.nq), rng.uniform(-1, 1, robot.nq)
        pin.forwardKinematics(model, data, q[i])
        poses = robot.fk_all(q[i])
        for k in range(robot.nq):
            expect = (data.oMi[k + 1] * body_in_joint[k]).homogeneous
            np.testing.assert_allclose(poses[robot.frame_index(f"link{k + 1}")], expect, atol=1e-12)
        tau = pin.rnea(model, data, q[i], qd, qdd)
        scale = max(1.0, np.abs(tau).max())
        np.testing.assert_allclose(robot.inverse_dynamics(q[i], qd, qdd), tau, atol=1e-10 * scale)
        np.testing.assert_allclose(robot.mass_matrix(q[i]), pin.crba(model, data, q[i]), atol=1e-12)
        np.testing.assert_allclose(robot.gravity_torques(q[i]), pin.computeGeneralizedGravity(model, data, q[i]),
                                   atol=1e-10 * scale)
        np.testing.assert_allclose(robot.forward_dynamics(q[i], qd, tau), pin.aba(model, data, q[i], qd, tau),
                                   atol=1e-9 * max(1.0, np.abs(qdd).max()))


def test_dh_inertia_spellings_agree():
    # 6 numbers in URDF's order (ixx, ixy, ixz, iyy, iyz, izz) = the symmetric 3x3 matrix
    six = [0.03, 0.001, -0.002, 0.025, 0.0015, 0.02]
    mat = inertia_matrix(dict(inertia=six))
    rows6 = [dict(a=0.3, alpha=0.4, d=0.1, theta=0.2, mass=2.0, com=[0.1, 0.02, -0.03], inertia=six),
             dict(a=0.2, alpha=-0.7, d=0.05, theta=-0.5, mass=1.0, com=[0.05, 0.0, 0.0], inertia=six)]
    rows33 = [dict(r, inertia=mat) for r in rows6]
    a, b = armkit.Robot.from_dh(rows6), armkit.Robot.from_dh(rows33)
    q = a.random_configurations(5, seed=1)
    np.testing.assert_array_equal(a.mass_matrix(q), b.mass_matrix(q))
    # the order matters (the test can fail): swapping iyy and izz changes H
    swapped = [dict(r, inertia=[six[0], six[1], six[2], six[5], six[4], six[3]]) for r in rows6]
    assert np.abs(armkit.Robot.from_dh(swapped).mass_matrix(q) - a.mass_matrix(q)).max() > 1e-4


def test_planar_2r_dh_matches_the_closed_form():
    # point masses m1, m2 at the link tips (com = 0 in F_i, the link's distal frame), lengths l1, l2,
    # gravity -9.81 along the base y axis: the plane is the base x-y plane, so rotate gravity there.
    l1, l2, m1, m2, th1, th2 = 0.7, 0.5, 1.3, 0.8, 0.25, -0.4
    rows = [dict(a=l1, alpha=0.0, d=0.0, theta=th1, mass=m1, com=[0, 0, 0], inertia=[0] * 6),
            dict(a=l2, alpha=0.0, d=0.0, theta=th2, mass=m2, com=[0, 0, 0], inertia=[0] * 6)]
    robot = armkit.Robot.from_dh(rows)
    g = 9.81
    robot.gravity = [0.0, -g, 0.0]
    for q in armkit.Robot.from_dh(rows).random_configurations(6, seed=2):
        t1, t2 = q[0] + th1, q[1] + th2  # the theta offsets add to the joint angles
        c2 = np.cos(t2)
        h11 = m1 * l1**2 + m2 * (l1**2 + l2**2 + 2 * l1 * l2 * c2)
        h12 = m2 * (l2**2 + l1 * l2 * c2)
        h22 = m2 * l2**2
        np.testing.assert_allclose(robot.mass_matrix(q), [[h11, h12], [h12, h22]], atol=1e-12)
        g1 = (m1 + m2) * g * l1 * np.cos(t1) + m2 * g * l2 * np.cos(t1 + t2)
        g2 = m2 * g * l2 * np.cos(t1 + t2)
        np.testing.assert_allclose(robot.gravity_torques(q), [g1, g2], atol=1e-12)
        tip = robot.fk(q)[:3, 3]
        np.testing.assert_allclose(tip, [l1 * np.cos(t1) + l2 * np.cos(t1 + t2),
                                         l1 * np.sin(t1) + l2 * np.sin(t1 + t2), 0.0], atol=1e-14)


def massless_fingers(text):
    """panda.urdf with the finger links' masses and inertias set to zero."""
    for link in ("panda_leftfinger", "panda_rightfinger"):
        a = text.index(f'<link name="{link}"')
        b = text.index("</link>", a)
        body = re.sub(r'<mass value="[^"]*"', '<mass value="0"', text[a:b])
        body = re.sub(r'(i[xyz]{2})="[^"]*"', r'\1="0"', body)
        text = text[:a] + body + text[b:]
    return text


def test_embedded_panda_matches_example_robot_data():
    path = os.path.join(ERD_ROBOTS, "panda_description", "urdf", "panda.urdf")
    if not os.path.exists(path):
        skip_or_fail(f"{path} not installed")
    with open(path) as f:
        xml = massless_fingers(f.read())
    full = pin.buildModelFromXML(xml)
    fingers = [full.getJointId(j) for j in ("panda_finger_joint1", "panda_finger_joint2")]
    model = pin.buildReducedModel(full, fingers, pin.neutral(full))
    data = model.createData()
    robot = armkit.models.load("panda")
    assert list(model.names)[1:] == robot.joint_names
    rng = np.random.default_rng(5)
    for q in robot.random_configurations(10, seed=8):
        qd, qdd = rng.uniform(-1, 1, 7), rng.uniform(-1, 1, 7)
        np.testing.assert_allclose(robot.mass_matrix(q), pin.crba(model, data, q), atol=1e-10)
        np.testing.assert_allclose(robot.gravity_torques(q), pin.computeGeneralizedGravity(model, data, q), atol=1e-9)
        np.testing.assert_allclose(robot.inverse_dynamics(q, qd, qdd), pin.rnea(model, data, q, qd, qdd), atol=1e-9)
        pin.framesForwardKinematics(model, data, q)
        poses = robot.fk_all(q)
        for name in robot.frame_names:
            fid = model.getFrameId(name, pin.FrameType.BODY)
            assert fid < model.nframes, name
            np.testing.assert_allclose(poses[robot.frame_index(name)], data.oMf[fid].homogeneous, atol=1e-10,
                                       err_msg=name)


def test_embedded_ur5_matches_example_robot_data():
    # models/README.md: the embedded UR5's tool0 is example-robot-data's ur5_robot.urdf tool0 expressed in
    # that file's `base` frame (REP-103 base, Rz(pi) from base_link): no tool offset
    path = os.path.join(ERD_ROBOTS, "ur_description", "urdf", "ur5_robot.urdf")
    if not os.path.exists(path):
        skip_or_fail(f"{path} not installed")
    erd = armkit.Robot.from_urdf(path)
    robot = armkit.models.load("ur5")
    assert robot.joint_names == erd.joint_names
    q = robot.random_configurations(20, seed=4)
    base_from_tool = np.linalg.inv(erd.fk(q, "base")) @ erd.fk(q, "tool0")
    np.testing.assert_allclose(robot.fk(q), base_from_tool, atol=1e-10)
    # and `base` sits at Rz(pi) from base_link
    np.testing.assert_allclose(np.linalg.inv(erd.fk(q[0], "base_link")) @ erd.fk(q[0], "base"),
                               np.diag([-1.0, -1.0, 1.0, 1.0]), atol=1e-12)
