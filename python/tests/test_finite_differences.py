"""Jacobians (all three references), their time derivatives, frame velocities and accelerations, and
the analytic Jacobian against finite differences of fk, on every robot under test.

Tolerances are what central differences with h = 1e-6 allow: truncation O(h^2) ~ 1e-12 and rounding
~ 1e-16 |x| / h ~ 1e-10 per entry, so 1e-9 on J and 1e-8 on Jdot (a difference of Jacobians along qd,
|qd| ~ 3) and on the Euler-rate rows (amplified by the Euler map away from its singularities)."""

import numpy as np
import pytest

import armkit
from conftest import (
    ERD_ARMS,
    all_model_robots,
    fd_jacobian_world,
    load_erd,
    robot_id,
    world_to_reference,
)

MODEL_ROBOTS = all_model_robots()
REFS = ["world", "local", "spatial"]


def check_robot(robot, nconf=4, seed=0):
    rng = np.random.default_rng(seed)
    frames = sorted({robot.end_effector, robot.frame_names[len(robot.frame_names) // 2]})
    for q in robot.random_configurations(nconf, seed=seed):
        qd = rng.normal(size=robot.nq)
        qdd = rng.normal(size=robot.nq)
        for frame in frames:
            pose = robot.fk(q, frame)
            j_fd = fd_jacobian_world(robot, q, frame)
            for ref in REFS:
                jac = robot.jacobian(q, frame, reference=ref)
                np.testing.assert_allclose(jac, world_to_reference(j_fd, pose, ref), atol=1e-9,
                                           err_msg=f"{robot.name} {frame} {ref}")
                # Jdot = dJ/dt along qd
                h = 1e-6
                jd_fd = (robot.jacobian(q + h * qd, frame, ref) - robot.jacobian(q - h * qd, frame, ref)) / (2 * h)
                jd = robot.jacobian_dot(q, qd, frame, reference=ref)
                np.testing.assert_allclose(jd, jd_fd, atol=1e-8, err_msg=f"{robot.name} {frame} {ref} Jdot")
                # twist = J qd; acceleration = J qdd + Jdot qd
                np.testing.assert_allclose(robot.frame_velocity(q, qd, frame, reference=ref), jac @ qd,
                                           atol=1e-12)
                np.testing.assert_allclose(robot.frame_acceleration(q, qd, qdd, frame, reference=ref),
                                           jac @ qdd + jd @ qd, atol=1e-9)
            check_analytic(robot, q, frame)


def unwrap(d):
    return (d + np.pi) % (2 * np.pi) - np.pi


def check_analytic(robot, q, frame):
    for euler, to_angles in (("rpy", armkit.spatial.matrix_to_rpy), ("zyz", armkit.spatial.matrix_to_zyz)):
        angles = to_angles(robot.fk(q, frame)[:3, :3])
        middle = angles[1]
        if euler == "rpy" and abs(abs(middle) - np.pi / 2) < 0.2:
            continue
        if euler == "zyz" and (middle < 0.2 or middle > np.pi - 0.2):
            continue
        ja = robot.analytic_jacobian(q, frame, euler=euler)
        h = 1e-6
        fd = np.zeros_like(ja)
        for k in range(robot.nq):
            dq = np.zeros(robot.nq)
            dq[k] = h
            tp, tm = robot.fk(q + dq, frame), robot.fk(q - dq, frame)
            fd[:3, k] = (tp[:3, 3] - tm[:3, 3]) / (2 * h)
            fd[3:, k] = unwrap(to_angles(tp[:3, :3]) - to_angles(tm[:3, :3])) / (2 * h)
        np.testing.assert_allclose(ja, fd, atol=1e-8, err_msg=f"{robot.name} {frame} {euler}")


@pytest.mark.parametrize("robot", MODEL_ROBOTS, ids=robot_id)
def test_model_robots_against_finite_differences(robot):
    check_robot(robot)


@pytest.mark.parametrize("case", [c[0] for c in ERD_ARMS])
def test_urdf_robots_against_finite_differences(case):
    robot, _, _ = load_erd(case)
    check_robot(robot, nconf=3, seed=1)
