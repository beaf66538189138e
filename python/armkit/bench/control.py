"""Section ``control``: one step of each task-space and interaction controller from Python."""

import numpy as np

import armkit
from armkit.bench.common import *  # noqa: F401,F403
from armkit.bench.common import Case, Table


# A comfortable Panda configuration for the control cases (tool down, elbow up).
CONTROL_Q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785])


def osc_peer_step(pin, model, data, fid, q, qd, target, kp, kd, q0, kn, dn):
    """One operational-space step as a course user writes it in Python + numpy over Pinocchio's calls:
    ``u = J^T Lambda (kp e + kd e_dot - Jdot qd) + h + (I - J^T Jbar^T) (kn (q0 - q) - dn qd)`` with
    ``Lambda = (J M^-1 J^T)^-1``, ``Jbar = M^-1 J^T Lambda`` and the quaternion orientation error (short way,
    ``2 eps``), ``h`` including the URDF's joint friction ``D qd + F_c tanh(qd / 0.01)`` -- the same law as
    ``armkit.control.OperationalSpace`` (the test suite checks they agree).

    pin, model, data: the pinocchio module, model and data; fid: the controlled frame's id; q, qd: the state
    (nq,); target: the goal ``pin.SE3``; kp, kd: the task gains (1/s^2, 1/s); q0: the posture (nq,); kn, dn:
    the posture gains (1/s^2, 1/s). Returns u (nq,)."""
    pin.computeAllTerms(model, data, q, qd)
    pin.updateFramePlacements(model, data)
    pin.computeJointJacobiansTimeVariation(model, data, q, qd)
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    J = pin.getFrameJacobian(model, data, fid, lwa)
    Jdot = pin.getFrameJacobianTimeVariation(model, data, fid, lwa)
    # h = C qd + g + D qd + F_c tanh(qd / v_s): the URDF's joint friction, as armkit's believed model has it
    M, h = data.M, data.nle + model.damping * qd + model.friction * np.tanh(qd / 0.01)
    oMf = data.oMf[fid]
    Minv = np.linalg.inv(M)
    Lam = np.linalg.inv(J @ Minv @ J.T)
    Jbar = Minv @ J.T @ Lam
    qe = pin.Quaternion(oMf.rotation).coeffs()
    qdes = pin.Quaternion(target[:3, :3]).coeffs()
    eta_e, eps_e, eta_d, eps_d = qe[3], qe[:3], qdes[3], qdes[:3]
    eo = eta_e * eps_d - eta_d * eps_e - np.cross(eps_d, eps_e)
    if eta_d * eta_e + eps_d @ eps_e < 0:
        eo = -eo
    e = np.concatenate([target[:3, 3] - oMf.translation, 2.0 * eo])
    F = Lam @ (kp * e - kd * (J @ qd) - Jdot @ qd)
    tau0 = kn * (q0 - q) - dn * qd
    return J.T @ F + h + (np.eye(len(q)) - J.T @ Jbar.T) @ tau0


def control_cases(ctx):
    """Section ``control``: one step of each task-space and interaction controller on the Panda, called
    from Python, with the OSC step side by side with its numpy + Pinocchio peer (`osc_peer_step`); native
    figures from ``cargo bench -p armkit --bench control_task`` (``panda/operational_space``, ...).

    ctx: the run's context (arms, repeat count, quick flag) from `armkit.bench.common.run`."""
    import pinocchio as pin

    from armkit import control

    arm = next(a for a in ctx["arms"] if a.name == "panda")
    r, m, d, fid = arm.robot, arm.pin_model, arm.pin_data, arm.pin_frame_id
    q0 = CONTROL_Q0
    q = q0 + 0.1 * arm.qdd[0]
    qd = arm.qd[0]
    target = np.asarray(r.fk(q0 + 0.2 * arm.qd[1]))
    wrench = np.array([1.0, -2.0, 5.0, 0.1, 0.0, -0.1])
    common = dict(reference=target, posture=q0, posture_gain=10.0, posture_damping=3.0)
    laws = [
        ("operational_space", control.OperationalSpace(r, kp=64.0, kd=16.0, **common), False),
        ("task_space_pd", control.TaskSpacePD(r, kp=500.0, kd=50.0, **common), False),
        ("ik_computed_torque", control.IKComputedTorque(r, kp=64.0, kd=16.0, **common), False),
        ("impedance", control.Impedance(r, **control.impedance_gains(500.0, 0.7, 2.0), **common), True),
        ("admittance", control.Admittance(r, **control.impedance_gains(1000.0, 1.0, 2.0), **common), True),
        ("direct_force", control.DirectForce(r, force=10.0, direction=[0, 0, -1], **common), True),
    ]
    cases = []
    for name, c, needs_ft in laws:
        env = dict(c=c, q=q, qd=qd, w=wrench, pin=pin, m=m, d=d, fid=fid, target=target, q0=q0,
                   peer=osc_peer_step)
        # the controller's call as a robot loop makes it (`Controller.__call__`; `task_compute` before it existed)
        call = "c" if callable(c) else "c.task_compute"
        stmt = f"{call}(0.0, q, qd, w)" if needs_ft else f"{call}(0.0, q, qd)"
        peer = "peer(pin, m, d, fid, q, qd, target, 64.0, 16.0, q0, 10.0, 3.0)" if name == "operational_space" else None
        notes = ["control: the Pinocchio column of operational_space is the numpy + Pinocchio peer step "
                 "(armkit.bench.osc_peer_step); one step includes Lambda, the posture projection and the "
                 "quaternion error"]
        cases.append(Case(arm.name, f"ctrl {name}", stmt, peer, env, native=((name,), None), notes=notes))
    if hasattr(armkit, "Simulation"):
        cases.append(contact_task_table(r, q0, 1 if ctx["quick"] else ctx["repeat"], 1.0 if ctx["quick"] else 10.0))
    return cases


def contact_task_table(r, q0, repeat, duration):
    """The contact task of the issue, simulated with ``Impedance`` at 1 kHz: approach a table 1 cm below
    the tool, impact, hold 10 N (stiffness chosen with `predicted_contact_force`: ``k k_e / (k + k_e) *
    0.02 m = 10 N``), ``duration`` s of simulated time; wall time of ``sim.run`` (median of ``repeat``).

    r: the `armkit.Robot`; q0: its start configuration (nq,); repeat: the number of timed runs; duration: the
    simulated time (s)."""
    from armkit import control
    from armkit.sim import ForceTorqueSensor, Plane

    p0 = np.asarray(r.fk(q0))
    z0, k_e, pen = p0[2, 3] - 0.01, 1e4, 0.02
    k = 10.0 * k_e / (k_e * pen - 10.0)
    ref = p0.copy()
    ref[2, 3] = z0 - pen
    rows = []
    for integrator in ["semi_implicit_euler", "rk4"]:
        sim = armkit.Simulation(r, dt=1e-3, integrator=integrator, sensor=ForceTorqueSensor(frame=r.end_effector),
                                contacts=[Plane(point=[0, 0, z0], normal=[0, 0, 1], stiffness=k_e, damping=0.5)])
        ctrl = control.Impedance(r, reference=ref, posture=q0,
                                 **control.impedance_gains(np.r_[[k] * 3, [50.0] * 3], 0.8, np.r_[[2.0] * 3, [0.05] * 3]))
        times = []
        for _ in range(repeat):
            t0 = timeit.default_timer()
            log = sim.run(duration, ctrl, q0=q0)
            times.append(timeit.default_timer() - t0)
        rows.append(dict(robot="panda", integrator=integrator, steps=len(log.t), wall_ms=1e3 * statistics.median(times),
                         final_force=float(log.contact_wrench[-1, 2]),
                         final_force_s=f"{float(log.contact_wrench[-1, 2]):.3f}"))
    return Table(f"contact task with Impedance: {duration:g} s at 1 kHz (approach, impact, 10 N hold)",
                 "wall time of sim.run; final_force is the simulated contact force (N), the design is 10 N",
                 [("robot", "robot", 6, "s"), ("integrator", "integrator", 20, "s"), ("steps", "steps", 7, "d"),
                  ("wall_ms", "wall time", 11, "ms"), ("final_force_s", "force N", 9, "s")], rows)
