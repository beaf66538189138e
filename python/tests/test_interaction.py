"""Interaction controllers in `armkit.Simulation` (the project's simulator: RK4, a `Plane` table, a
`ForceTorqueSensor` on the tool): impedance settles at `predicted_contact_force` for three environment
stiffnesses, direct force holds 10 N with a noisy biased sensor, admittance yields by K^-1 F against a
wall and under a known push, hybrid force/motion holds 10 N while following a 20 cm line on a wall, and the demo's chain (OSC
descent, impedance contact, hybrid hold) runs in the simulator."""

import numpy as np
import pytest

import armkit
from armkit import control
from armkit.sim import ForceTorqueSensor, Plane, Pulse

Q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785])
TCP = "panda_hand_tcp"


@pytest.fixture(scope="module")
def robot():
    return armkit.models.load("panda")


def table_sim(robot, k_e, below=0.01, sensor=None):
    p0 = np.asarray(robot.fk(Q0))
    z0 = p0[2, 3] - below
    plane = Plane(point=[0.0, 0.0, z0], normal=[0.0, 0.0, 1.0], stiffness=k_e, damping=0.5)
    sim = armkit.Simulation(robot, dt=1e-3, integrator="rk4", contacts=[plane],
                            sensor=sensor or ForceTorqueSensor(frame=TCP))
    return sim, p0, z0


@pytest.mark.parametrize("k_e", [1e3, 1e4, 1e5])
def test_impedance_settles_at_the_predicted_force(robot, k_e):
    sim, p0, z0 = table_sim(robot, k_e)
    k, pen = 500.0, 0.02
    ref = p0.copy()
    ref[2, 3] = z0 - pen
    g = control.impedance_gains(np.r_[[k] * 3, [50.0] * 3], 0.8, np.r_[[2.0] * 3, [0.05] * 3])
    ctrl = control.Impedance(robot, reference=ref, posture=Q0, **g)
    log = sim.run(3.0, ctrl, q0=Q0)
    f = log.contact_wrench[log.t > 2.5, 2].mean()
    pred = control.predicted_contact_force(k, k_e, pen)["force"]
    assert abs(f - pred) < 0.02 * pred, (f, pred)


def test_direct_force_with_a_noisy_biased_sensor_holds_10n(robot):
    bias = np.array([0.0, 0.0, 2.0, 0.0, 0.0, 0.0])
    sensor = ForceTorqueSensor(frame=TCP, bias=bias, noise_std=1.0, seed=3)
    sim, p0, _ = table_sim(robot, 1e4, below=0.005, sensor=sensor)
    ctrl = control.DirectForce(robot, force=10.0, direction=[0, 0, -1], reference=p0, posture=Q0,
                               force_filter=15.0, force_bias=bias)
    log = sim.run(3.0, ctrl, q0=Q0)
    f = log.contact_wrench[:, 2]
    first = np.argmax(f > 0)
    assert f[first] > 0 and np.all(f[first:] > 0), "lost contact"
    assert abs(f[log.t > 2.0].mean() - 10.0) < 0.1


def test_admittance_yields_by_k_inverse_f_against_a_wall(robot):
    # a wall 1 cm beside the tool, the reference 2 cm into it; at rest the offset of the tool from its
    # reference is K^-1 F with F the wall's measured force
    p0 = np.asarray(robot.fk(Q0))
    y_wall = p0[1, 3] + 0.01
    wall = Plane(point=[0.0, y_wall, 0.0], normal=[0.0, -1.0, 0.0], stiffness=2e4, damping=0.5)
    sim = armkit.Simulation(robot, dt=1e-3, integrator="rk4", contacts=[wall], sensor=ForceTorqueSensor(frame=TCP))
    ref = p0.copy()
    ref[1, 3] = y_wall + 0.02
    k = 1000.0
    g = control.impedance_gains(np.r_[[k] * 3, [50.0] * 3], 1.0, np.r_[[2.0] * 3, [0.1] * 3])
    ctrl = control.Admittance(robot, reference=ref, posture=Q0, **g)
    log = sim.run(3.0, ctrl, q0=Q0)
    f_y = log.contact_wrench[-1, 1]
    assert f_y < -5.0  # the wall pushes the tool back along -y
    dy = log.ee_pose[-1, 1, 3] - ref[1, 3]
    assert abs(dy - f_y / k) < 0.01 * abs(f_y / k), (dy, f_y / k)
    np.testing.assert_allclose(ctrl.task_diagnostics()["offset"][1], f_y / k, rtol=0.01)
    # the series-spring prediction of the force as well
    pred = control.predicted_contact_force(k, 2e4, 0.02)["force"]
    assert abs(-f_y - pred) < 0.02 * pred


def test_the_demo_chain_runs_in_the_simulator(robot):
    # OSC descent to 5 mm above the table, impedance contact, hybrid hold at 10 N
    sim, p0, z0 = table_sim(robot, 1e4, below=0.05)
    above = p0.copy()
    above[2, 3] = z0 + 0.005
    osc = control.OperationalSpace(robot, kp=100.0, reference=above, posture=Q0)
    log = sim.run(1.5, osc, q0=Q0)
    assert abs(log.ee_pose[-1, 2, 3] - above[2, 3]) < 1e-3
    q1, qd1 = log.q[-1], log.qd[-1]
    ref = above.copy()
    ref[2, 3] = z0 - 0.02
    imp = control.Impedance(robot, reference=ref, posture=Q0, **control.impedance_gains(500.0, 0.8, 2.0))
    log = sim.run(2.0, imp, q0=q1, qd0=qd1)
    assert log.contact_wrench[-1, 2] > 5.0
    hyb = control.HybridForceMotion(robot, force=-10.0, reference=above, posture=Q0)
    log = sim.run(2.0, hyb, q0=log.q[-1], qd0=log.qd[-1])
    assert abs(log.contact_wrench[-1, 2] - 10.0) < 0.1


def test_hybrid_force_motion_holds_10n_while_following_a_20cm_line_on_a_wall(robot):
    # a wall 1 cm beside the tool (normal -y, friction 0.3); the task frame's z is world +y (into the wall):
    # force control along it, operational-space motion along the line (world x) and z
    p0 = np.asarray(robot.fk(Q0))
    y_wall = p0[1, 3] + 0.01
    wall = Plane(point=[0.0, y_wall, 0.0], normal=[0.0, -1.0, 0.0], stiffness=2e4, damping=0.5, friction=0.3)
    sim = armkit.Simulation(robot, dt=1e-3, integrator="rk4", contacts=[wall], sensor=ForceTorqueSensor(frame=TCP))
    end = p0.copy()
    end[0, 3] += 0.2
    line = armkit.trajectory.line(p0, end, 3.0)
    world_from_task = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
    hyb = control.HybridForceMotion(robot, force=10.0, reference=line, task_frame=world_from_task, posture=Q0)
    log = sim.run(4.0, hyb, q0=Q0)
    touching = log.t > 1.0  # contact is made at about 0.17 s
    f_wall = -log.contact_wrench[:, 1]
    assert np.all(f_wall[np.argmax(f_wall > 0):] > 0), "lost contact with the wall"
    assert abs(f_wall[touching].mean() - 10.0) < 0.1 and np.abs(f_wall[touching] - 10.0).max() < 0.5
    T, _, _ = line.sample(log.t)
    err = log.ee_pose[:, :3, 3] - T[:, :3, 3]
    assert np.abs(err[touching][:, [0, 2]]).max() < 1e-3, "position error along the wall"
    assert abs(log.ee_pose[-1, 0, 3] - end[0, 3]) < 1e-3


def test_admittance_displaces_by_k_inverse_f_under_a_known_push(robot):
    # a hand pushes the tool with a known force (a `Pulse` on the TCP, read by the F/T sensor): the
    # compliant reference and the tool settle K^-1 F away from the reference
    p0 = np.asarray(robot.fk(Q0))
    push = np.array([0.0, 6.0, -4.0, 0.0, 0.0, 0.0])
    sim = armkit.Simulation(robot, dt=1e-3, integrator="rk4", sensor=ForceTorqueSensor(frame=TCP),
                            disturbances=[Pulse(TCP, push, 0.2, 10.0)])
    k = 1000.0
    g = control.impedance_gains(np.r_[[k] * 3, [50.0] * 3], 1.0, np.r_[[2.0] * 3, [0.1] * 3])
    ctrl = control.Admittance(robot, reference=p0, posture=Q0, **g)
    log = sim.run(3.0, ctrl, q0=Q0)
    expected = push[:3] / k
    np.testing.assert_allclose(log.ee_pose[-1, :3, 3] - p0[:3, 3], expected, atol=1e-3 * np.abs(expected).max())
    np.testing.assert_allclose(ctrl.task_diagnostics()["offset"][:3], expected, atol=1e-6)
