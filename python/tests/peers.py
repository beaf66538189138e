"""Independent oracles the tests compare armkit's controllers with: numpy over Pinocchio's calls, written
here from the course's equations (never imported from the shipped package)."""

import numpy as np


def osc_step(pin, model, data, fid, q, qd, target, kp, kd, q0, kn, dn):
    """The operational-space torque with a null-space posture (Khatib 1987; Siciliano et al. sec. 9.7):

    ``tau = J^T Lambda (kp e - kd J qd - Jdot qd) + h + (I - J^T Jbar^T) (kn (q0 - q) - dn qd)``, with
    ``Lambda = (J H^-1 J^T)^-1``, ``Jbar = H^-1 J^T Lambda``, ``e = [p_d - p; 2 vec(Q_d Q^-1)]`` (the
    quaternion error taken the short way), Jacobians in LOCAL_WORLD_ALIGNED axes at frame `fid`, and ``h`` the
    nonlinear effects plus the URDF's joint friction ``D qd + F_c tanh(qd / 0.01)`` (Pinocchio's
    ``model.damping``, ``model.friction``), which armkit's believed model compensates."""
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    J = pin.computeFrameJacobian(model, data, q, fid, lwa)
    pin.computeJointJacobiansTimeVariation(model, data, q, qd)
    Jdot = pin.getFrameJacobianTimeVariation(model, data, fid, lwa)
    H = pin.crba(model, data, q)
    H = np.triu(H) + np.triu(H, 1).T
    h = pin.nonLinearEffects(model, data, q, qd) + model.damping * qd + model.friction * np.tanh(qd / 0.01)
    pin.framesForwardKinematics(model, data, q)
    pose = data.oMf[fid]
    HinvJt = np.linalg.solve(H, J.T)
    Lam = np.linalg.inv(J @ HinvJt)
    Jbar = HinvJt @ Lam
    dq = pin.Quaternion(np.asarray(target)[:3, :3]) * pin.Quaternion(pose.rotation).conjugate()
    sign = -1.0 if dq.w < 0 else 1.0
    e = np.concatenate([np.asarray(target)[:3, 3] - pose.translation, 2.0 * sign * dq.vec()])
    force = Lam @ (kp * e - kd * (J @ qd) - Jdot @ qd)
    posture = kn * (q0 - q) - dn * qd
    return J.T @ force + h + posture - J.T @ (Jbar.T @ posture)
