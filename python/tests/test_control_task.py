"""The Python contract of the task-space and interaction controllers (`armkit.control.TaskSpacePD`,
`OperationalSpace`, `IKComputedTorque`, `DirectForce`, `HybridForceMotion`, `Impedance`, `Admittance`):
names, parameters, typed errors, diagnostics; the OSC torque against an independent numpy + Pinocchio
implementation of the same law; short closed-loop runs (a test-local RK4 over `robot.forward_dynamics`,
contact as a spring on the tool through `f_ext`) against the series-spring force and the straight line.
"""

import os

import numpy as np
import pytest

import armkit
from armkit import bench, control
import peers
from conftest import require

Q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785])
PANDA_URDF = os.path.join(os.path.dirname(__file__), "..", "..", "models", "panda.urdf")


@pytest.fixture(scope="module")
def robot():
    return armkit.models.load("panda")


def pose_at(robot, q):
    return np.asarray(robot.fk(q))


def test_the_names_of_the_contract_exist():
    for name in ["TaskSpacePD", "OperationalSpace", "IKComputedTorque", "DirectForce", "HybridForceMotion",
                 "Impedance", "Admittance", "impedance_gains", "predicted_contact_force"]:
        assert hasattr(control, name), name
        assert name in control.__all__
    for cls in [control.TaskSpacePD, control.OperationalSpace, control.Impedance, control.DirectForce]:
        assert issubclass(cls, control.Controller)


def test_every_law_builds_with_every_orientation_error_and_gain_shape(robot):
    target = pose_at(robot, Q0)
    for kind in ["quaternion", "angle_axis", "rotation_matrix", "euler_rpy", "euler_zyz"]:
        for kp in [100.0, np.full(6, 100.0), np.eye(6) * 100.0]:
            c = control.OperationalSpace(robot, kp=kp, reference=target, orientation_error=kind, posture=Q0)
            assert c.name == "OperationalSpace" and c.nq == 7
    assert control.TaskSpacePD(robot, kp=np.eye(3) * 500, kd=50, reference=target, mask="position").name == "TaskSpacePD"
    assert control.IKComputedTorque(robot, kp=100, reference=target, projector="kinematic", posture=Q0).nq == 7
    g = control.impedance_gains(500.0, 0.7, 2.0)
    assert control.Impedance(robot, reference=target, **g).name == "Impedance"
    assert control.Impedance(robot, stiffness=500, damping=50, reference=target).name == "Impedance"
    assert control.Admittance(robot, stiffness=1000, damping=90, inertia=2, reference=target).name == "Admittance"
    assert control.DirectForce(robot, force=10, direction=[0, 0, -1], reference=target).name == "DirectForce"
    h = control.HybridForceMotion(robot, force=-10, reference=target, task_frame=np.eye(3), force_axes=[0, 0, 1])
    assert h.name == "HybridForceMotion"


def test_bad_parameters_are_typed_errors(robot):
    target = pose_at(robot, Q0)
    with pytest.raises(armkit.ArmkitError, match="orientation_error"):
        control.OperationalSpace(robot, kp=1, reference=target, orientation_error="euler_xyz")
    with pytest.raises(armkit.ArmkitError, match="projector"):
        control.OperationalSpace(robot, kp=1, reference=target, posture=Q0, projector="dynamical")
    with pytest.raises(armkit.ArmkitError, match="reference"):
        control.OperationalSpace(robot, kp=1)
    with pytest.raises(armkit.ShapeError):
        control.OperationalSpace(robot, kp=1, reference=target, posture=Q0[:3])
    with pytest.raises(armkit.ShapeError):
        control.OperationalSpace(robot, kp=np.ones(4), reference=target)
    with pytest.raises(armkit.ArmkitError):
        control.OperationalSpace(robot, kp=np.nan, reference=target)
    with pytest.raises(armkit.ArmkitError):
        control.OperationalSpace(robot, kp=1, reference=np.ones((4, 4)))
    with pytest.raises(armkit.UnknownNameError):
        control.OperationalSpace(robot, kp=1, reference=target, frame="panda_hand_tcpp")
    with pytest.raises(armkit.ArmkitError, match="inertia"):
        control.Impedance(robot, stiffness=1, damping=1, inertia=-np.eye(6), reference=target)
    with pytest.raises(armkit.ArmkitError, match="direction"):
        control.DirectForce(robot, force=10, direction=[0, 0, 0], reference=target)
    with pytest.raises(armkit.ArmkitError, match="task_frame"):
        control.HybridForceMotion(robot, force=10, reference=target, task_frame=np.ones((3, 3)))
    c = control.OperationalSpace(robot, kp=1, reference=target)
    with pytest.raises(armkit.ShapeError):
        c.task_compute(0.0, Q0[:3], np.zeros(7))
    f = control.DirectForce(robot, force=10, direction=[0, 0, -1], reference=target)
    with pytest.raises(armkit.ArmkitError, match="sensor"):
        f.task_compute(0.0, Q0, np.zeros(7))


def test_euler_representation_singularity_is_reported(robot):
    target = pose_at(robot, Q0).copy()
    p = np.pi / 2 - 0.005
    cp, sp = np.cos(p), np.sin(p)
    target[:3, :3] = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])  # Ry(p): pitch near pi/2
    c = control.OperationalSpace(robot, kp=36, reference=target, orientation_error="euler_rpy")
    with pytest.raises(armkit.ArmkitError, match="representation singularity"):
        c.task_compute(0.0, Q0, np.zeros(7))
    c = control.OperationalSpace(robot, kp=36, reference=target, orientation_error="quaternion")
    assert np.all(np.isfinite(c.task_compute(0.0, Q0, np.zeros(7))))


def test_damping_of_lambda_is_reported_near_a_singularity(robot):
    target = pose_at(robot, Q0)
    c = control.OperationalSpace(robot, kp=100, reference=target)
    c.task_compute(0.0, Q0, np.zeros(7))
    d = c.task_diagnostics()
    assert d["damping"] == 0.0 and d["task_inertia"].shape == (6, 6)
    np.testing.assert_allclose(d["pose"], target, atol=1e-12)
    # the stretched arm (q = 0) is singular: the damping is applied and Lambda stays finite
    q_sing = np.zeros(7)
    c.task_compute(0.0, q_sing, np.zeros(7))
    d = c.task_diagnostics()
    assert d["damping"] > 0.0 and d["sigma_min"] < 1e-2
    assert np.all(np.isfinite(d["task_inertia"]))


def test_operational_space_torque_matches_an_independent_pinocchio_implementation(robot):
    pin = require("pinocchio")
    model = pin.buildModelFromUrdf(PANDA_URDF)
    assert list(model.names)[1:] == list(robot.joint_names)
    data = model.createData()
    fid = model.getFrameId("panda_hand_tcp")
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = Q0 + rng.uniform(-0.3, 0.3, 7)
        qd = rng.uniform(-1, 1, 7)
        target = pose_at(robot, Q0 + rng.uniform(-0.3, 0.3, 7))
        q0 = Q0 + rng.uniform(-0.2, 0.2, 7)
        c = control.OperationalSpace(robot, kp=64.0, kd=16.0, reference=target, posture=q0, posture_gain=10.0,
                                     posture_damping=3.0)
        ours = c.task_compute(0.0, q, qd)
        peer = peers.osc_step(pin, model, data, fid, q, qd, target, 64.0, 16.0, q0, 10.0, 3.0)
        np.testing.assert_allclose(ours, peer, rtol=1e-7, atol=1e-7 * np.abs(peer).max())


def rk4_run(robot, ctrl, q, t_end, dt=1e-3, plane=None, frame="panda_hand_tcp"):
    """A test-local simulation: RK4 over robot.forward_dynamics, the controller once per step (zero-order
    hold), a plane z >= z0 of stiffness k as a one-sided spring on the tool origin, an F/T sensor on it."""
    q, qd = np.array(q, float), np.zeros(len(q))

    def contact(q, qd):
        if plane is None:
            return np.zeros(3)
        z0, k, d = plane
        x = np.asarray(robot.fk(q, frame))
        v = np.asarray(robot.jacobian(q, frame)) @ qd
        pen = z0 - x[2, 3]
        return np.array([0.0, 0.0, max(k * pen - d * v[2], 0.0)]) if pen > 0 else np.zeros(3)

    def acc(q, qd, tau):
        f = contact(q, qd)
        return np.asarray(robot.forward_dynamics(q, qd, tau, f_ext={frame: np.r_[f, 0, 0, 0]}))

    out = []
    t = 0.0
    while t < t_end - 1e-12:
        f = contact(q, qd)
        rot = np.asarray(robot.fk(q, frame))[:3, :3]
        tau = ctrl.task_compute(t, q, qd, wrench=np.r_[rot.T @ f, 0, 0, 0])
        k1 = acc(q, qd, tau)
        q2, v2 = q + dt / 2 * qd, qd + dt / 2 * k1
        k2 = acc(q2, v2, tau)
        q3, v3 = q + dt / 2 * v2, qd + dt / 2 * k2
        k3 = acc(q3, v3, tau)
        q4, v4 = q + dt * v3, qd + dt * k3
        k4 = acc(q4, v4, tau)
        q = q + dt / 6 * (qd + 2 * v2 + 2 * v3 + v4)
        qd = qd + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += dt
        out.append((t, np.asarray(robot.fk(q, frame))[:3, 3].copy(), f[2]))
    return out


def test_osc_follows_the_straight_line_and_task_space_pd_bends_it(robot):
    p0 = pose_at(robot, Q0)
    target = p0.copy()
    target[0, 3] -= 0.3
    osc = control.OperationalSpace(robot, kp=100, kd=20, reference=target, posture=Q0)
    run = rk4_run(robot, osc, Q0, 1.5)
    a, b = p0[:3, 3], target[:3, 3]
    u = (b - a) / np.linalg.norm(b - a)
    dev = max(np.linalg.norm((p - a) - u * ((p - a) @ u)) for _, p, _ in run)
    # measured: end error 1.6e-6 m, deviation from the line 2.75e-5 m (README); bounds 10x
    assert np.linalg.norm(run[-1][1] - b) < 2e-5
    assert dev < 3e-4
    pd = control.TaskSpacePD(robot, kp=np.r_[[300.0] * 3, [60.0] * 3], kd=np.r_[[60.0] * 3, [4.0] * 3],
                             reference=target, posture=Q0)
    run = rk4_run(robot, pd, Q0, 1.5)
    dev_pd = max(np.linalg.norm((p - a) - u * ((p - a) @ u)) for _, p, _ in run)
    assert dev_pd > 10 * max(dev, 1e-4)


def test_impedance_against_a_table_settles_at_the_predicted_force(robot):
    p0 = pose_at(robot, Q0)
    z0, k_e, k, pen = p0[2, 3] - 0.01, 1e4, 500.0, 0.02
    ref = p0.copy()
    ref[2, 3] = z0 - pen
    g = control.impedance_gains(np.r_[[k] * 3, [50.0] * 3], 0.8, np.r_[[2.0] * 3, [0.05] * 3])
    c = control.Impedance(robot, reference=ref, posture=Q0, **g)
    run = rk4_run(robot, c, Q0, 2.5, plane=(z0, k_e, 2 * 0.1 * np.sqrt(3 * k_e)))
    f = np.mean([fz for t, _, fz in run if t > 2.0])
    pred = control.predicted_contact_force(k, k_e, pen)["force"]
    # measured 9.9e-13 relative
    assert abs(f - pred) < 1e-11 * pred
    d = c.task_diagnostics()
    np.testing.assert_allclose(d["wrench"][2], run[-1][2], rtol=1e-13)


def test_direct_force_holds_10n(robot):
    p0 = pose_at(robot, Q0)
    z0 = p0[2, 3] - 0.005
    c = control.DirectForce(robot, force=10.0, direction=[0, 0, -1], reference=p0, posture=Q0)
    run = rk4_run(robot, c, Q0, 2.0, plane=(z0, 1e4, 2 * 0.1 * np.sqrt(3e4)))
    # measured |f - 10| = 3.5e-3 N after 2 s (the integral still settling); bounds 10x
    assert abs(run[-1][2] - 10.0) < 0.035
    d = c.task_diagnostics()
    assert abs(d["force"][2] + 10.0) < 0.035  # the force the tool applies, world axes (pushing down)


def test_impedance_gains_give_every_mode_the_damping_ratio():
    scipy = require("scipy.linalg")
    g = control.impedance_gains(400.0, 0.5, 4.0)
    np.testing.assert_allclose(np.diag(g["damping"]), 2 * 0.5 * np.sqrt(4.0 * 400.0))
    rng = np.random.default_rng(0)
    a = rng.normal(size=(6, 6))
    m = a @ a.T + 6 * np.eye(6)
    b = rng.normal(size=(6, 6))
    k = b @ b.T + np.eye(6)
    g = control.impedance_gains(k, 0.3, m)
    w2, phi = scipy.eigh(k, m)  # phi^T M phi = I, phi^T K phi = diag(w^2)
    modal = phi.T @ g["damping"] @ phi
    np.testing.assert_allclose(modal, np.diag(2 * 0.3 * np.sqrt(w2)), atol=1e-9)
    with pytest.raises(ValueError):
        control.impedance_gains(1.0, -0.1, 1.0)
    with pytest.raises(ValueError):
        control.impedance_gains(1.0, 0.5, -np.eye(6))


def test_predicted_contact_force_and_its_stable_sampling_range():
    k, ke, pen = 500.0, 1e4, 0.02
    r = control.predicted_contact_force(k, ke, pen)
    # equilibrium of two springs in series: k (x_ref - x) = ke (x - wall)
    x = (k * (-pen) + ke * 0.0) / (k + ke)
    assert abs(r["force"] - ke * (0.0 - x)) < 1e-12
    r = control.predicted_contact_force(k, ke, pen, inertia=2.0, damping=60.0, dt=1e-3)
    assert r["stable"] and r["dt_max"] is not None
    # brute force: simulate the sampled loop (plant finely integrated, k and d held over each period)
    def grows(h):
        m, d = 2.0, 60.0
        x, v = 1e-3, 0.0
        sub = 200
        for _ in range(400):
            u = -k * x - d * v
            for _ in range(sub):
                a = (-ke * x + u) / m
                v += a * h / sub
                x += v * h / sub
        return abs(x) + abs(v) * h > 1e-3
    assert not grows(0.9 * r["dt_max"])
    assert grows(1.1 * r["dt_max"])


def test_bench_control_section_compares_like_with_like():
    require("pinocchio")
    import io

    arms = bench.load_arms(n=4)
    arm = next(a for a in arms if a.name == "panda")
    q0 = bench.CONTROL_Q0
    q, qd = q0 + 0.1 * arm.qdd[0], arm.qd[0]
    target = np.asarray(arm.robot.fk(q0 + 0.2 * arm.qd[1]))
    c = control.OperationalSpace(arm.robot, kp=64.0, kd=16.0, reference=target, posture=q0, posture_gain=10.0,
                                 posture_damping=3.0)
    # the bench's timing peer computes the same torque as the controller and as the tests' own oracle
    args = (__import__("pinocchio"), arm.pin_model, arm.pin_data, arm.pin_frame_id, q, qd, target, 64.0, 16.0, q0,
            10.0, 3.0)
    oracle = peers.osc_step(*args)
    for torque in (bench.control.osc_peer_step(*args), c.task_compute(0.0, q, qd)):
        np.testing.assert_allclose(torque, oracle, rtol=1e-7, atol=1e-7 * np.abs(oracle).max())
    out = io.StringIO()
    rows = bench.run(["control"], repeat=1, out=out, quick=True)
    whats = {r.get("what") for r in rows if r["section"] == "control"}
    assert {"ctrl operational_space", "ctrl impedance", "ctrl direct_force"} <= whats
