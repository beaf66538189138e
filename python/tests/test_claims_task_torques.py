"""Issue 16 item 17: the per-step torque of every task-space and interaction law against an independent
numpy + Pinocchio implementation of the law as the course states it (Siciliano et al. 2009, ch. 9; Khatib
1987; Hogan 1985), on the stock Panda URDF. `OperationalSpace` has its own oracle (test_control_task.py),
`TaskSpacePD` with every orientation error is in test_claims_orientation.py.

With `e = [p_d - p; 2 sign(w) vec(Q_d Q^-1)]` (quaternion error), `e' = -J qd` (constant reference),
`Lambda = (J H^-1 J^T)^-1`, `h = C qd + g + D qd + F_c tanh(qd / 0.01)` (the URDF's friction), `F` the wrench the environment exerts on the tool (world axes,
the sensor reading rotated to the world), Jacobians in LOCAL_WORLD_ALIGNED axes (no posture task):
- Impedance with `M_d`: `u = J^T [Lambda (M_d^-1 (K e + D e' + F) - Jdot qd) - F] + h`;
- Impedance without: `u = J^T [-Lambda Jdot qd + K e + D e'] + h`;
- IKComputedTorque: `u = H J-bar (Kp e + Kd e' - Jdot qd) + h`, `J-bar = H^-1 J^T Lambda`;
- Admittance at its first call (offset at rest, dx = dx' = 0, dx'' = M^-1 F):
  `u = J^T [Lambda (M^-1 F + Kp e + Kd e' - Jdot qd) - F] + h`;
- DirectForce / HybridForceMotion at their first call (integral 0), `S_f` the force projector,
  `Omega = I - S_f`, `f = -F_lin`, `f_c = f_d + k_pf S_f (f_d - f)`,
  `a = [Omega (Kp e + Kd e')_lin - k_v S_f v_lin; (Kp e + Kd e')_ang]`, motion errors with their force-
  direction part removed, `y = [S_f f_c; 0]`, and with decoupling
  `u = J^T [Lambda (a - Jdot qd) + y - Lambda blockdiag(Omega, I) Lambda^-1 (y + F)] + h`.
"""

import os

import numpy as np
import pytest

import armkit
from armkit import control
from conftest import require

Q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785])
PANDA_URDF = os.path.join(os.path.dirname(__file__), "..", "..", "models", "panda.urdf")
TOOL = "panda_hand_tcp"
KP = np.diag([300.0, 200.0, 250.0, 30.0, 20.0, 25.0])
KD = np.diag([40.0, 30.0, 35.0, 4.0, 3.0, 3.5])
MD = np.diag([2.0, 2.5, 3.0, 0.05, 0.06, 0.07])
TOL = 1e-13  # relative to the largest torque; measured 2.4e-15 .. 1.1e-14 over the eight laws


@pytest.fixture(scope="module")
def peer():
    pin = require("pinocchio")
    model = pin.buildModelFromUrdf(PANDA_URDF)
    return pin, model, model.createData(), model.getFrameId(TOOL)


@pytest.fixture(scope="module")
def robot():
    r = armkit.models.load("panda")
    assert list(r.joint_names) == list(require("pinocchio").buildModelFromUrdf(PANDA_URDF).names)[1:]
    return r


def terms(peer, q, qd, target):
    """Pinocchio's J, Jdot, H, h and the pose error e, e' at (q, qd) towards `target`."""
    pin, model, data, fid = peer
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    J = pin.computeFrameJacobian(model, data, q, fid, lwa)
    pin.computeJointJacobiansTimeVariation(model, data, q, qd)
    Jdot = pin.getFrameJacobianTimeVariation(model, data, fid, lwa)
    H = pin.crba(model, data, q)
    H = np.triu(H) + np.triu(H, 1).T
    # the believed model compensates the URDF's joint friction D qd + F_c tanh(qd / 0.01)
    h = pin.nonLinearEffects(model, data, q, qd) + model.damping * qd + model.friction * np.tanh(qd / 0.01)
    pin.framesForwardKinematics(model, data, q)
    pose = data.oMf[fid]
    dq = pin.Quaternion(target[:3, :3]) * pin.Quaternion(pose.rotation).conjugate()
    sign = -1.0 if dq.w < 0 else 1.0
    e = np.concatenate([target[:3, 3] - pose.translation, 2.0 * sign * dq.vec()])
    Lam = np.linalg.inv(J @ np.linalg.solve(H, J.T))
    return dict(J=J, Jdot_qd=Jdot @ qd, H=H, h=h, Lam=Lam, e=e, edot=-(J @ qd), R=pose.rotation)


def states(robot, n=4, seed=11):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        q = Q0 + rng.uniform(-0.3, 0.3, 7)
        target = np.asarray(robot.fk(Q0 + rng.uniform(-0.3, 0.3, 7)))
        F = np.r_[rng.uniform(-10, 10, 3), rng.uniform(-1, 1, 3)]
        yield q, rng.uniform(-1, 1, 7), target, F


def compare(robot, peer, make, law):
    worst = 0.0
    for q, qd, target, F in states(robot):
        t = terms(peer, q, qd, target)
        R = t["R"]
        ours = make(target).task_compute(0.0, q, qd, wrench=np.r_[R.T @ F[:3], R.T @ F[3:]])
        expected = law(t, F)
        worst = max(worst, np.abs(ours - expected).max() / np.abs(expected).max())
    return worst


def test_impedance_with_inertia_shaping(robot, peer):
    K, D = np.diag([500.0, 400, 300, 40, 30, 20]), np.diag([60.0, 50, 40, 3, 2.5, 2])

    def law(t, F):
        a = np.linalg.solve(MD, K @ t["e"] + D @ t["edot"] + F)
        return t["J"].T @ (t["Lam"] @ (a - t["Jdot_qd"]) - F) + t["h"]

    worst = compare(robot, peer, lambda x: control.Impedance(robot, stiffness=K, damping=D, inertia=MD, reference=x), law)
    assert worst < TOL, worst


def test_impedance_without_inertia_shaping(robot, peer):
    K, D = np.diag([500.0, 400, 300, 40, 30, 20]), np.diag([60.0, 50, 40, 3, 2.5, 2])

    def law(t, F):
        return t["J"].T @ (-t["Lam"] @ t["Jdot_qd"] + K @ t["e"] + D @ t["edot"]) + t["h"]

    worst = compare(robot, peer, lambda x: control.Impedance(robot, stiffness=K, damping=D, reference=x), law)
    assert worst < TOL, worst


def test_ik_computed_torque(robot, peer):
    def law(t, F):
        Jbar = np.linalg.solve(t["H"], t["J"].T) @ t["Lam"]
        return t["H"] @ Jbar @ (KP @ t["e"] + KD @ t["edot"] - t["Jdot_qd"]) + t["h"]

    worst = compare(robot, peer, lambda x: control.IKComputedTorque(robot, kp=KP, kd=KD, reference=x), law)
    assert worst < TOL, worst


def test_admittance_first_step(robot, peer):
    K, D = np.diag([1000.0, 1000, 2000, 50, 50, 50]), np.diag([90.0, 90, 120, 4, 4, 4])

    def law(t, F):
        # the compliant offset starts at rest, dx = dx' = 0, accelerating at dx'' = M^-1 F
        a = np.linalg.solve(MD, F) + KP @ t["e"] + KD @ t["edot"]
        return t["J"].T @ (t["Lam"] @ (a - t["Jdot_qd"]) - F) + t["h"]

    worst = compare(robot, peer, lambda x: control.Admittance(robot, stiffness=K, damping=D, inertia=MD, reference=x,
                                                               kp=KP, kd=KD), law)
    assert worst < TOL, worst


def force_law(S, f_d, kpf, kv, decouple):
    Om = np.eye(3) - S

    def law(t, F):
        f = -F[:3]
        fc = f_d + kpf * S @ (f_d - f)
        e, edot = t["e"].copy(), t["edot"].copy()
        e[:3], edot[:3] = Om @ e[:3], Om @ edot[:3]
        am = KP @ e + KD @ edot
        v = -t["edot"][:3]
        a = np.r_[Om @ am[:3] - kv * S @ v, am[3:]]
        y = np.r_[S @ fc, np.zeros(3)]
        w = t["Lam"] @ (a - t["Jdot_qd"]) + y
        if decouple:
            B = np.block([[Om, np.zeros((3, 3))], [np.zeros((3, 3)), np.eye(3)]])
            w = w - t["Lam"] @ B @ np.linalg.solve(t["Lam"], y + F)
        return t["J"].T @ w + t["h"]

    return law


@pytest.mark.parametrize("decouple", [True, False])
def test_direct_force_first_step(robot, peer, decouple):
    d = np.array([0.3, -0.2, -1.0]) / np.linalg.norm([0.3, -0.2, -1.0])
    S = np.outer(d, d)
    law = force_law(S, 10.0 * d, 0.5, 300.0, decouple)
    worst = compare(robot, peer, lambda x: control.DirectForce(robot, force=10.0, direction=d, reference=x, kp=KP, kd=KD,
                                                                force_kp=0.5, force_ki=20.0, force_damping=300.0,
                                                                decouple=decouple), law)
    assert worst < TOL, worst


@pytest.mark.parametrize("decouple", [True, False])
def test_hybrid_force_motion_first_step(robot, peer, decouple):
    # the task frame: Rz(0.4) Rx(0.3)
    c, s, c2, s2 = np.cos(0.4), np.sin(0.4), np.cos(0.3), np.sin(0.3)
    Rt = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]]) @ np.array([[1.0, 0, 0], [0, c2, -s2], [0, s2, c2]])
    axes = np.array([1.0, 0.0, 1.0])
    f_task = np.array([3.0, 0.0, -8.0])
    S = Rt @ np.diag(axes) @ Rt.T
    law = force_law(S, Rt @ (axes * f_task), 0.3, 50.0, decouple)
    worst = compare(robot, peer, lambda x: control.HybridForceMotion(robot, force=f_task, reference=x, task_frame=Rt,
                                                                      force_axes=[True, False, True], kp=KP, kd=KD,
                                                                      force_kp=0.3, force_ki=10.0, force_damping=50.0,
                                                                      decouple=decouple), law)
    assert worst < TOL, worst
