"""Section ``kin``: forward kinematics and Jacobians, armkit against Pinocchio."""

import numpy as np

import armkit
from armkit.bench.common import *  # noqa: F401,F403
from armkit.bench.common import Case, Table


def kin_cases(ctx):
    """Section ``kin``: fk (all frames and one frame) and the jacobian (local/world, and the reference given as
    a string) against Pinocchio, per call and a batch. `ctx` is the run's context (sizes, ``quick``, repeats)."""
    import pinocchio as pin

    cases = []
    for arm in ctx["arms"]:
        m, d, r, fid = arm.pin_model, arm.pin_data, arm.robot, arm.pin_frame_id
        lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        env = dict(r=r, pin=pin, m=m, d=d, fid=fid, lwa=lwa, q=arm.q[0], qd=arm.qd[0], qdd=arm.qdd[0],
                   ffk=pin.framesForwardKinematics, jac=pin.computeFrameJacobian,
                   fk=pin.forwardKinematics, ufp=pin.updateFramePlacement)

        def pin_fk_loop(Q, m=m, d=d):
            ffk = pin.framesForwardKinematics
            for q in Q:
                ffk(m, d, q)

        def pin_jac_loop(Q, m=m, d=d, fid=fid):
            jac = pin.computeFrameJacobian
            for q in Q:
                jac(m, d, q, fid, lwa)

        nbody = sum(f.type == pin.FrameType.BODY for f in m.frames)
        cases.append(Case(arm.name, "fk + all frames", "r.fk_all(q)", "ffk(m, d, q)", env,
                          armkit_batch=r.fk_all, pin_batch=pin_fk_loop,
                          native=(("fk_all", "fk_frames"), "fk+updateFramePlacements"),
                          notes=[f"fk + all frames: armkit's fk_all places its {len(r.frame_names)} link frames "
                                 f"and returns them as an array; pin.framesForwardKinematics (one call, its "
                                 f"fastest Python path) places all {m.nframes} of its frames ({nbody} BODY "
                                 "frames, one per link, and one per joint besides): Pinocchio does more work "
                                 "here; the native column times its BODY frames only (equal work)"]))
        cases.append(Case(arm.name, "fk, one frame", "r.fk(q)", "fk(m, d, q); ufp(m, d, fid)", env,
                          armkit_batch=r.fk, native=(("fk", "fk_frame"), None),
                          notes=["fk, one frame: Pinocchio's two calls forwardKinematics + updateFramePlacement "
                                 "(it returns no array; armkit returns the (4, 4) pose)"]))
        cases.append(Case(arm.name, "jacobian (world / LWA)", "r.jacobian(q)", "jac(m, d, q, fid, lwa)", env,
                          armkit_batch=r.jacobian, pin_batch=pin_jac_loop,
                          native=(("jacobian", "frame_jacobian"), "computeFrameJacobian")))
        cases.append(Case(arm.name, "jacobian, reference=", "r.jacobian(q, reference='world')",
                          "jac(m, d, q, fid, lwa)", env, notes=["jacobian, reference=: the keyword given as a string "
                                                                 "literal (armkit) against Pinocchio's enum"]))
    return cases
