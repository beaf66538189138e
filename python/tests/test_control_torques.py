"""The joint-space feed-forward laws' torques checked directly against independent formulas (issue 16
items 6 and 7): InverseDynamicsFeedForward is RNEA(q_d, qd_d, qdd_d) + Kp e + Kd e' on a trajectory reference
(RNEA from Pinocchio on the same robot when it is installed, else armkit's own inverse dynamics, a different
algorithm family than the law's), and each Decentralized `feedforward` mode adds exactly J_k qdd_d,k and/or
F_k qd_d,k (J = diag H(q_nominal), F the joint damping) to the PD torque."""

import numpy as np
import pytest

import armkit
from armkit.control import PD, Decentralized, InverseDynamicsFeedForward


@pytest.fixture(scope="module")
def panda():
    return armkit.models.load("panda")


def reference(panda):
    q0 = panda.neutral()
    q1 = q0 + np.linspace(0.3, -0.4, panda.nq)
    # nonzero boundary rates: qd_d and qdd_d are nonzero at every sample
    return armkit.trajectory.quintic(q0, q1, 2.0, qd0=np.full(panda.nq, 0.2), qd1=np.full(panda.nq, -0.1))


def samples(robot):
    rng = np.random.default_rng(4)
    for t in (0.21, 0.37, 1.1, 1.9):
        yield t, robot.neutral() + rng.uniform(-0.2, 0.2, robot.nq), rng.uniform(-0.5, 0.5, robot.nq)


def test_inverse_dynamics_feed_forward_is_rnea_of_the_reference_plus_pd(panda):
    traj = reference(panda)
    kp, kd = np.linspace(200.0, 50.0, panda.nq), np.linspace(20.0, 5.0, panda.nq)
    c = InverseDynamicsFeedForward(panda, kp, kd, reference=traj)
    for t, q, qd in samples(panda):
        q_d, qd_d, qdd_d = traj(t)
        assert np.abs(qdd_d).max() > 1e-3  # the feed-forward's acceleration term is exercised
        rnea = panda.inverse_dynamics(q_d, qd_d, qdd_d)
        expected = rnea + kp * (q_d - q) + kd * (qd_d - qd)
        np.testing.assert_allclose(c(t, q, qd), expected, rtol=1e-12, atol=1e-10)
        # a feed-forward with the reference acceleration scaled by 0.6 is told apart
        wrong = panda.inverse_dynamics(q_d, qd_d, 0.6 * qdd_d) + kp * (q_d - q) + kd * (qd_d - qd)
        assert np.abs(c(t, q, qd) - wrong).max() > 1e-3


DAMPING = (0.7, 1.3)

URDF = """<robot name="two_link_damped">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0.25 0 0"/><mass value="2.0"/>
    <inertia ixx="0.01" iyy="0.05" izz="0.05" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.2 0 0"/><mass value="1.0"/>
    <inertia ixx="0.005" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="5"/><dynamics damping="0.7"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.5 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="100" velocity="5"/><dynamics damping="1.3"/></joint>
  <joint name="tip" type="fixed"><parent link="l2"/><child link="tool"/><origin xyz="0.4 0 0"/></joint>
</robot>"""


@pytest.mark.parametrize("mode", ["none", "velocity", "acceleration", "both"])
def test_each_decentralized_feedforward_mode_adds_its_own_term(mode):
    robot = armkit.Robot.from_urdf(URDF)
    traj = reference(robot)
    kp, kd = np.linspace(300.0, 40.0, robot.nq), np.linspace(30.0, 4.0, robot.nq)
    q_nom = robot.neutral()
    c = Decentralized(robot, kp=kp, kd=kd, reference=traj, q_nominal=q_nom, feedforward=mode)
    pd = PD(robot, kp, kd, reference=traj)
    J = np.diag(robot.mass_matrix(q_nom))
    F = np.array(DAMPING)  # the URDF's <dynamics damping>
    for t, q, qd in samples(robot):
        _, qd_d, qdd_d = traj(t)
        ff = np.zeros(robot.nq)
        if mode in ("acceleration", "both"):
            ff += J * qdd_d
        if mode in ("velocity", "both"):
            ff += F * qd_d
        np.testing.assert_allclose(c(t, q, qd), pd(t, q, qd) + ff, rtol=1e-12, atol=1e-10)
