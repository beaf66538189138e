"""The README's tour, runnable (python/tests/test_examples.py runs every example)."""

import numpy as np
import armkit

robot = armkit.models.load("panda")              # or armkit.Robot.from_urdf("panda.urdf", tip="panda_hand_tcp")
q = robot.neutral()                                # (7,)
T = robot.fk(q)                                    # (4, 4) world_from_panda_hand_tcp
J = robot.jacobian(q, reference="world")           # (6, 7) rows [v; w]: the geometric Jacobian
Q = robot.random_configurations(10_000, seed=0)    # (10000, 7) within limits
Js = robot.jacobian(Q)                             # (10000, 6, 7), all cores, GIL released

tau = robot.inverse_dynamics(q, np.zeros(7), np.zeros(7))   # RNEA (alias robot.rnea)
H = robot.mass_matrix(q)                                    # CRBA (alias robot.crba)
qdd = robot.forward_dynamics(q, np.zeros(7), tau)           # ABA (alias robot.aba)
C = robot.coriolis_matrix(q, np.ones(7))                    # Christoffel form: Hdot - 2C is skew

res = robot.ik(T)                                  # box-constrained Levenberg-Marquardt with restarts
assert res.success and np.all(res.q >= robot.lower) and np.all(res.q <= robot.upper)
ur5 = armkit.models.load("ur5")
branches = ur5.ik_analytic(ur5.fk([0.3, -1.2, 1.4, -0.7, 1.1, 0.4]))   # (8, 6): the distinct branches (aliases=True: +-2 pi copies)
qd = robot.diff_ik(q, [0.1, 0, 0, 0, 0, 0], nullspace="joint_limits")  # J# v + (I - J+ J) qd0
