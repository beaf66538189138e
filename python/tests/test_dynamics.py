"""armkit's dynamics against Pinocchio (RNEA, mass matrix, C qd, g, ABA, Coriolis identities) on the
embedded Panda and UR5, example-robot-data's panda.urdf (fixed joints, a mimic finger) and
ur5_robot.urdf, and a URDF with off-centre, rotated inertials; plus identities that need no oracle
(external wrenches as -J^T F, ABA inverts RNEA, batching, the settable gravity).

Pinocchio treats a URDF mimic joint as an independent joint, so with `G` the coordinate map
(`q_pin = G q + offset`) the reference values are `tau = G^T tau_pin`, `H = G^T H_pin G`.
"""

import os
import sys
import sysconfig
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import armkit

pin = pytest.importorskip("pinocchio")

TOL = 1e-9
HERE = os.path.dirname(os.path.abspath(__file__))
MODELS = os.path.join(HERE, "..", "..", "models")


def erd_robots():
    for base in [sysconfig.get_paths()["purelib"], *sys.path]:
        d = os.path.join(base, "cmeel.prefix", "share", "example-robot-data", "robots")
        if os.path.isdir(d):
            return d
    return None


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


def cases():
    out = [
        ("embedded_panda", os.path.join(MODELS, "panda.urdf")),
        ("embedded_ur5", os.path.join(MODELS, "ur5.urdf")),
        ("offcentre", None),
    ]
    erd = erd_robots()
    if erd is not None:
        out.append(("erd_panda", os.path.join(erd, "panda_description", "urdf", "panda.urdf")))
        out.append(("erd_ur5", os.path.join(erd, "ur_description", "urdf", "ur5_robot.urdf")))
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
                pytest.skip(f"{path} not installed")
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


def test_forward_dynamics_inverts_inverse_dynamics(pair):
    robot = pair.robot
    q, qd, qdd = states(robot, 10, 4)
    tau = robot.rnea(q, qd, qdd)
    np.testing.assert_allclose(robot.aba(q, qd, tau), qdd, atol=1e-8)
    h = robot.crba(q)
    hinv = robot.inverse_mass_matrix(q)
    np.testing.assert_allclose(hinv @ h, np.broadcast_to(np.eye(robot.nq), h.shape), atol=1e-8)


def test_hdot_minus_two_c_is_skew(pair):
    robot = pair.robot
    q, qd, _ = states(robot, 4, 5)
    eps = 1e-6
    for i in range(len(q)):
        hdot = (robot.mass_matrix(q[i] + eps * qd[i]) - robot.mass_matrix(q[i] - eps * qd[i])) / (2 * eps)
        n = hdot - 2 * robot.coriolis_matrix(q[i], qd[i])
        np.testing.assert_allclose(n + n.T, 0, atol=1e-6)


def test_external_wrench_is_minus_jacobian_transpose(pair):
    robot = pair.robot
    q, qd, qdd = states(robot, 3, 6)
    rng = np.random.default_rng(7)
    frames = [robot.end_effector, robot.frame_names[len(robot.frame_names) // 2]]
    wrench = {f: rng.uniform(-10, 10, 6) for f in frames}
    tau = robot.inverse_dynamics(q, qd, qdd, f_ext=wrench)
    base = robot.inverse_dynamics(q, qd, qdd)
    for i in range(len(q)):
        expect = base[i] - sum(robot.jacobian(q[i], f).T @ w for f, w in wrench.items())
        np.testing.assert_allclose(tau[i], expect, atol=1e-9)
    # forward dynamics with the same wrenches inverts it
    np.testing.assert_allclose(robot.forward_dynamics(q, qd, tau, f_ext=wrench), qdd, atol=1e-8)
    # a batched wrench, one per item
    batched = {robot.end_effector: rng.uniform(-5, 5, (3, 6))}
    tau_b = robot.rnea(q, qd, qdd, f_ext=batched)
    for i in range(len(q)):
        one = robot.rnea(q[i], qd[i], qdd[i], f_ext={robot.end_effector: batched[robot.end_effector][i]})
        np.testing.assert_allclose(tau_b[i], one, atol=1e-12)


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


def test_shapes_and_gravity_setter():
    robot = armkit.Robot.from_urdf(os.path.join(MODELS, "panda.urdf"))
    nq = robot.nq
    q, qd, qdd = states(robot, 5, 9)
    assert robot.rnea(q[0], qd[0], qdd[0]).shape == (nq,)
    assert robot.rnea(q, qd, qdd).shape == (5, nq)
    assert robot.rnea(q, qd[0], qdd[0]).shape == (5, nq)  # broadcast
    assert robot.mass_matrix(q).shape == (5, nq, nq)
    assert robot.coriolis_matrix(q, qd).shape == (5, nq, nq)
    assert robot.center_of_mass(q).shape == (5, 3)
    assert robot.center_of_mass_jacobian(q).shape == (5, 3, nq)
    assert robot.task_space_inertia(q).shape == (5, 6, 6)
    assert robot.task_space_inertia(q[0], rows=[0, 1, 5]).shape == (3, 3)
    assert robot.dynamically_consistent_inverse(q[0], rows="orientation").shape == (nq, 3)
    np.testing.assert_allclose(robot.gravity, [0, 0, -9.81])
    g_default = robot.gravity_torques(q[0])
    robot.gravity = [0.0, 0.0, 0.0]
    np.testing.assert_allclose(robot.gravity_torques(q[0]), 0, atol=1e-14)
    robot.gravity = [0.0, 0.0, -2 * 9.81]
    np.testing.assert_allclose(robot.gravity_torques(q[0]), 2 * g_default, atol=1e-12)
    with pytest.raises(armkit.ShapeError):
        robot.gravity = [1.0, 2.0]
    with pytest.raises(armkit.ShapeError):
        robot.rnea(q[0, :3], qd[0], qdd[0])
    with pytest.raises(armkit.UnknownNameError):
        robot.rnea(q[0], qd[0], qdd[0], f_ext={"no_such_frame": np.zeros(6)})
    with pytest.raises(ValueError):
        robot.task_space_inertia(q[0], rows=[7])
    with pytest.raises(ValueError):
        robot.task_space_inertia(q[0], damping=-1.0)
    # a damped 6-D task on a 2-joint arm stays finite
    planar = armkit.models.load("planar2r")
    lam = planar.task_space_inertia(np.array([0.3, 0.4]), damping=1e-3)
    assert np.all(np.isfinite(lam))


def test_large_batches_run_in_parallel_and_match_single_calls():
    robot = armkit.Robot.from_urdf(os.path.join(MODELS, "ur5.urdf"))
    q, qd, qdd = states(robot, 300, 10)
    wrench = {robot.end_effector: np.random.default_rng(11).uniform(-5, 5, (300, 6))}
    tau = robot.rnea(q, qd, qdd, f_ext=wrench)
    h = robot.mass_matrix(q)
    acc = robot.aba(q, qd, tau, f_ext=wrench)
    np.testing.assert_allclose(acc, qdd, atol=1e-8)
    for i in (0, 77, 299):
        w = {robot.end_effector: wrench[robot.end_effector][i]}
        np.testing.assert_array_equal(tau[i], robot.rnea(q[i], qd[i], qdd[i], f_ext=w))
        np.testing.assert_array_equal(h[i], robot.mass_matrix(q[i]))


@pytest.mark.parametrize("name", ["panda", "ur5", "iiwa14", "planar3r"])
@pytest.mark.parametrize("threads", [1, 2])
def test_lane_batch_path_is_bit_for_bit_the_single_call(name, threads):
    # batched q, qd, qdd without f_ext take the 4-lane SIMD kernel (algo/rnea_lanes.rs); sizes around
    # the lane width and the parallel threshold, and a tail that is not a multiple of 4
    robot = armkit.models.load(name)
    before = armkit.get_num_threads()
    armkit.set_num_threads(threads)
    try:
        for n in (1, 3, 5, 63, 64, 65, 1001):
            q, qd, qdd = states(robot, n, 100 + n)
            tau = robot.inverse_dynamics(q, qd, qdd)
            assert tau.shape == (n, robot.nq)
            for i in sorted({0, n // 2, n - 1}):
                np.testing.assert_array_equal(tau[i], robot.inverse_dynamics(q[i], qd[i], qdd[i]))
    finally:
        armkit.set_num_threads(before)
