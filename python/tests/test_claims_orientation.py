"""Issue 16 items 18 and 17 (TaskSpacePD): every orientation error's vector against scipy's Rotation,
its rate against a finite difference of that vector along the motion, and the TaskSpacePD torque against
an independent numpy implementation of its law with those errors.

Oracles (none reads armkit's orientation code): with `R_e = R_d R^T`,
- quaternion: `2 sign(w) vec(q(R_e))` (the short way); angle_axis: `rotvec(R_e)` (a sin-scaled vector
  fails); rotation_matrix: `sin(theta) u` (the skew error, Siciliano et al. eq. 3.85);
- euler_rpy / euler_zyz: scipy's 'ZYX' (reversed to roll, pitch, yaw) and 'ZYZ' angles of R_d minus those
  of R, wrapped to (-pi, pi];
- the error rate: a central difference of the oracle's error along `q(t) = q + t qd` (for the world-axes
  errors at the reference, where their rate is exactly `-w`; for the Euler angles anywhere);
- TaskSpacePD: `tau = g(q) + D qd + F_c tanh(qd / 0.01) + J^T W (Kp e + Kd e')` (the URDF's friction),
  `W = diag(I, T^-T)` for the Euler angles with `T`
  (w = T phi') from finite differences of scipy's rotations, the identity otherwise.
"""

import numpy as np
import pytest

import armkit
from armkit import control
from conftest import require

Q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785])
KINDS = ["quaternion", "angle_axis", "rotation_matrix", "euler_rpy", "euler_zyz"]
EULER = {"euler_rpy": "ZYX", "euler_zyz": "ZYZ"}
H = 1e-6  # central-difference step (s or rad)


@pytest.fixture(scope="module")
def robot():
    return armkit.models.load("panda")


@pytest.fixture(scope="module")
def Rotation():
    return require("scipy.spatial.transform").Rotation


def wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def euler(Rotation, kind, R):
    ang = Rotation.from_matrix(R).as_euler(EULER[kind])
    return ang[::-1] if kind == "euler_rpy" else ang


def oracle_error(Rotation, kind, Rd, R):
    if kind in EULER:
        return wrap(euler(Rotation, kind, Rd) - euler(Rotation, kind, R))
    re = Rotation.from_matrix(Rd @ R.T)
    if kind == "quaternion":
        x, y, z, w = re.as_quat()
        return 2.0 * np.sign(w) * np.array([x, y, z])
    v = re.as_rotvec()
    if kind == "angle_axis":
        return v
    theta = np.linalg.norm(v)
    return np.sin(theta) * v / theta if theta > 0 else v


def rate_map(Rotation, kind, phi):
    """T(phi) with w = T phi' (world axes), column k by central differences of scipy's rotations."""
    seq = EULER[kind]
    order = (lambda p: p[::-1]) if kind == "euler_rpy" else (lambda p: p)
    R0 = Rotation.from_euler(seq, order(phi)).as_matrix()
    T = np.zeros((3, 3))
    for k in range(3):
        d = np.zeros(3)
        d[k] = H
        Rp = Rotation.from_euler(seq, order(phi + d)).as_matrix()
        Rm = Rotation.from_euler(seq, order(phi - d)).as_matrix()
        T[:, k] = (Rotation.from_matrix(Rp @ R0.T).as_rotvec() - Rotation.from_matrix(Rm @ R0.T).as_rotvec()) / (2 * H)
    return T


def cases(robot, n=6, seed=7):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        q = Q0 + rng.uniform(-0.4, 0.4, 7)
        # targets up to ~1.4 rad away, short of the quaternion's and angle-axis' antipodal switch
        yield q, rng.uniform(-1, 1, 7), np.asarray(robot.fk(Q0 + rng.uniform(-0.5, 0.5, 7)))


def diagnostics(robot, kind, q, qd, target):
    c = control.TaskSpacePD(robot, kp=100.0, kd=20.0, reference=target, orientation_error=kind)
    c.task_compute(0.0, q, qd)
    return c.task_diagnostics()


@pytest.mark.parametrize("kind", KINDS)
def test_orientation_error_vector_matches_scipy(robot, Rotation, kind):
    worst = 0.0
    for q, qd, target in cases(robot):
        X = np.asarray(robot.fk(q))
        e = diagnostics(robot, kind, q, qd, target)["error"]
        np.testing.assert_allclose(e[:3], target[:3, 3] - X[:3, 3], atol=1e-14)
        expected = oracle_error(Rotation, kind, target[:3, :3], X[:3, :3])
        worst = max(worst, np.abs(e[3:] - expected).max())
        if kind == "angle_axis":
            # the mutation the issue names: a sin-scaled angle-axis error is far from this oracle here
            theta = np.linalg.norm(expected)
            assert np.abs(np.sin(theta) * expected / theta - expected).max() > 1e-3
    # measured <= 3.3e-16 (world-axes errors), 8.9e-16 (Euler)
    assert worst < 1e-14, f"{kind}: {worst:.2e}"


@pytest.mark.parametrize("kind", KINDS)
def test_orientation_error_rate_is_the_time_derivative_of_the_error(robot, Rotation, kind):
    worst = 0.0
    for q, qd, target in cases(robot, seed=8):
        # the world-axes errors' rate is w_d - w, the derivative of the error where the error vanishes
        ref = target if kind in EULER else np.asarray(robot.fk(q))
        rate = diagnostics(robot, kind, q, qd, ref)["error_rate"]
        err = lambda t: oracle_error(Rotation, kind, ref[:3, :3], np.asarray(robot.fk(q + t * qd))[:3, :3])  # noqa: E731
        fd = wrap(err(H) - err(-H)) / (2 * H)
        worst = max(worst, np.abs(rate[3:] - fd).max() / max(1.0, np.abs(fd).max()))
        # the linear part: -v of the tool's origin
        np.testing.assert_allclose(rate[:3], -(np.asarray(robot.jacobian(q)) @ qd)[:3], atol=1e-12)
    # measured 2.3e-10 (world-axes errors) .. 4.2e-10 (Euler): the central difference's error
    assert worst < 5e-9, f"{kind}: {worst:.2e}"


@pytest.mark.parametrize("kind", KINDS)
def test_task_space_pd_torque_matches_an_independent_implementation(robot, Rotation, kind):
    kp = np.diag([300.0, 200.0, 250.0, 30.0, 20.0, 25.0])
    kd = np.diag([40.0, 30.0, 35.0, 4.0, 3.0, 3.5])
    worst = 0.0
    for q, qd, target in cases(robot, seed=9):
        X = np.asarray(robot.fk(q))
        J = np.asarray(robot.jacobian(q))
        e = np.r_[target[:3, 3] - X[:3, 3], oracle_error(Rotation, kind, target[:3, :3], X[:3, :3])]
        v = J @ qd
        if kind in EULER:
            T = rate_map(Rotation, kind, euler(Rotation, kind, X[:3, :3]))
            edot = np.r_[-v[:3], -np.linalg.solve(T, v[3:])]
            W = np.block([[np.eye(3), np.zeros((3, 3))], [np.zeros((3, 3)), np.linalg.inv(T).T]])
        else:
            edot, W = -v, np.eye(6)
        # g plus the believed model's joint friction D qd + F_c tanh(qd / 0.01)
        g = np.asarray(robot.gravity_torques(q)) + np.asarray(robot.damping) * qd + np.asarray(robot.friction) * np.tanh(qd / 0.01)
        expected = g + J.T @ W @ (kp @ e + kd @ edot)
        c = control.TaskSpacePD(robot, kp=kp, kd=kd, reference=target, orientation_error=kind)
        ours = c.task_compute(0.0, q, qd)
        worst = max(worst, np.abs(ours - expected).max() / np.abs(expected).max())
    # measured <= 3.4e-16 (world-axes errors), 3.2e-10 (Euler: T by finite differences)
    assert worst < (5e-9 if kind in EULER else 5e-15), f"{kind}: {worst:.2e}"
