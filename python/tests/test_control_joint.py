"""The Python contract of the joint-space controllers: `tau = ctrl(t, q, qd)` against the laws written
with the robot's own dynamics methods (independent calls), `pd_equilibrium` against its defining
equation, `robot.state_space` against Pinocchio's analytical ABA derivatives, closed-loop poles against
their closed forms, `gains`, and the errors on bad input."""

import numpy as np
import pytest

import armkit
from armkit.control import (
    PD,
    PID,
    ComputedTorque,
    Controller,
    Decentralized,
    InverseDynamicsFeedForward,
    PDGravity,
    gains,
    pd_equilibrium,
)

from conftest import load_erd, require


@pytest.fixture(scope="module")
def panda():
    return armkit.models.load("panda")


def panda_ref(robot):
    q = robot.neutral().copy()
    q[:7] = [0.3, -0.4, 0.2, -1.8, 0.1, 1.5, 0.6]
    return q


def state(robot, seed=0):
    rng = np.random.default_rng(seed)
    q = panda_ref(robot) + 0.1 * rng.standard_normal(robot.nq)
    qd = 0.5 * rng.standard_normal(robot.nq)
    return q, qd


def test_every_law_matches_its_equation(panda):
    n = panda.nq
    q_ref = panda_ref(panda)
    q, qd = state(panda)
    kp = np.linspace(50.0, 120.0, n)
    kd = np.full(n, 12.0)
    e, ed = q_ref - q, -qd
    g = panda.gravity_torques(q)
    cases = [
        (PD(panda, kp=kp, kd=kd, reference=q_ref), kp * e + kd * ed),
        (PDGravity(panda, kp=kp, kd=kd, reference=q_ref), kp * e + kd * ed + g),
        (ComputedTorque(panda, kp=kp, kd=kd, reference=q_ref), panda.inverse_dynamics(q, qd, kp * e + kd * ed)),
        (
            InverseDynamicsFeedForward(panda, kp=kp, kd=kd, reference=q_ref),
            panda.inverse_dynamics(q_ref, np.zeros(n), np.zeros(n)) + kp * e + kd * ed,
        ),
        (PID(panda, kp=kp, ki=3.0, kd=kd, reference=q_ref), kp * e + kd * ed),  # first call: no integral
        (Decentralized(panda, kp=kp, kd=kd, reference=q_ref), kp * e + kd * ed),
    ]
    for ctrl, expected in cases:
        assert isinstance(ctrl, Controller)
        tau = ctrl(0.0, q, qd)
        assert tau.shape == (n,) and tau.dtype == np.float64
        np.testing.assert_allclose(tau, expected, rtol=1e-12, atol=1e-9, err_msg=ctrl.name)
        np.testing.assert_allclose(ctrl.reference, q_ref, atol=0)
        np.testing.assert_allclose(ctrl.error, e, atol=1e-15)
        assert ctrl.nq == n


def test_gains_as_matrix_and_default_reference(panda):
    n = panda.nq
    q, qd = state(panda, 1)
    rng = np.random.default_rng(2)
    a = rng.standard_normal((n, n))
    kp = a @ a.T + n * np.eye(n)
    ctrl = PD(panda, kp=kp, kd=0.0)
    np.testing.assert_allclose(ctrl(0.0, q, qd), kp @ (panda.neutral() - q), rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(ctrl.reference, panda.neutral())


def test_pid_integrates_over_call_times_and_resets():
    robot = armkit.models.load("planar2r")
    q_ref = np.array([0.5, -0.25])
    pid = PID(robot, kp=2.0, ki=3.0, kd=0.0, reference=q_ref)
    q = np.zeros(2)
    for t, z in [(0.3, 0.0), (0.5, 0.2), (0.9, 0.6)]:
        np.testing.assert_allclose(pid(t, q, q), 2.0 * q_ref + 3.0 * q_ref * z, rtol=1e-12)
    s = pid.get_state()
    assert s.shape == (5,)
    with pytest.raises(armkit.ArmkitError, match="backwards"):
        pid(0.1, q, q)
    pid.reset()
    np.testing.assert_allclose(pid(0.1, q, q), 2.0 * q_ref)
    pid.set_state(s)
    np.testing.assert_allclose(pid.get_state(), s)
    with pytest.raises(armkit.ShapeError):
        pid.set_state(np.zeros(3))


def test_pid_saturates_and_anti_windup_options():
    robot = armkit.models.load("planar2r")
    q_ref = np.array([2.0, 1.0])
    for scheme in ["none", "clamping", "back_calculation"]:
        pid = PID(robot, kp=100.0, ki=10.0, kd=1.0, reference=q_ref, anti_windup=scheme, tau_max=5.0)
        tau = pid(0.0, np.zeros(2), np.zeros(2))
        np.testing.assert_allclose(tau, [5.0, 5.0])
    with pytest.raises(armkit.ArmkitError, match="anti_windup"):
        PID(robot, kp=1.0, anti_windup="sometimes")
    with pytest.raises(armkit.ArmkitError, match="tracking_time"):
        PID(robot, kp=1.0, ki=1.0, tracking_time=0.1)


def test_decentralized_designs_gains_from_the_reflected_inertia(panda):
    n = panda.nq
    q_ref = panda_ref(panda)
    q, _ = state(panda, 3)
    j = np.diag(panda.mass_matrix(q_ref))
    ctrl = Decentralized(panda, omega_n=7.0, zeta=0.8, reference=q_ref)
    np.testing.assert_allclose(ctrl(0.0, q, np.zeros(n)), j * 49.0 * (q_ref - q), rtol=1e-12)
    kp, kd = gains(7.0, 0.8, robot=panda, q=q_ref)
    np.testing.assert_allclose(kp, j * 49.0)
    np.testing.assert_allclose(kd, 2 * 0.8 * 7.0 * j)
    with pytest.raises(armkit.ArmkitError, match="either"):
        Decentralized(panda, kp=1.0, kd=1.0, omega_n=3.0)
    with pytest.raises(armkit.ArmkitError, match="feedforward"):
        Decentralized(panda, omega_n=3.0, feedforward="jerk")


def test_gains():
    kp, kd = gains(5.0, 0.7)
    assert kp == pytest.approx(25.0) and kd == pytest.approx(7.0)
    kp, kd = gains([1.0, 2.0], 1.0, inertia=[3.0, 4.0])
    np.testing.assert_allclose(kp, [3.0, 16.0])
    np.testing.assert_allclose(kd, [6.0, 16.0])
    with pytest.raises(armkit.ArmkitError):
        gains(-1.0, 1.0)


def test_pd_equilibrium_solves_its_equation(panda):
    q_ref = panda_ref(panda)
    kp = np.linspace(80.0, 20.0, panda.nq)
    q = pd_equilibrium(panda, kp, q_ref)
    np.testing.assert_allclose(panda.gravity_torques(q), kp * (q_ref - q), atol=1e-9)
    assert np.max(np.abs(q_ref - q)) > 1e-3
    with pytest.raises(armkit.ShapeError):
        pd_equilibrium(panda, kp, q_ref[:3])
    with pytest.raises(armkit.ArmkitError, match="did not converge"):
        pd_equilibrium(panda, 1.0, q_ref, max_iter=1)


def test_state_space_matches_pinocchio_aba_derivatives():
    pin = require("pinocchio")
    robot, path, _ = load_erd("ur5")
    model = pin.buildModelFromUrdf(path)
    names = [model.names[i] for i in range(1, model.njoints)]
    assert names == list(robot.joint_names) and model.nq == robot.nq, "joint order differs from Pinocchio's"
    data = model.createData()
    rng = np.random.default_rng(4)
    n = robot.nq
    for _ in range(3):
        q, qd, tau = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), rng.uniform(-5, 5, n)
        a, b = robot.state_space(q, qd, tau)
        assert a.shape == (2 * n, 2 * n) and b.shape == (2 * n, n)
        pin.computeABADerivatives(model, data, q, qd, tau)
        minv = np.triu(data.Minv) + np.triu(data.Minv, 1).T
        np.testing.assert_allclose(a[:n, :n], 0.0)
        np.testing.assert_allclose(a[:n, n:], np.eye(n))
        np.testing.assert_allclose(a[n:, :n], data.ddq_dq, atol=1e-6, rtol=1e-6)
        np.testing.assert_allclose(a[n:, n:], data.ddq_dv, atol=1e-6, rtol=1e-6)
        np.testing.assert_allclose(b[:n], 0.0)
        np.testing.assert_allclose(b[n:], minv, atol=1e-9, rtol=1e-9)


def test_state_space_default_is_an_equilibrium(panda):
    q = panda_ref(panda)
    a, b = panda.state_space(q)
    a2, b2 = panda.state_space(q, np.zeros(panda.nq), panda.gravity_torques(q))
    np.testing.assert_allclose(a, a2)
    np.testing.assert_allclose(b[panda.nq :], panda.inverse_mass_matrix(q), atol=1e-12)


def test_closed_loop_poles(panda):
    q_ref = panda_ref(panda)
    n = panda.nq
    kp, kd = gains(6.0, 0.6)
    ct = ComputedTorque(panda, kp=kp, kd=kd, reference=q_ref)
    poles = ct.closed_loop_poles(q_ref)
    assert poles.shape == (2 * n,) and np.iscomplexobj(poles)
    expected = np.roots([1.0, kd, kp])
    for p in poles:
        assert np.min(np.abs(expected - p)) < 1e-5
    # a PID adds the integral states, and a stable design stays stable
    pid = PID(panda, kp=400.0, ki=200.0, kd=40.0, reference=q_ref)
    p = pid.closed_loop_poles(q_ref)
    assert p.shape == (3 * n,)
    assert np.all(p.real < 0)
    # the linearised PD loop about its equilibrium is the plant's A + B K
    kp_pd = np.full(n, 150.0)
    pd = PD(panda, kp=kp_pd, kd=20.0, reference=q_ref)
    q_eq = pd_equilibrium(panda, kp_pd, q_ref)
    a, b = panda.state_space(q_eq, np.zeros(n), panda.gravity_torques(q_eq))
    k = np.hstack([-np.diag(kp_pd), -20.0 * np.eye(n)])
    np.testing.assert_allclose(pd.closed_loop_matrix(q_eq), a + b @ k, atol=1e-5)


def test_with_scaled_link_is_heavier(panda):
    last = panda.frame_names[panda.frame_index("panda_link7")]
    heavy = panda.with_scaled_link(last, 1.2)
    q = panda_ref(panda)
    assert heavy.total_mass > panda.total_mass
    assert not np.allclose(heavy.gravity_torques(q), panda.gravity_torques(q))
    with pytest.raises(armkit.UnknownNameError):
        panda.with_scaled_link("nope", 1.2)
    with pytest.raises(armkit.ArmkitError):
        panda.with_scaled_link(last, -1.0)


def test_bad_input(panda):
    n = panda.nq
    with pytest.raises(armkit.ShapeError):
        PD(panda, kp=np.ones(3), kd=1.0)
    with pytest.raises(armkit.NonFiniteError):
        PDGravity(panda, kp=np.nan, kd=1.0)
    with pytest.raises(armkit.ArmkitError):
        ComputedTorque(panda, kp=-1.0, kd=1.0)
    with pytest.raises(armkit.ShapeError):
        PD(panda, kp=1.0, kd=1.0, reference=np.zeros(n + 1))
    # the base class is not constructible; a typo or a missing gain is a TypeError of the typed signature
    with pytest.raises(TypeError):
        Controller("pd", panda, {})
    with pytest.raises(TypeError, match="kq"):
        PD(panda, kp=1.0, kd=1.0, kq=2.0)
    with pytest.raises(TypeError, match="kp"):
        PD(panda, kd=1.0)
    ctrl = PDGravity(panda, kp=1.0, kd=1.0)
    with pytest.raises(armkit.ShapeError):
        ctrl(0.0, np.zeros(n - 1), np.zeros(n))
    with pytest.raises(armkit.NonFiniteError):
        ctrl(0.0, np.full(n, np.nan), np.zeros(n))
    with pytest.raises(armkit.ShapeError):
        ctrl(0.0, np.zeros((2, n)), np.zeros((2, n)))
    with pytest.raises(armkit.ArmkitError):
        ctrl(float("nan"), np.zeros(n), np.zeros(n))
    with pytest.raises(armkit.ShapeError):
        ctrl(0.0, np.zeros(n), np.zeros(n), ft=np.zeros(5))
    with pytest.raises(armkit.UnknownNameError):
        ctrl(0.0, np.zeros(n), np.zeros(n), ft=np.zeros(6), ft_frame="nowhere")
    # a reading is accepted (a joint-space law ignores it)
    np.testing.assert_allclose(ctrl(0.0, np.zeros(n), np.zeros(n), ft=np.ones(6)), ctrl(0.0, np.zeros(n), np.zeros(n)))


def test_pickle_and_deepcopy_keep_class_parameters_and_state(panda):
    import copy
    import pickle

    q_ref = panda_ref(panda)
    q, qd = state(panda, 5)
    ctrls = [
        PID(panda, kp=50.0, ki=20.0, kd=5.0, reference=q_ref, anti_windup="clamping", tau_max=30.0),
        ComputedTorque(panda, kp=25.0, kd=10.0, reference=q_ref),
        Decentralized(panda, omega_n=6.0, reference=q_ref, ki=1.0, feedforward="both"),
    ]
    traj = armkit.trajectory.quintic(q_ref - 0.3, q_ref, 1.0)
    ctrls.append(InverseDynamicsFeedForward(panda, kp=50.0, kd=5.0, reference=traj))
    for ctrl in ctrls:
        for t in (0.0, 0.01, 0.02):
            ctrl(t, q, qd)
        twins = [pickle.loads(pickle.dumps(ctrl)), copy.deepcopy(ctrl)]
        for twin in twins:
            assert type(twin) is type(ctrl) and twin.name == ctrl.name
            np.testing.assert_array_equal(twin.get_state(), ctrl.get_state())
        expected = ctrl(0.03, q, qd)
        for twin in twins:
            np.testing.assert_array_equal(twin(0.03, q, qd), expected)
