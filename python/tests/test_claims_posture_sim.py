"""Issue 16 item 4: the dynamically consistent posture task leaves the tool still in `armkit.Simulation`
(what users run: the torque held over each step), to within a residual that is first order in dt.

The identity J H^-1 N^T = 0 (Khatib 1987) holds for the continuous-time law; with the torque held over a
step the posture torque computed at the step's start acts on a configuration that has moved, so the tool
moves O(dt). Measured (Panda, 1.5 s, posture step of 0.5 rad along the self-motion): semi-implicit Euler
5.74e-6 m at dt = 1 ms, 2.87e-6 m at 0.5 ms; RK4 1.74e-6 m / 8.7e-7 m; the kinematic projector moves the
tool 2.1e-3 m at every dt. A wrong projector leaves a residual that does not shrink with dt.
"""

import numpy as np
import pytest

import armkit
from armkit import control

Q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785])
# the largest tool motion per second of step, 10x the measured 5.74e-3 m/s (semi-implicit Euler) and
# 1.74e-3 m/s (RK4)
BOUND_PER_DT = {"semi_implicit_euler": 5.7e-2, "rk4": 1.7e-2}


@pytest.fixture(scope="module")
def robot():
    return armkit.models.load("panda")


def tool_motion(robot, dt, integrator, projector):
    p0 = np.asarray(robot.fk(Q0))
    # the posture target: half a radian along the self-motion (the null space of the 6x7 Jacobian)
    n = np.linalg.svd(np.asarray(robot.jacobian(Q0)))[2][-1]
    c = control.OperationalSpace(robot, kp=100.0, kd=20.0, reference=p0, posture=Q0 + 0.5 * n, posture_gain=30.0,
                                 posture_damping=10.0, projector=projector)
    log = armkit.Simulation(robot, dt=dt, integrator=integrator).run(1.5, c, q0=Q0)
    elbow = lambda q: np.asarray(robot.fk(q, "panda_link4"))[:3, 3]  # noqa: E731
    tool = np.linalg.norm(log.ee_pose[:, :3, 3] - p0[:3, 3], axis=1).max()
    return tool, np.linalg.norm(elbow(log.q[-1]) - elbow(Q0))


@pytest.mark.parametrize("integrator", ["semi_implicit_euler", "rk4"])
def test_dynamically_consistent_posture_moves_the_tool_first_order_in_dt(robot, integrator):
    moved = {}
    for dt in (1e-3, 5e-4):
        moved[dt], elbow = tool_motion(robot, dt, integrator, "dynamic")
        assert elbow > 0.02, f"the posture task moved the elbow only {elbow} m"
        assert moved[dt] < BOUND_PER_DT[integrator] * dt, f"{integrator}, dt = {dt}: the tool moved {moved[dt]} m"
    # first order: halving dt halves the residual (measured ratio 2.000)
    ratio = moved[1e-3] / moved[5e-4]
    assert 1.8 < ratio < 2.2, f"tool motion {moved}: ratio {ratio}, not first order in dt"


def test_kinematic_projector_moves_the_tool_whatever_the_step(robot):
    moved, elbow = tool_motion(robot, 1e-3, "semi_implicit_euler", "kinematic")
    # measured 2.13e-3 m
    assert 1e-3 < moved < 5e-3 and elbow > 0.02
