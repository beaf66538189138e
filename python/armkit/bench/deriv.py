"""Benchmark group ``deriv``: armkit's analytical dynamics derivatives against Pinocchio's, side by side."""

from armkit.bench.common import Case


def deriv_cases(ctx):
    """Section ``deriv`` (issue 18): the analytical derivatives, ``inverse_dynamics_derivatives`` vs
    ``pin.computeRNEADerivatives`` and ``forward_dynamics_derivatives`` vs ``pin.computeABADerivatives``
    (both return all their matrices), per call and a batch against a Python loop. `ctx` is the run's context
    (``ctx["arms"]``: the robots in both libraries with their shared random states)."""
    import pinocchio as pin

    cases = []
    for arm in ctx["arms"]:
        m, d, r = arm.pin_model, arm.pin_data, arm.robot
        Q, QD, QDD = arm.q, arm.qd, arm.qdd
        TAU = r.inverse_dynamics(Q, QD, QDD)
        env = dict(r=r, m=m, d=d, q=Q[0], qd=QD[0], qdd=QDD[0], tau=TAU[0], rnea_d=pin.computeRNEADerivatives,
                   aba_d=pin.computeABADerivatives)

        def loop(f, *arrays, m=m, d=d):
            def run_loop(_):
                for xs in zip(*arrays):
                    f(m, d, *xs)

            return run_loop

        cases.append(Case(arm.name, "RNEA derivatives", "r.inverse_dynamics_derivatives(q, qd, qdd)",
                          "rnea_d(m, d, q, qd, qdd)", env,
                          armkit_batch=lambda _, r=r, Q=Q, QD=QD, QDD=QDD: r.inverse_dynamics_derivatives(Q, QD, QDD),
                          pin_batch=loop(pin.computeRNEADerivatives, Q, QD, QDD),
                          native=(("computeRNEADerivatives", "rnea_derivatives"), "computeRNEADerivatives")))
        cases.append(Case(arm.name, "ABA derivatives", "r.forward_dynamics_derivatives(q, qd, tau)",
                          "aba_d(m, d, q, qd, tau)", env,
                          armkit_batch=lambda _, r=r, Q=Q, QD=QD, TAU=TAU: r.forward_dynamics_derivatives(Q, QD, TAU),
                          pin_batch=loop(pin.computeABADerivatives, Q, QD, TAU),
                          native=(("computeABADerivatives", "aba_derivatives"), "computeABADerivatives"),
                          notes=["derivatives: both libraries return every matrix (armkit two for RNEA, three for "
                                 "ABA, fresh arrays; Pinocchio its data's matrices)"]))
    return cases
