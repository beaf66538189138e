"""Section ``dyn``: inverse and forward dynamics, mass matrix, gravity, and their batches by thread count."""

import numpy as np

import armkit
from armkit.bench.common import *  # noqa: F401,F403
from armkit.bench.common import Case, Table


def dyn_cases(ctx):
    """inverse_dynamics vs pin.rnea, mass_matrix vs pin.crba, forward_dynamics vs pin.aba, gravity_torques
    vs pin.computeGeneralizedGravity: per call, and a batch against a Python loop; then the batch of
    inverse (forward) dynamics against ``pin.rneaInParallel`` (``pin.abaInParallel``) on 1 and 2 threads,
    armkit on as many (``armkit.set_num_threads``). Pinocchio's batches take its own ``(nq, n)``
    column-major layout, prepared outside the timing. `ctx` is the run's context (``ctx["arms"]``, sizes)."""
    import pinocchio as pin

    cases, rows = [], []
    for arm in ctx["arms"]:
        m, d, r = arm.pin_model, arm.pin_data, arm.robot
        Q, QD, QDD = arm.q, arm.qd, arm.qdd
        TAU = r.inverse_dynamics(Q, QD, QDD)
        world = pin.Convention.WORLD
        env = dict(r=r, m=m, d=d, q=Q[0], qd=QD[0], qdd=QDD[0], tau=TAU[0], rnea=pin.rnea, crba=pin.crba,
                   aba=pin.aba, grav=pin.computeGeneralizedGravity, world=world)

        def aba_world(m, d, q, qd, tau, world=world):
            return pin.aba(m, d, q, qd, tau, world)

        def loop(f, *arrays, m=m, d=d):
            def run_loop(_):
                for xs in zip(*arrays):
                    f(m, d, *xs)

            return run_loop

        cases.append(Case(arm.name, "inverse dynamics", "r.inverse_dynamics(q, qd, qdd)", "rnea(m, d, q, qd, qdd)",
                          env, armkit_batch=lambda _, r=r, QD=QD, QDD=QDD, Q=Q: r.inverse_dynamics(Q, QD, QDD),
                          pin_batch=loop(pin.rnea, Q, QD, QDD), native=(("inverse_dynamics", "rnea"), "rnea")))
        cases.append(Case(arm.name, "mass matrix", "r.mass_matrix(q)", "crba(m, d, q)", env,
                          armkit_batch=r.mass_matrix, pin_batch=loop(pin.crba, Q),
                          native=(("mass_matrix", "crba"), "crba"),
                          notes=["pin.crba's Python binding returns the full symmetric matrix (pin 4.1: the C++ "
                                 "fills the upper triangle, the binding copies it down), as armkit does: same "
                                 "work"]))
        cases.append(Case(arm.name, "forward dynamics", "r.forward_dynamics(q, qd, tau)",
                          "aba(m, d, q, qd, tau, world)", env,
                          armkit_batch=lambda _, r=r, Q=Q, QD=QD, TAU=TAU: r.forward_dynamics(Q, QD, TAU),
                          pin_batch=loop(aba_world, Q, QD, TAU), native=(("forward_dynamics", "aba"), "aba"),
                          notes=["forward dynamics: pin.aba with pin.Convention.WORLD, its faster convention "
                                 "(the native column is the faster of LOCAL and WORLD)"]))
        cases.append(Case(arm.name, "gravity torques", "r.gravity_torques(q)", "grav(m, d, q)", env,
                          armkit_batch=r.gravity_torques, pin_batch=loop(pin.computeGeneralizedGravity, Q),
                          native=(("gravity_torques", "gravity"), "computeGeneralizedGravity")))

        # the batch on a given number of threads, both libraries
        pool = pin.ModelPool(m, 2)
        Qc, QDc, QDDc, TAUc = (np.asfortranarray(x.T) for x in (Q, QD, QDD, TAU))
        pairs = [("inverse dynamics", "rneaInParallel", lambda: r.inverse_dynamics(Q, QD, QDD),
                  lambda k: pin.rneaInParallel(k, pool, Qc, QDc, QDDc)),
                 ("forward dynamics", "abaInParallel", lambda: r.forward_dynamics(Q, QD, TAU),
                  lambda k: pin.abaInParallel(k, pool, Qc, QDc, TAUc))]
        for what, pin_name, ak_fn, pin_fn in pairs:
            for k in (1, 2):
                with armkit_threads(k):
                    ak_fn()  # warm-up: the pool's threads start
                    akb = batch_ms(lambda _: ak_fn(), None, ctx["repeat"])
                pin_fn(k)
                pnb = batch_ms(lambda _: pin_fn(k), None, ctx["repeat"])
                rows.append(dict(robot=arm.name, what=what, pin_call=f"pin.{pin_name}", threads=k, n=len(Q),
                                 armkit_batch_ms=akb, pin_batch_ms=pnb))
    table = Table("batch by thread count", f"a batch of {len(ctx['arms'][0].q)} states; armkit threads set with "
                  "armkit.set_num_threads(k); Pinocchio's own parallel batch on a ModelPool",
                  [("robot", "robot", 6, "s"), ("what", "operation", 18, "s"), ("pin_call", "Pinocchio call", 20, "s"),
                   ("threads", "threads", 7, "d"), ("armkit_batch_ms", "armkit", 12, "ms"),
                   ("pin_batch_ms", "pin", 12, "ms"), (("armkit_batch_ms", "pin_batch_ms"), "ratio", 7, "ratio")],
                  rows)
    return cases + [table]
