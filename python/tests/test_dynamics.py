"""armkit's dynamics against Pinocchio (RNEA, mass matrix, C qd, g, ABA, Coriolis identities) on the
embedded Panda and UR5, example-robot-data's panda.urdf (fixed joints, a mimic finger) and
ur5_robot.urdf, and a URDF with off-centre, rotated inertials. The identities that need no oracle
(external wrenches as -J^T F, ABA inverts RNEA, Hdot - 2C skew, batching, the settable gravity) are in
test_dynamics_identities.py, which runs without Pinocchio.

Pinocchio treats a URDF mimic joint as an independent joint, so with `G` the coordinate map
(`q_pin = G q + offset`) the reference values are `tau = G^T tau_pin`, `H = G^T H_pin G`.
"""

import os
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import armkit
from conftest import ERD_ROBOTS, OFFCENTRE_URDF, require, skip_or_fail

pin = require("pinocchio")

TOL = 1e-9
HERE = os.path.dirname(os.path.abspath(__file__))
MODELS = os.path.join(HERE, "..", "..", "models")


def cases():
    out = [
        ("embedded_panda", os.path.join(MODELS, "panda.urdf")),
        ("embedded_ur5", os.path.join(MODELS, "ur5.urdf")),
        ("offcentre", None),
    ]
    # example-robot-data's files: a skip without it, a failure when CI is set (Pair)
    out.append(("erd_panda", os.path.join(ERD_ROBOTS, "panda_description", "urdf", "panda.urdf")))
    out.append(("erd_ur5", os.path.join(ERD_ROBOTS, "ur_description", "urdf", "ur5_robot.urdf")))
    return out


class Pair:
    """An armkit robot and the Pinocchio model of the same URDF, with the coordinate map G."""

    def __init__(self, case_id, path):
        if path is None:
            xml = OFFCENTRE_URDF
            self.robot = armkit.Robot.from_urdf(xml)
            self.model = pin.buildModelFromXML(xml)
        else:
            if not os.path.exists(path):
                skip_or_fail(f"{path} not installed")
            with open(path) as f:
                xml = f.read()
            self.robot = armkit.Robot.from_urdf(path)
            self.model = pin.buildModelFromUrdf(path)
        self.data = self.model.createData()
        mimic = {}
        for j in ET.fromstring(xml).iter("joint"):
            m = j.find("mimic")
            if m is not None:
                mimic[j.get("name")] = (m.get("joint"), float(m.get("multiplier", "1")), float(m.get("offset", "0")))
        names = self.robot.joint_names
        nq, npin = self.robot.nq, self.model.nq
        self.g = np.zeros((npin, nq))
        self.offset = np.zeros(npin)
        for jid in range(1, self.model.njoints):
            name = self.model.names[jid]
            iq = self.model.joints[jid].idx_q
            assert self.model.joints[jid].nq == 1, f"{case_id}: only 1-dof joints"
            if name in names:
                self.g[iq, names.index(name)] = 1.0
            else:
                master, mult, off = mimic[name]
                self.g[iq, names.index(master)] = mult
                self.offset[iq] = off
        assert np.allclose(self.g.sum(axis=0) != 0, True), f"{case_id}: every armkit coordinate maps"

    def pin_q(self, q):
        return self.g @ q + self.offset

    def pin_v(self, v):
        return self.g @ v


@pytest.fixture(scope="module", params=cases(), ids=lambda c: c[0])
def pair(request):
    return Pair(*request.param)


def states(robot, n, seed):
    rng = np.random.default_rng(seed)
    q = robot.random_configurations(n, seed=seed)
    qd = rng.uniform(-1.5, 1.5, (n, robot.nq))
    qdd = rng.uniform(-2.0, 2.0, (n, robot.nq))
    return q, qd, qdd


def test_rnea_mass_matrix_gravity_nle_match_pinocchio(pair):
    robot, model, data, g = pair.robot, pair.model, pair.data, pair.g
    q, qd, qdd = states(robot, 8, 1)
    tau = robot.inverse_dynamics(q, qd, qdd)
    h = robot.mass_matrix(q)
    grav = robot.gravity_torques(q)
    nle = robot.nonlinear_effects(q, qd)
    for i in range(len(q)):
        qp, vp, ap = pair.pin_q(q[i]), pair.pin_v(qd[i]), pair.pin_v(qdd[i])
        np.testing.assert_allclose(tau[i], g.T @ pin.rnea(model, data, qp, vp, ap), atol=TOL)
        hp = pin.crba(model, data, qp)
        hp = np.triu(hp) + np.triu(hp, 1).T
        np.testing.assert_allclose(h[i], g.T @ hp @ g, atol=TOL)
        np.testing.assert_allclose(grav[i], g.T @ pin.computeGeneralizedGravity(model, data, qp), atol=TOL)
        np.testing.assert_allclose(nle[i], g.T @ pin.nonLinearEffects(model, data, qp, vp), atol=TOL)


def test_coriolis_and_aba_match_pinocchio(pair):
    robot, model, data, g = pair.robot, pair.model, pair.data, pair.g
    q, qd, _ = states(robot, 6, 2)
    tau = np.random.default_rng(3).uniform(-5, 5, (6, robot.nq))
    c = robot.coriolis_matrix(q, qd)
    qdd = robot.forward_dynamics(q, qd, tau)
    for i in range(len(q)):
        qp, vp = pair.pin_q(q[i]), pair.pin_v(qd[i])
        cp = pin.computeCoriolisMatrix(model, data, qp, vp)
        # C qd against Pinocchio's C (both give the velocity term); C itself where no mimic joint mixes
        np.testing.assert_allclose(c[i] @ qd[i], g.T @ (cp @ vp), atol=TOL)
        np.testing.assert_allclose(c[i], g.T @ cp @ g, atol=TOL)
        if model.nq == robot.nq and np.allclose(g, np.eye(robot.nq)):
            np.testing.assert_allclose(qdd[i], pin.aba(model, data, qp, vp, tau[i]), atol=TOL)
        else:
            hp = pin.crba(model, data, qp)
            hp = np.triu(hp) + np.triu(hp, 1).T
            h = g.T @ hp @ g
            rhs = tau[i] - g.T @ pin.nonLinearEffects(model, data, qp, vp)
            np.testing.assert_allclose(qdd[i], np.linalg.solve(h, rhs), atol=1e-8)


def test_energy_center_of_mass_and_task_space(pair):
    robot = pair.robot
    model, data, g = pair.model, pair.data, pair.g
    q, qd, _ = states(robot, 4, 8)
    for i in range(len(q)):
        qp, vp = pair.pin_q(q[i]), pair.pin_v(qd[i])
        t = robot.kinetic_energy(q[i], qd[i])
        assert isinstance(t, float)
        np.testing.assert_allclose(t, 0.5 * qd[i] @ robot.mass_matrix(q[i]) @ qd[i], atol=1e-10)
        np.testing.assert_allclose(robot.potential_energy(q[i]), pin.computePotentialEnergy(model, data, qp), atol=1e-9)
        np.testing.assert_allclose(robot.center_of_mass(q[i]), pin.centerOfMass(model, data, qp), atol=1e-10)
        jc = pin.jacobianCenterOfMass(model, data, qp)
        np.testing.assert_allclose(robot.center_of_mass_jacobian(q[i]), jc @ g, atol=1e-10)
        # position task: Lambda^-1 = J H^-1 J^T, and J J-bar = I
        lam = robot.task_space_inertia(q[i], rows="position")
        jac = robot.jacobian(q[i])[:3]
        mob = jac @ robot.inverse_mass_matrix(q[i]) @ jac.T
        np.testing.assert_allclose(lam @ mob, np.eye(3), atol=1e-7)
        jbar = robot.dynamically_consistent_inverse(q[i], rows="position")
        np.testing.assert_allclose(jac @ jbar, np.eye(3), atol=1e-7)
    np.testing.assert_allclose(robot.total_mass, sum(i.mass for i in list(model.inertias)[1:]), atol=1e-12)
    assert robot.kinetic_energy(q, qd).shape == (len(q),)
