"""Dynamics identities that need no other library, so they run (and can fail) without Pinocchio: ABA
inverts RNEA, H^-1 H = I, Hdot - 2C is skew-symmetric (Hdot by central differences of H), external wrenches
enter as -J^T F, the settable gravity scales g(q), batches equal single calls (the lane kernel bit for
bit, on 1 and 2 threads). Robots: the embedded Panda and UR5 URDFs, a URDF with off-centre rotated
inertials and a prismatic joint, and example-robot-data's panda.urdf (a mimic finger) and ur5_robot.urdf."""

import os

import numpy as np
import pytest

import armkit
from conftest import OFFCENTRE_URDF, load_erd

HERE = os.path.dirname(os.path.abspath(__file__))
MODELS = os.path.join(HERE, "..", "..", "models")
CASES = ["embedded_panda", "embedded_ur5", "offcentre", "erd_panda", "erd_ur5"]


def load(case):
    if case == "offcentre":
        return armkit.Robot.from_urdf(OFFCENTRE_URDF)
    if case.startswith("embedded_"):
        return armkit.Robot.from_urdf(os.path.join(MODELS, case.split("_", 1)[1] + ".urdf"))
    return load_erd(case.split("_", 1)[1])[0]


@pytest.fixture(scope="module", params=CASES)
def robot(request):
    return load(request.param)


def states(robot, n, seed):
    rng = np.random.default_rng(seed)
    q = robot.random_configurations(n, seed=seed)
    qd = rng.uniform(-1.5, 1.5, (n, robot.nq))
    qdd = rng.uniform(-2.0, 2.0, (n, robot.nq))
    return q, qd, qdd


def test_forward_dynamics_inverts_inverse_dynamics(robot):
    q, qd, qdd = states(robot, 10, 4)
    tau = robot.rnea(q, qd, qdd)
    # relative to the torque scale: ABA and RNEA agree to rounding, amplified by cond(H)
    np.testing.assert_allclose(robot.aba(q, qd, tau), qdd, atol=1e-9)
    h = robot.crba(q)
    hinv = robot.inverse_mass_matrix(q)
    np.testing.assert_allclose(hinv @ h, np.broadcast_to(np.eye(robot.nq), h.shape), atol=1e-9)
    # and H qdd + C qd + g = tau, from the matrices
    c = robot.coriolis_matrix(q, qd)
    g = robot.gravity_torques(q)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", h, qdd) + np.einsum("nij,nj->ni", c, qd) + g, tau,
                               atol=1e-10 * max(1.0, np.abs(tau).max()))


def test_hdot_minus_two_c_is_skew(robot):
    q, qd, _ = states(robot, 4, 5)
    eps = 1e-6
    for i in range(len(q)):
        # central difference along qd: error O(eps^2) + rounding |H| 1e-16 / eps ~ 1e-10
        hdot = (robot.mass_matrix(q[i] + eps * qd[i]) - robot.mass_matrix(q[i] - eps * qd[i])) / (2 * eps)
        n = hdot - 2 * robot.coriolis_matrix(q[i], qd[i])
        np.testing.assert_allclose(n + n.T, 0, atol=1e-8)
        # and C itself is consistent with H: Hdot = C + C^T
        c = robot.coriolis_matrix(q[i], qd[i])
        np.testing.assert_allclose(hdot, c + c.T, atol=1e-8)


def test_external_wrench_is_minus_jacobian_transpose(robot):
    q, qd, qdd = states(robot, 3, 6)
    rng = np.random.default_rng(7)
    frames = [robot.end_effector, robot.frame_names[len(robot.frame_names) // 2]]
    wrench = {f: rng.uniform(-10, 10, 6) for f in frames}
    tau = robot.inverse_dynamics(q, qd, qdd, f_ext=wrench)
    base = robot.inverse_dynamics(q, qd, qdd)
    for i in range(len(q)):
        expect = base[i] - sum(robot.jacobian(q[i], f).T @ w for f, w in wrench.items())
        np.testing.assert_allclose(tau[i], expect, atol=1e-11 * max(1.0, np.abs(expect).max()))
        # the statics call is the same J^T F
        np.testing.assert_allclose(robot.joint_torques_from_wrench(q[i], wrench[frames[0]], frames[0]),
                                   robot.jacobian(q[i], frames[0]).T @ wrench[frames[0]], atol=1e-12)
    # forward dynamics with the same wrenches inverts it
    np.testing.assert_allclose(robot.forward_dynamics(q, qd, tau, f_ext=wrench), qdd, atol=1e-9)
    # a batched wrench, one per item
    batched = {robot.end_effector: rng.uniform(-5, 5, (3, 6))}
    tau_b = robot.rnea(q, qd, qdd, f_ext=batched)
    for i in range(len(q)):
        one = robot.rnea(q[i], qd[i], qdd[i], f_ext={robot.end_effector: batched[robot.end_effector][i]})
        np.testing.assert_array_equal(tau_b[i], one)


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
    # g(q) = -J_com^T m g summed over bodies: the total-mass form, m J_c^T g, is an independent check
    np.testing.assert_allclose(g_default, -robot.total_mass * robot.center_of_mass_jacobian(q[0]).T @ robot.gravity,
                               atol=1e-12)
    robot.gravity = [0.0, 0.0, 0.0]
    np.testing.assert_allclose(robot.gravity_torques(q[0]), 0, atol=1e-14)
    robot.gravity = [0.0, 0.0, -2 * 9.81]
    np.testing.assert_allclose(robot.gravity_torques(q[0]), 2 * g_default, atol=1e-12)
    robot.gravity = [1.0, -2.0, 0.5]
    np.testing.assert_allclose(robot.gravity_torques(q[0]),
                               -robot.total_mass * robot.center_of_mass_jacobian(q[0]).T @ [1.0, -2.0, 0.5],
                               atol=1e-12)
    with pytest.raises(armkit.ShapeError):
        robot.gravity = [1.0, 2.0]
    with pytest.raises(armkit.ShapeError):
        robot.rnea(q[0, :3], qd[0], qdd[0])
    with pytest.raises(armkit.UnknownNameError, match="no_such_frame"):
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
    np.testing.assert_allclose(acc, qdd, atol=1e-9)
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
