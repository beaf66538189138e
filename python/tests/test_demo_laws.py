"""The teaching example's numpy laws and references (examples/teaching_laws.py) do what their equations say,
checked through the robot's forward dynamics (ABA, an algorithm the laws do not call) and finite differences."""

import importlib.util
import pathlib

import numpy as np
import pytest

import armkit

_PATH = pathlib.Path(__file__).resolve().parents[2] / "examples" / "teaching_laws.py"
_SPEC = importlib.util.spec_from_file_location("teaching_laws", _PATH)
L = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(L)


@pytest.fixture(scope="module")
def panda():
    return armkit.models.load("panda")


def state(robot, seed):
    rng = np.random.default_rng(seed)
    q = robot.random_configurations(1, seed=seed)[0]
    return q, rng.uniform(-0.5, 0.5, robot.nq)


def test_quintic_profile_is_rest_to_rest_and_differentiates():
    T = 2.0
    s0, ds0, dds0 = L.quintic_profile(0.0, T)
    s1, ds1, dds1 = L.quintic_profile(T, T)
    assert (s0, ds0, dds0) == (0.0, 0.0, 0.0) and s1 == pytest.approx(1.0) and abs(ds1) < 1e-12 and abs(dds1) < 1e-12
    h = 1e-6
    for t in (0.3, 1.0, 1.7):
        s, ds, dds = L.quintic_profile(t, T)
        assert ds == pytest.approx((L.quintic_profile(t + h, T)[0] - L.quintic_profile(t - h, T)[0]) / (2 * h), rel=1e-6)
        assert dds == pytest.approx((L.quintic_profile(t + h, T)[1] - L.quintic_profile(t - h, T)[1]) / (2 * h),
                                    rel=1e-5, abs=1e-8)


def test_pose_line_twist_is_the_derivative_of_its_pose(panda):
    p0 = panda.fk(panda.random_configurations(1, seed=1)[0])
    p1 = panda.fk(panda.random_configurations(1, seed=2)[0])
    line = L.PoseLine(p0, p1, 1.5)
    np.testing.assert_allclose(line(0.0)[0], p0, atol=1e-12)
    np.testing.assert_allclose(line(1.5)[0], p1, atol=1e-12)
    h = 1e-6
    for t in (0.2, 0.9):
        tp, tm = line(t + h)[0], line(t - h)[0]
        v = (tp[:3, 3] - tm[:3, 3]) / (2 * h)
        w = armkit.spatial.log_so3(tp[:3, :3] @ tm[:3, :3].T) / (2 * h)
        np.testing.assert_allclose(line(t)[1], np.concatenate([v, w]), atol=1e-6)


@pytest.mark.parametrize("kind", ["osc", "ik-ct"])
def test_task_laws_produce_the_commanded_task_acceleration(panda, kind):
    q, qd = state(panda, 3)
    pose_d = panda.fk(panda.random_configurations(1, seed=4)[0])
    ref = lambda t: (pose_d, np.zeros(6), np.zeros(6))  # noqa: E731
    law = L.TaskLaw(panda, kind, 400.0, 40.0, ref, posture=panda.neutral())
    tau = law(0.0, q, qd)
    qdd = panda.forward_dynamics(q, qd, tau)
    acc = panda.frame_acceleration(q, qd, qdd)  # J qdd + Jdot qd
    e = L.pose_error(pose_d, panda.fk(q))
    a_cmd = 40.0 * (-panda.jacobian(q) @ qd) + 400.0 * e
    np.testing.assert_allclose(acc, a_cmd, rtol=1e-7, atol=1e-7)


def test_osc_posture_torque_stays_in_the_null_space(panda):
    q, qd = state(panda, 5)
    ref = lambda t: (panda.fk(q), panda.jacobian(q) @ qd, np.zeros(6))  # noqa: E731
    a = L.TaskLaw(panda, "osc", 400.0, 40.0, ref, posture=panda.neutral())
    b = L.TaskLaw(panda, "osc", 400.0, 40.0, ref, posture=panda.neutral() + 0.5)
    dqdd = panda.forward_dynamics(q, qd, a(0.0, q, qd)) - panda.forward_dynamics(q, qd, b(0.0, q, qd))
    assert np.linalg.norm(dqdd) > 1e-3  # the posture changed the joint motion ...
    np.testing.assert_allclose(panda.jacobian(q) @ dqdd, 0.0, atol=1e-8)  # ... not the task motion


def test_impedance_at_rest_balances_the_spring_with_the_contact_wrench(panda):
    q = panda.random_configurations(1, seed=6)[0]
    pose = panda.fk(q)
    pose_d = pose.copy()
    pose_d[:3, 3] += [0.0, 0.0, -0.01]  # 1 cm below: a 10 N spring along z at K = 1000 N/m
    k = np.diag([1000.0] * 3 + [50.0] * 3)
    # At rest means the posture has settled too (posture = q): the null-space torque vanishes.
    law = L.ImpedanceLaw(panda, k, np.eye(6) * 30.0, lambda t: (pose_d, np.zeros(6), np.zeros(6)), q)
    tau = law(0.0, q, np.zeros(7))
    # Static balance tau + J^T F_env = g(q) holds for F_env = -K e = (0, 0, 10 N) upward on the tool.
    f_env = np.array([0, 0, 10.0, 0, 0, 0])
    np.testing.assert_allclose(tau + panda.jacobian(q).T @ f_env, panda.gravity_torques(q), atol=1e-9)


def test_hybrid_law_pushes_with_the_target_force_at_rest_on_target(panda):
    q = panda.random_configurations(1, seed=7)[0]
    pose = panda.fk(q)
    law = L.HybridLaw(panda, 400.0, 40.0, lambda t: (pose, np.zeros(6), np.zeros(6)), 10.0, posture=q)
    reading = np.zeros(6)  # no force measured yet
    tau = law(0.0, q, np.zeros(7), {"ft": reading})
    # With the motion error zero and no posture error, the law commands 10 N (+ Kp_f 10 N) down plus gravity:
    wrench = np.array([0, 0, -(10.0 + 0.5 * 10.0), 0, 0, 0])
    np.testing.assert_allclose(tau, panda.joint_torques_from_wrench(q, wrench) + panda.gravity_torques(q), atol=1e-9)


def test_ft_world_rotates_the_reading_into_world_axes(panda):
    pose = panda.fk(panda.random_configurations(1, seed=8)[0])
    w_sensor = np.array([1.0, 2.0, 3.0, 0.1, 0.2, 0.3])
    got = L.ft_world({"ft": w_sensor}, pose)
    np.testing.assert_allclose(got[:3], pose[:3, :3] @ w_sensor[:3])
    np.testing.assert_allclose(got[3:], pose[:3, :3] @ w_sensor[3:])
    np.testing.assert_array_equal(L.ft_world(None, pose), np.zeros(6))


@pytest.mark.parametrize("kind", ["osc", "ik-ct"])
def test_python_and_builtin_task_laws_move_the_tool_the_same_way(panda, kind):
    """Two independent implementations of the same task-space law (the numpy one and armkit.control's Rust one
    that the demo runs) drive the simulated tool along the same path."""
    names, gap_p, gap_r = L.compare_with_builtin(panda, kind)
    assert "(py)" in names[0] and "(py)" not in names[1]
    assert gap_p < 2e-5 and gap_r < 2e-4, (gap_p, gap_r)
