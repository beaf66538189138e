"""The joint-space controllers' textbook claims, checked in `armkit.Simulation` (RK4, no joint damping,
friction, limits or saturation unless a test says so; the controller runs in the fast path):

- PD settles where `pd_equilibrium` says (1e-6 rad), the error largest where the gravity load is;
- PD + gravity settles at the reference; PID removes PD's error;
- computed torque with the exact model: the error follows e'' + Kd e' + Kp e = 0 (the analytic solution),
  the zero-order-hold deviation shrinks linearly with dt; with a 20 % heavier last link it settles at the
  closed-form offset Kp e = H_hat^-1 (g - g_hat);
- ID feed-forward + PD tracks a fast quintic better than PD + gravity;
- anti-windup overshoots less than plain PID when the torque saturates;
- independent joint control: acceleration feed-forward tracks better than none, the coupling left as a
  disturbance that computed torque cancels;
- the torques the simulator applies are the controller's own `ctrl(t, q, qd)`.
"""

import numpy as np
import pytest

import armkit
from armkit.control import (
    PD,
    PID,
    ComputedTorque,
    Decentralized,
    InverseDynamicsFeedForward,
    PDGravity,
    gains,
    pd_equilibrium,
)

IDEAL = dict(integrator="rk4", damping=0.0, friction=0.0, limits=False, saturate=False)


@pytest.fixture(scope="module")
def panda():
    return armkit.models.load("panda")


def panda_ref(robot):
    q = robot.neutral().copy()
    q[:7] = [0.3, -0.4, 0.2, -1.8, 0.1, 1.5, 0.6]
    return q


def run(robot, ctrl, q0, duration, dt=1e-3, **options):
    sim = armkit.Simulation(robot, dt=dt, **{**IDEAL, **options})
    log = sim.run(duration, controller=ctrl, q0=q0)
    return sim, log


def test_pd_settles_at_the_pd_equilibrium(panda):
    q_ref = panda_ref(panda)
    kp, kd = gains(6.0, 1.0, robot=panda, q=q_ref)
    q_eq = pd_equilibrium(panda, kp, q_ref)
    sim, _ = run(panda, PD(panda, kp=kp, kd=kd, reference=q_ref), q_ref, 12.0)
    assert np.max(np.abs(sim.q - q_eq)) < 1e-6
    assert np.max(np.abs(q_ref - q_eq)) > 1e-2
    # equal stiffness: the largest error at the joint with the largest gravity load
    j = np.diag(panda.mass_matrix(q_ref))
    pd = PD(panda, kp=300.0, kd=2.0 * np.sqrt(300.0 * j), reference=q_ref)
    sim, _ = run(panda, pd, q_ref, 12.0)
    e = q_ref - sim.q
    assert np.argmax(np.abs(e)) == np.argmax(np.abs(panda.gravity_torques(q_ref)))
    np.testing.assert_allclose(sim.q, pd_equilibrium(panda, 300.0, q_ref), atol=1e-6)


def test_pd_gravity_settles_at_the_reference_and_pid_removes_pd_error(panda):
    q_ref = panda_ref(panda)
    kp, kd = gains(10.0, 1.0, robot=panda, q=q_ref)
    sim, _ = run(panda, PDGravity(panda, kp=kp, kd=kd, reference=q_ref), panda.neutral(), 10.0)
    assert np.max(np.abs(sim.q - q_ref)) < 1e-6
    sim_pd, _ = run(panda, PD(panda, kp=kp, kd=kd, reference=q_ref), q_ref, 12.0)
    # Ki = 3 Kp: slowest closed-loop pole (closed_loop_poles) well inside the left half plane
    pid = PID(panda, kp=kp, ki=3.0 * kp, kd=kd, reference=q_ref)
    assert np.max(pid.closed_loop_poles(q_ref).real) < -1.0
    sim_pid, _ = run(panda, pid, q_ref, 12.0)
    assert np.max(np.abs(sim_pd.q - q_ref)) > 1e-2
    assert np.max(np.abs(sim_pid.q - q_ref)) < 1e-6


def ct_deviation(robot, q_ref, e0, omega, dt):
    """max_t |e(t) - e_exact(t)| / max|e0| for computed torque with Kp = w^2, Kd = 2 w."""
    kp, kd = gains(omega, 1.0)
    ctrl = ComputedTorque(robot, kp=kp, kd=kd, reference=q_ref)
    sim, log = run(robot, ctrl, q_ref - e0, 1.5, dt=dt)
    t = log.t[:, None]
    exact = (e0 + omega * e0 * t) * np.exp(-omega * t)
    return np.max(np.abs((q_ref - log.q) - exact)) / np.max(np.abs(e0))


def test_computed_torque_follows_the_error_ode_with_a_deviation_linear_in_dt(panda):
    q_ref = panda_ref(panda)
    e0 = np.array([0.2, 0.15, 0.1, 0.05, 0.0, -0.05, -0.1])[: panda.nq]
    devs = [ct_deviation(panda, q_ref, e0, 5.0, dt) for dt in (4e-4, 2e-4, 1e-4)]
    ratios = np.array(devs[:-1]) / np.array(devs[1:])
    assert np.all((ratios > 1.8) & (ratios < 2.2)), (devs, ratios)
    assert devs[-1] < 1e-2


def test_computed_torque_with_a_heavier_last_link(panda):
    q_ref = panda_ref(panda)
    believed = panda.with_scaled_link("panda_link7", 1.2)
    w = 8.0
    kp, kd = gains(w, 1.0)
    sim, _ = run(panda, ComputedTorque(believed, kp=kp, kd=kd, reference=q_ref), q_ref - 0.3, 8.0)
    q = sim.q
    # at rest: g_hat(q) + H_hat(q) Kp e = g(q)
    predicted = np.linalg.solve(believed.mass_matrix(q), panda.gravity_torques(q) - believed.gravity_torques(q)) / kp
    np.testing.assert_allclose(q_ref - q, predicted, atol=1e-7)
    assert np.max(np.abs(q_ref - q)) < 0.05


def test_id_feed_forward_tracks_a_fast_quintic_better_than_pd_gravity(panda):
    q1 = panda_ref(panda)
    q0 = q1 - 0.8
    traj = armkit.trajectory.quintic(q0, q1, 0.6)
    kp, kd = gains(10.0, 1.0, robot=panda, q=q1)
    errors = {}
    for cls in (PDGravity, InverseDynamicsFeedForward):
        sim, log = run(panda, cls(panda, kp=kp, kd=kd, reference=traj), q0, 1.5)
        q_d = traj.sample(log.t)[0]
        errors[cls.__name__] = np.max(np.abs(q_d - log.q))
        np.testing.assert_allclose(log.error, q_d - log.q, atol=1e-12)
    assert errors["InverseDynamicsFeedForward"] < 0.2 * errors["PDGravity"], errors


def test_anti_windup_overshoots_less_under_saturation():
    robot = armkit.models.load("planar2r")  # horizontal: only the torque limit acts
    q_ref = np.array([1.2, 0.0])
    overshoot = {}
    for scheme in ("none", "clamping", "back_calculation"):
        pid = PID(robot, kp=60.0, ki=80.0, kd=15.0, reference=q_ref, anti_windup=scheme, tau_max=8.0)
        sim, log = run(robot, pid, np.zeros(2), 8.0)
        overshoot[scheme] = np.max(log.q[:, 0] - q_ref[0])
        assert np.max(np.abs(log.tau_cmd)) <= 8.0 + 1e-12
    assert overshoot["none"] > 0.05, overshoot
    assert overshoot["clamping"] < 0.5 * overshoot["none"], overshoot
    assert overshoot["back_calculation"] < 0.5 * overshoot["none"], overshoot


def test_decentralized_coupling_acts_as_a_disturbance():
    # without gravity the only disturbance of independent joint control is the coupling (off-diagonal
    # inertia, Coriolis and centrifugal torques, H_kk varying along the path)
    robot = armkit.models.load("panda")
    robot.gravity = [0.0, 0.0, 0.0]
    q1 = panda_ref(robot)
    q0 = q1 - 0.5
    traj = armkit.trajectory.quintic(q0, q1, 1.0)
    errors = {}
    for ff in ("none", "acceleration"):
        ctrl = Decentralized(robot, omega_n=10.0, zeta=1.0, reference=traj, q_nominal=q1, feedforward=ff)
        sim, log = run(robot, ctrl, q0, 1.5)
        errors[ff] = np.max(np.abs(traj.sample(log.t)[0] - log.q))
    kp, kd = gains(10.0, 1.0)
    sim, log = run(robot, ComputedTorque(robot, kp=kp, kd=kd, reference=traj), q0, 1.5)
    errors["computed_torque"] = np.max(np.abs(traj.sample(log.t)[0] - log.q))
    # feed-forward of J_k qdd_d helps; what remains is the coupling, which computed torque cancels
    assert errors["acceleration"] < 0.9 * errors["none"], errors
    assert errors["computed_torque"] < 0.01 * errors["acceleration"], errors


def test_the_simulator_applies_the_controllers_own_torque(panda):
    q_ref = panda_ref(panda)
    kp, kd = gains(6.0, 0.7)
    ctrl = ComputedTorque(panda, kp=kp, kd=kd, reference=q_ref)
    sim, log = run(panda, ctrl, q_ref - 0.2, 0.2)
    twin = ComputedTorque(panda, kp=kp, kd=kd, reference=q_ref)
    for k in range(0, len(log), 37):
        np.testing.assert_allclose(log.tau_cmd[k], twin(log.t[k], log.q[k], log.qd[k]), rtol=1e-12, atol=1e-10)
