"""Issue 18: the analytical dynamics derivatives against Pinocchio's `computeRNEADerivatives` /
`computeABADerivatives` (embedded and example-robot-data Panda and UR5, an off-centre URDF), the Python
contract (shapes, batching, errors), `state_space` built on them, and the LQR against scipy's Riccati
solvers and in the simulator.

Pinocchio treats a mimic joint as independent: `dtau/dq = G^T dtau_pin/dq_pin G` (see test_dynamics.Pair);
forward dynamics differ for such a model, so the ABA comparison runs on the Panda arm with the fingers
locked (Pinocchio's `buildReducedModel`, armkit's chain to `panda_hand_tcp`).
"""

import pickle

import numpy as np
import pytest

import armkit
from armkit.control import LQR
from conftest import require
from test_dynamics import Pair, cases

pin = require("pinocchio")
scipy_linalg = require("scipy.linalg")

TOL = 1e-10


def states(robot, n, seed):
    rng = np.random.default_rng(seed)
    q = robot.random_configurations(n, seed=seed)
    return q, rng.uniform(-2, 2, (n, robot.nq)), rng.uniform(-3, 3, (n, robot.nq))


def close(got, want, tol=TOL):
    err = np.abs(got - want).max() / (1.0 + np.abs(want).max())
    assert err < tol, f"relative error {err:.2e}"


@pytest.mark.parametrize("case_id,path", cases(), ids=[c[0] for c in cases()])
def test_rnea_derivatives_match_pinocchio(case_id, path):
    p = Pair(case_id, path)
    g = p.g
    for q, qd, qdd in zip(*states(p.robot, 3, 11)):
        dq, dqd = p.robot.inverse_dynamics_derivatives(q, qd, qdd)
        pin.computeRNEADerivatives(p.model, p.data, p.pin_q(q), p.pin_v(qd), p.pin_v(qdd))
        close(dq, g.T @ p.data.dtau_dq @ g)
        close(dqd, g.T @ p.data.dtau_dv @ g)


def aba_pairs():
    """(armkit robot, Pinocchio model) pairs without mimic joints: the embedded arms, example-robot-data's
    UR5, and its Panda with the fingers locked at 0."""
    out = []
    for case_id, path in cases():
        if case_id == "offcentre":
            continue
        p = Pair(case_id, path)
        if p.g.shape == (p.robot.nq, p.robot.nq) and np.allclose(p.g, np.eye(p.robot.nq)):
            out.append((case_id, p.robot, p.model))
        else:
            fingers = [p.model.getJointId(n) for n in p.model.names if "finger" in n]
            reduced = pin.buildReducedModel(p.model, fingers, pin.neutral(p.model))
            out.append((case_id + "_arm", armkit.Robot.from_urdf(path, tip="panda_hand_tcp"), reduced))
    return out


def test_aba_derivatives_match_pinocchio():
    for case_id, robot, model in aba_pairs():
        assert model.nq == robot.nq, case_id
        data = model.createData()
        for q, qd, tau in zip(*states(robot, 3, 12)):
            a, b, c = robot.forward_dynamics_derivatives(q, qd, tau)
            pin.computeABADerivatives(model, data, q, qd, tau)
            minv = np.triu(data.Minv) + np.triu(data.Minv, 1).T
            close(a, data.ddq_dq)
            close(b, data.ddq_dv)
            close(c, minv)


def test_batches_shapes_and_errors():
    robot = armkit.models.load("panda")
    nq = robot.nq
    q, qd, x = states(robot, 5, 13)
    dq, dqd = robot.inverse_dynamics_derivatives(q, qd, x)
    a, b, c = robot.forward_dynamics_derivatives(q, qd, x)
    for m in (dq, dqd, a, b, c):
        assert m.shape == (5, nq, nq) and m.dtype == np.float64
    for i in range(5):
        one = robot.inverse_dynamics_derivatives(q[i], qd[i], x[i])
        assert one[0].shape == (nq, nq)
        np.testing.assert_array_equal(one[0], dq[i])
        np.testing.assert_array_equal(one[1], dqd[i])
        np.testing.assert_array_equal(robot.forward_dynamics_derivatives(q[i], qd[i], x[i])[0], a[i])
    # broadcast: one q against a batch of qd
    bq = robot.inverse_dynamics_derivatives(q[0], qd, x)[0]
    np.testing.assert_array_equal(bq[2], robot.inverse_dynamics_derivatives(q[0], qd[2], x[2])[0])
    with pytest.raises(armkit.ShapeError):
        robot.inverse_dynamics_derivatives(q[0][:3], qd[0], x[0])
    bad = q[0].copy()
    bad[2] = np.nan
    with pytest.raises(armkit.ArmkitError):
        robot.forward_dynamics_derivatives(bad, qd[0], x[0])
    with pytest.raises(armkit.UnknownNameError):
        robot.inverse_dynamics_derivatives(q[0], qd[0], x[0], f_ext={"nope": np.zeros(6)})


def test_external_wrench_derivatives_match_finite_differences():
    robot = armkit.models.load("ur5")
    q, qd, qdd = (s[0] for s in states(robot, 1, 14))
    f_ext = {robot.frame_names[-1]: np.array([3.0, -1.0, 4.0, 0.2, -0.3, 0.1])}
    dq, _ = robot.inverse_dynamics_derivatives(q, qd, qdd, f_ext=f_ext)
    h = 1e-3
    fd = np.zeros_like(dq)
    for k in range(robot.nq):
        e = np.zeros(robot.nq)
        e[k] = h
        f = [robot.inverse_dynamics(q + s * e, qd, qdd, f_ext=f_ext) for s in (2, 1, -1, -2)]
        fd[:, k] = (-f[0] + 8 * f[1] - 8 * f[2] + f[3]) / (12 * h)
    close(dq, fd, 1e-9)


def test_state_space_is_the_exact_linearisation():
    robot = armkit.models.load("panda")
    q, qd, tau = (s[0] for s in states(robot, 1, 15))
    a, b = robot.state_space(q, qd, tau)
    dq, dqd, dtau = robot.forward_dynamics_derivatives(q, qd, tau)
    nq = robot.nq
    np.testing.assert_array_equal(a[nq:, :nq], dq)
    np.testing.assert_array_equal(a[nq:, nq:], dqd)
    np.testing.assert_array_equal(b[nq:], dtau)
    np.testing.assert_array_equal(a[:nq, nq:], np.eye(nq))


def random_system(rng, n, m, stable_shift=0.0):
    a = rng.uniform(-1, 1, (n, n)) + stable_shift * np.eye(n)
    b = rng.uniform(-1, 1, (n, m))
    lq = rng.uniform(-1, 1, (n, n))
    return a, b, lq @ lq.T + 0.1 * np.eye(n), np.diag(rng.uniform(0.1, 1.0, m))


def test_riccati_matches_scipy():
    rng = np.random.default_rng(16)
    for n, m in [(1, 1), (4, 2), (14, 7)]:
        a, b, q, r = random_system(rng, n, m)
        want = scipy_linalg.solve_continuous_are(a, b, q, r)
        close(armkit.optimize.solve_continuous_are(a, b, q, r), want, 1e-9)
        ad = a * 0.5 + np.eye(n)
        want = scipy_linalg.solve_discrete_are(ad, b, q, r)
        close(armkit.optimize.solve_discrete_are(ad, b, q, r), want, 1e-9)
    with pytest.raises(armkit.ArmkitError):
        armkit.optimize.solve_continuous_are(np.eye(2), np.zeros((2, 1)), np.eye(2), np.eye(1))


def panda_lqr(dt=None):
    robot = armkit.models.load("panda")
    nq = robot.nq
    q_ref = np.array([0.3, -0.4, 0.2, -1.8, 0.1, 1.5, 0.6])[:nq]
    Q = np.diag(np.r_[np.full(nq, 100.0), np.full(nq, 1.0)])
    R = 0.01 * np.eye(nq)
    return robot, q_ref, Q, R, LQR(robot, reference=q_ref, Q=Q, R=R, dt=dt)


def test_lqr_gain_matches_scipy():
    robot, q_ref, Q, R, lqr = panda_lqr()
    nq = robot.nq
    a, b = robot.state_space(q_ref, np.zeros(nq), robot.gravity_torques(q_ref))
    p = scipy_linalg.solve_continuous_are(a, b, Q, R)
    assert lqr.gain.shape == (nq, 2 * nq)
    close(lqr.gain, np.linalg.solve(R, b.T @ p), 1e-8)
    poles = lqr.closed_loop_poles
    assert poles.shape == (2 * nq,) and np.all(poles.real < 0)
    close(np.sort_complex(poles), np.sort_complex(np.linalg.eigvals(a - b @ lqr.gain)), 1e-8)
    # discrete design for a 1 kHz loop against scipy's DARE on the zero-order-hold model
    robot, q_ref, Q, R, dlqr = panda_lqr(dt=1e-3)
    z = np.zeros((3 * nq, 3 * nq))
    z[: 2 * nq, : 2 * nq], z[: 2 * nq, 2 * nq :] = a * 1e-3, b * 1e-3
    e = scipy_linalg.expm(z)
    ad, bd = e[: 2 * nq, : 2 * nq], e[: 2 * nq, 2 * nq :]
    p = scipy_linalg.solve_discrete_are(ad, bd, Q, R)
    close(dlqr.gain, np.linalg.solve(R + bd.T @ p @ bd, bd.T @ p @ ad), 1e-7)
    assert np.all(np.abs(dlqr.closed_loop_poles) < 1)


def test_lqr_law_simulation_and_pickle():
    robot, q_ref, Q, R, lqr = panda_lqr(dt=1e-3)
    nq = robot.nq
    g = robot.gravity_torques(q_ref)
    np.testing.assert_allclose(lqr(0.0, q_ref, np.zeros(nq)), g, atol=1e-12)
    dx = np.r_[np.full(nq, 0.05), np.full(nq, -0.1)]
    np.testing.assert_allclose(lqr(0.0, q_ref + dx[:nq], dx[nq:]), g - lqr.gain @ dx, atol=1e-10)
    sim = armkit.Simulation(robot, dt=1e-3, integrator="rk4", damping=0.0, friction=0.0, limits=False, saturate=False)
    sim.run(3.0, controller=lqr, q0=q_ref + 0.1)
    assert np.abs(sim.q - q_ref).max() < 1e-6
    again = pickle.loads(pickle.dumps(lqr))
    assert type(again) is LQR
    np.testing.assert_array_equal(again.gain, lqr.gain)
    with pytest.raises(armkit.ArmkitError):
        LQR(robot, reference=q_ref, Q=Q, R=-np.eye(nq))
