"""Contact moments and the Hunt-Crossley law (issue 16 item 9): an offset sphere on the planar 2R's tool hits a
wall; at every logged row in contact, `contact_wrench` is the documented law recomputed here from the logged
pose and twist, F_n = max(0, k d^p (1 + c d_dot)), F_t = -mu F_n v_t / sqrt(|v_t|^2 + v_s^2), moment
(x - o) x F about the tool origin; and the logged acceleration is H^-1 (tau - h + J^T [F; (x - o) x F]), so
the moment the dynamics receives has the right sign and lever arm."""

import numpy as np

import armkit
from armkit.sim import ContactPoint, Plane

K, C, MU, P_EXP, VS = 2e4, 0.8, 0.4, 1.5, 0.01
OFFSET, RADIUS = np.array([0.05, 0.12, 0.0]), 0.03
POINT, NORMAL = np.array([1.72, 0.0, 0.0]), np.array([-1.0, 0.0, 0.0])


def run():
    robot = armkit.models.load("planar2r")
    sim = armkit.Simulation(robot, dt=1e-4, contacts=[Plane(POINT, NORMAL, K, C, MU, P_EXP)],
                            contact_frames=[ContactPoint("tool", OFFSET, RADIUS)], damping=0.0, friction=0.0,
                            limits=False, saturate=False, friction_velocity=VS)
    law = lambda t, q, qd, s: np.array([-3.0, 1.0])  # noqa: E731  pushes the tool into the wall
    return robot, sim.run(0.3, controller=law, q0=[0.45, -0.1], qd0=[-1.5, 0.5])


def expected_wrench(pose, twist):
    """The law at one row: the force and its moment about the tool origin (world axes)."""
    o, R = pose[:3, 3], pose[:3, :3]
    s = o + R @ OFFSET
    d = RADIUS - NORMAL @ (s - POINT)
    if d <= 0.0:
        return None, 0.0
    x = s - RADIUS * NORMAL
    v_x = twist[:3] + np.cross(twist[3:], x - o)
    d_dot = -NORMAL @ v_x
    f_n = max(0.0, K * d**P_EXP * (1.0 + C * d_dot))
    v_t = v_x - NORMAL * (NORMAL @ v_x)
    f = NORMAL * f_n - MU * f_n * v_t / np.sqrt(v_t @ v_t + VS**2)
    return np.concatenate([f, np.cross(x - o, f)]), C * d_dot


def test_contact_wrench_follows_the_hunt_crossley_law_with_its_moment():
    robot, log = run()
    rows, rates = [], []
    for i in range(len(log)):
        w, rate = expected_wrench(log.ee_pose[i], log.ee_twist[i])
        if w is None:
            assert np.all(log.contact_wrench[i] == 0.0), i
            continue
        rows.append(i)
        rates.append(abs(rate))
        scale = np.abs(w[:3]).max()
        np.testing.assert_allclose(log.contact_wrench[i], w, rtol=0, atol=1e-9 * scale + 1e-12)
    assert len(rows) > 200, "the sphere should stay in contact for a while"
    # the damping term matters at some rows: Kelvin-Voigt or a law without (1 + c d_dot) would differ
    assert max(rates) > 0.05
    # the moment is not negligible: the offset sphere's lever arm
    assert np.abs(log.contact_wrench[rows, 5]).max() > 0.05 * np.abs(log.contact_wrench[rows, :2]).max()


def test_the_dynamics_receive_the_contact_moment():
    robot, log = run()
    checked = 0
    for i in range(0, len(log), 7):
        w, _ = expected_wrench(log.ee_pose[i], log.ee_twist[i])
        if w is None:
            continue
        q, qd = log.q[i], log.qd[i]
        J = robot.jacobian(q)  # world reference: the origin's velocity and the angular velocity
        h = robot.inverse_dynamics(q, qd, np.zeros(2))
        qdd = np.linalg.solve(robot.mass_matrix(q), log.tau[i] - h + J.T @ w)
        np.testing.assert_allclose(log.qdd[i], qdd, rtol=1e-9, atol=1e-9)
        # with the moment's sign flipped the accelerations would differ visibly
        flipped = w.copy()
        flipped[3:] *= -1.0
        wrong = np.linalg.solve(robot.mass_matrix(q), log.tau[i] - h + J.T @ flipped)
        checked += np.abs(wrong - log.qdd[i]).max() > 1e-3
    assert checked > 20
