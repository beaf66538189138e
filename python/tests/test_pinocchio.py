"""armkit against Pinocchio on example-robot-data arms: every frame's pose, Jacobian (three references),
Jacobian time derivative, velocity and acceleration agree to 1e-10.

Joints are matched by name. Pinocchio treats a URDF mimic joint (the Panda's second finger) as an
independent joint, so its configuration is built from armkit's: `q_pin[mimic] = mult q[master] + offset`,
and armkit's column of a master coordinate is the sum of Pinocchio's columns of the joints it drives.
Joints armkit locked (off the base-tip chain) are held at armkit's lock value: 0, or the mid-limit when
0 is outside the limits.
"""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from conftest import ERD_ARMS, load_erd, require

pin = require("pinocchio")

TOL = 1e-10
PIN_REF = {
    "world": pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
    "local": pin.ReferenceFrame.LOCAL,
    "spatial": pin.ReferenceFrame.WORLD,
}


def urdf_joints(path):
    """name -> (type, lower, upper, mimic (master, mult, offset) or None), from the URDF itself."""
    joints = {}
    for j in ET.parse(path).getroot().iter("joint"):
        limit = j.find("limit")
        lo = float(limit.get("lower", "-inf")) if limit is not None else -np.inf
        hi = float(limit.get("upper", "inf")) if limit is not None else np.inf
        if j.get("type") == "continuous":
            lo, hi = -np.inf, np.inf
        m = j.find("mimic")
        mimic = None
        if m is not None:
            mimic = (m.get("joint"), float(m.get("multiplier", "1")), float(m.get("offset", "0")))
        joints[j.get("name")] = (j.get("type"), lo, hi, mimic)
    return joints


def lock_value(lo, hi):
    return 0.0 if lo <= 0.0 <= hi else 0.5 * (lo + hi)


class PinMap:
    """Maps armkit coordinates to a full Pinocchio model of the same URDF."""

    def __init__(self, robot, path):
        self.model = pin.buildModelFromUrdf(path)
        self.data = self.model.createData()
        self.robot = robot
        joints = urdf_joints(path)
        coord = {n: k for k, n in enumerate(robot.joint_names)}
        # per Pinocchio joint: (idx_q, nq, idx_v, driver) with driver (k, mult, offset) or ('lock', value)
        self.entries = []
        for jid in range(1, self.model.njoints):
            name = self.model.names[jid]
            jm = self.model.joints[jid]
            _, lo, hi, mimic = joints[name]
            if name in coord:
                driver = (coord[name], 1.0, 0.0)
            elif mimic is not None and mimic[0] in coord:
                driver = (coord[mimic[0]], mimic[1], mimic[2])
            elif mimic is not None:
                _, mlo, mhi, _ = joints[mimic[0]]
                driver = ("lock", mimic[1] * lock_value(mlo, mhi) + mimic[2])
            else:
                driver = ("lock", lock_value(lo, hi))
            self.entries.append((jm.idx_q, jm.nq, jm.idx_v, driver))
        missing = set(robot.joint_names) - set(self.model.names)
        assert not missing, f"coordinates unknown to Pinocchio: {missing}"

    def q(self, q):
        out = np.zeros(self.model.nq)
        for iq, nq, _, d in self.entries:
            t = d[1] if d[0] == "lock" else d[1] * q[d[0]] + d[2]
            if nq == 1:
                out[iq] = t
            else:  # continuous joint: (cos, sin)
                out[iq:iq + 2] = np.cos(t), np.sin(t)
        return out

    def v(self, qd):
        out = np.zeros(self.model.nv)
        for _, _, iv, d in self.entries:
            if d[0] != "lock":
                out[iv] = d[1] * qd[d[0]]
        return out

    def columns(self, jac_pin):
        """armkit's columns from Pinocchio's: a master's column sums those of the joints it drives."""
        out = np.zeros((6, self.robot.nq))
        for _, _, iv, d in self.entries:
            if d[0] != "lock":
                out[:, d[0]] += d[1] * jac_pin[:, iv]
        return out

    def frame_id(self, name):
        fid = self.model.getFrameId(name, pin.FrameType.BODY)
        assert fid < self.model.nframes, f"Pinocchio has no body frame '{name}'"
        return fid


CASES = [c[0] for c in ERD_ARMS]


@pytest.mark.parametrize("case", CASES)
def test_poses_and_jacobians(case):
    robot, path, _ = load_erd(case)
    pm = PinMap(robot, path)
    model, data = pm.model, pm.data
    fids = [pm.frame_id(n) for n in robot.frame_names]
    for q in robot.random_configurations(6, seed=42):
        qp = pm.q(q)
        pin.forwardKinematics(model, data, qp)
        pin.updateFramePlacements(model, data)
        poses = robot.fk_all(q)
        pin.computeJointJacobians(model, data, qp)
        for name, fid, pose in zip(robot.frame_names, fids, poses):
            np.testing.assert_allclose(pose, data.oMf[fid].homogeneous, atol=TOL, err_msg=f"{case} {name}")
            for ref, pref in PIN_REF.items():
                jac = robot.jacobian(q, name, reference=ref)
                jp = pm.columns(pin.getFrameJacobian(model, data, fid, pref))
                np.testing.assert_allclose(jac, jp, atol=TOL, err_msg=f"{case} {name} {ref}")


@pytest.mark.parametrize("case", CASES)
def test_derivatives_velocities_accelerations(case):
    robot, path, _ = load_erd(case)
    pm = PinMap(robot, path)
    model, data = pm.model, pm.data
    rng = np.random.default_rng(5)
    frames = sorted({robot.end_effector, robot.frame_names[len(robot.frame_names) // 2]})
    for q in robot.random_configurations(4, seed=43):
        qd, qdd = rng.normal(size=robot.nq), rng.normal(size=robot.nq)
        qp, vp, ap = pm.q(q), pm.v(qd), pm.v(qdd)
        pin.computeJointJacobiansTimeVariation(model, data, qp, vp)
        pin.forwardKinematics(model, data, qp, vp, ap)
        pin.updateFramePlacements(model, data)
        for name in frames:
            fid = pm.frame_id(name)
            for ref, pref in PIN_REF.items():
                jd = robot.jacobian_dot(q, qd, name, reference=ref)
                # mimic joints move with constant ratios, so the column sums also hold for Jdot
                jdp = pm.columns(pin.getFrameJacobianTimeVariation(model, data, fid, pref))
                np.testing.assert_allclose(jd, jdp, atol=TOL, err_msg=f"{case} {name} {ref} Jdot")
                v = robot.frame_velocity(q, qd, name, reference=ref)
                np.testing.assert_allclose(v, pin.getFrameVelocity(model, data, fid, pref).vector, atol=TOL)
                a = robot.frame_acceleration(q, qd, qdd, name, reference=ref)
                if ref == "world":
                    ap_ = pin.getFrameClassicalAcceleration(model, data, fid, pref).vector
                else:
                    ap_ = pin.getFrameAcceleration(model, data, fid, pref).vector
                np.testing.assert_allclose(a, ap_, atol=TOL, err_msg=f"{case} {name} {ref} acc")


def test_locked_chain_matches_reduced_model():
    """tip='panda_hand_tcp' locks the fingers: the same as Pinocchio's buildReducedModel."""
    robot, path, _ = load_erd("panda_tcp")
    assert robot.nq == 7 and robot.end_effector == "panda_hand_tcp"
    full = pin.buildModelFromUrdf(path)
    locked = [full.getJointId(n) for n in ("panda_finger_joint1", "panda_finger_joint2")]
    reduced = pin.buildReducedModel(full, locked, pin.neutral(full))
    data = reduced.createData()
    assert list(reduced.names)[1:] == robot.joint_names
    fid = reduced.getFrameId("panda_hand_tcp", pin.FrameType.BODY)
    for q in robot.random_configurations(10, seed=3):
        pin.forwardKinematics(reduced, data, q)
        pin.updateFramePlacements(reduced, data)
        np.testing.assert_allclose(robot.fk(q), data.oMf[fid].homogeneous, atol=TOL)
        jp = pin.computeFrameJacobian(reduced, data, q, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(robot.jacobian(q), jp, atol=TOL)
