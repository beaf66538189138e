"""Issue 16 item 5: impedance with force feedback shapes the apparent inertia. At rest at the reference, a
wrench F on the tool accelerates it by M_d^-1 F (the designed inertia), not by Lambda^-1 F = J H^-1 J^T F
(the arm's own task inertia, what the law without force feedback gives).

Two oracles, both independent of the controller's code: one step of the law with the sensor reading F
through `robot.forward_dynamics` with F applied at the tool, and the first logged row of a `Pulse` in
`armkit.Simulation` with an F/T sensor. Measured: 2e-14 relative (both), against a difference of order 1
between M_d^-1 F and Lambda^-1 F.
"""

import numpy as np
import pytest

import armkit
from armkit import control, sim

Q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785])
TOOL = "panda_hand_tcp"
F = np.array([3.0, -2.0, 5.0, 0.1, 0.05, -0.1])  # world axes, moment about the tool's origin
MD = np.diag([2.0, 2.0, 2.0, 0.05, 0.05, 0.05])
TOL = 1e-12  # relative; measured 2.1e-14


@pytest.fixture(scope="module")
def robot():
    return armkit.models.load("panda")


def impedance(robot, shaped):
    kw = dict(stiffness=np.diag([500.0] * 3 + [50.0] * 3), damping=np.diag([60.0] * 3 + [3.0] * 3),
              reference=np.asarray(robot.fk(Q0)), posture=Q0)
    return control.Impedance(robot, inertia=MD, **kw) if shaped else control.Impedance(robot, **kw)


def expected(robot, shaped):
    if shaped:
        return np.linalg.solve(MD, F)
    J = np.asarray(robot.jacobian(Q0, TOOL))
    return J @ np.linalg.solve(np.asarray(robot.mass_matrix(Q0)), J.T @ F)


def rel(a, b):
    return np.abs(a - b).max() / np.abs(b).max()


@pytest.mark.parametrize("shaped", [True, False])
def test_one_step_onset_acceleration(robot, shaped):
    R = np.asarray(robot.fk(Q0, TOOL))[:3, :3]
    # the sensor reads F in its own axes
    tau = impedance(robot, shaped).task_compute(0.0, Q0, np.zeros(7), wrench=np.r_[R.T @ F[:3], R.T @ F[3:]])
    qdd = np.asarray(robot.forward_dynamics(Q0, np.zeros(7), tau, f_ext={TOOL: F}))
    # at rest the tool's acceleration is J qdd
    a = np.asarray(robot.jacobian(Q0, TOOL)) @ qdd
    assert rel(a, expected(robot, shaped)) < TOL
    assert rel(a, expected(robot, not shaped)) > 0.5


@pytest.mark.parametrize("shaped", [True, False])
def test_pulse_in_the_simulator_starts_with_the_designed_inertia(robot, shaped):
    s = armkit.Simulation(robot, dt=1e-3, sensor=sim.ForceTorqueSensor(TOOL), disturbances=[sim.Pulse(TOOL, F, 0.05, 0.06)])
    log = s.run(0.06, impedance(robot, shaped), q0=Q0)
    i = int(np.argmin(np.abs(log.t - 0.05)))
    assert np.abs(log.qd[i]).max() < 1e-12, "not at rest when the pulse starts"
    a = np.asarray(robot.frame_acceleration(log.q[i], log.qd[i], log.qdd[i], TOOL))
    assert rel(a, expected(robot, shaped)) < TOL
    assert rel(a, expected(robot, not shaped)) > 0.5
    # the step before: still at rest
    assert np.abs(log.qdd[i - 1]).max() < 1e-9
