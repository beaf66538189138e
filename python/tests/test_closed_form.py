"""Closed-form kinematics of planar arms: FK and Jacobian of the planar 2R and 3R, in every reference."""

import numpy as np
import pytest

import armkit
from conftest import planar3r

# link lengths: the embedded arms' (models/planar2r.urdf, planar3r.urdf) and the DH table of conftest
LINKS = {"planar2r": [1.0, 0.8], "planar3r": [1.0, 0.8, 0.5], "dh_planar3r": [0.5, 0.4, 0.3]}


def planar_closed_form(lengths, q):
    """Pose and world Jacobian of a planar arm in the xy plane (joint axes along z)."""
    phi = np.cumsum(q)
    x = np.sum(lengths * np.cos(phi))
    y = np.sum(lengths * np.sin(phi))
    pose = np.eye(4)
    c, s = np.cos(phi[-1]), np.sin(phi[-1])
    pose[:2, :2] = [[c, -s], [s, c]]
    pose[:2, 3] = [x, y]
    jac = np.zeros((6, len(q)))
    for k in range(len(q)):
        jac[0, k] = -np.sum(lengths[k:] * np.sin(phi[k:]))
        jac[1, k] = np.sum(lengths[k:] * np.cos(phi[k:]))
        jac[5, k] = 1.0
    return pose, jac


@pytest.mark.parametrize("name", ["planar2r", "planar3r", "dh_planar3r"])
def test_planar_arms(name, rng):
    robot = planar3r() if name == "dh_planar3r" else armkit.models.load(name)
    lengths = np.array(LINKS[name])
    for q in rng.uniform(-np.pi, np.pi, size=(20, robot.nq)):
        pose, jac = planar_closed_form(lengths, q)
        np.testing.assert_allclose(robot.fk(q), pose, atol=1e-12)
        np.testing.assert_allclose(robot.jacobian(q), jac, atol=1e-12)
        # local: rotate into the tool axes; spatial: v_0 = v_p + p x w
        r, p = pose[:3, :3], pose[:3, 3]
        np.testing.assert_allclose(robot.jacobian(q, reference="local"),
                                   np.vstack([r.T @ jac[:3], r.T @ jac[3:]]), atol=1e-12)
        spatial = jac.copy()
        spatial[:3] += np.cross(p, jac[3:].T).T
        np.testing.assert_allclose(robot.jacobian(q, reference="spatial"), spatial, atol=1e-12)
        # the tip speed of a 2R/3R is J qd; its acceleration has the centripetal term
        qd = rng.normal(size=robot.nq)
        np.testing.assert_allclose(robot.frame_velocity(q, qd), jac @ qd, atol=1e-12)
        phi, w = np.cumsum(q), np.cumsum(qd)
        acc_x = -np.sum(lengths * np.cos(phi) * w**2)
        acc_y = -np.sum(lengths * np.sin(phi) * w**2)
        np.testing.assert_allclose(robot.frame_acceleration(q, qd, np.zeros(robot.nq))[:2], [acc_x, acc_y],
                                   atol=1e-12)


def test_modified_dh_matches_standard_for_planar_arms(rng):
    # Craig's convention puts a_{i-1} before joint i: the same planar arm, with a tool offset on the
    # last link, is written with the lengths shifted by one row.
    std = planar3r()
    mod = armkit.Robot.from_dh(
        [(0.0, 0.0, 0.0, 0.0), (0.5, 0.0, 0.0, 0.0), (0.4, 0.0, 0.0, 0.0)], convention="modified"
    )
    tool = np.eye(4)
    tool[0, 3] = 0.3
    mod.add_frame("tool", mod.end_effector, tool)
    for q in rng.uniform(-3, 3, size=(10, 3)):
        np.testing.assert_allclose(mod.fk(q, "tool"), std.fk(q), atol=1e-12)
        np.testing.assert_allclose(mod.jacobian(q, "tool"), std.jacobian(q), atol=1e-12)


def test_prismatic_dh_row():
    robot = armkit.Robot.from_dh([dict(a=0.0, alpha=0.0, d=0.2, theta=0.0, type="prismatic",
                                       lower=-0.1, upper=0.5, velocity=0.3, effort=100.0)])
    np.testing.assert_allclose(robot.fk([0.25])[:3, 3], [0, 0, 0.45], atol=1e-15)
    np.testing.assert_allclose(robot.jacobian([0.25]), [[0], [0], [1], [0], [0], [0]], atol=1e-15)
    np.testing.assert_array_equal(robot.lower, [-0.1])
    np.testing.assert_array_equal(robot.upper, [0.5])
    np.testing.assert_array_equal(robot.velocity_limits, [0.3])
    np.testing.assert_array_equal(robot.effort_limits, [100.0])
