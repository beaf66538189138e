"""Section ``trajectory`` of ``python -m armkit.bench``: armkit's trajectory generation side by side with
its peers in one process, on the same inputs.

- ``state_to_state``: one time-optimal jerk-limited 7-DoF profile from a moving start state
  (`armkit.trajectory.state_to_state`) against Ruckig's ``Ruckig.calculate`` (PyPI ``ruckig``);
- ``retime``: a 7-DoF clamped cubic spline through 6 waypoints retimed on 100 grid intervals under velocity
  and acceleration limits, and under velocity, acceleration and Panda torque limits
  (`armkit.trajectory.retime`) against TOPP-RA's ``TOPPRA.compute_trajectory`` (PyPI ``toppra``), its
  torque constraint fed by armkit's inverse dynamics (so both solve one problem).

The "pin" column of the table holds the peer's time.
"""

import numpy as np


def _ruckig_env(ruckig, c):
    inp = ruckig.InputParameter(7)
    inp.current_position = c["q0"]
    inp.current_velocity = c["qd0"]
    inp.current_acceleration = c["qdd0"]
    inp.target_position = c["q1"]
    inp.max_velocity = c["v_max"]
    inp.max_acceleration = c["a_max"]
    inp.max_jerk = c["j_max"]
    return dict(otg=ruckig.Ruckig(7), inp=inp, out=ruckig.Trajectory(7))


def _toppra_solver(toppra, ss, wp, v, a, robot=None, tau=None, grid=100):
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    def solve():
        path = toppra.SplineInterpolator(ss, wp, bc_type="clamped")
        cons = [constraint.JointVelocityConstraint(np.vstack([-v, v]).T),
                constraint.JointAccelerationConstraint(np.vstack([-a, a]).T)]
        if tau is not None:
            cons.append(constraint.JointTorqueConstraint(lambda q, qd, qdd: robot.inverse_dynamics(q, qd, qdd),
                                                         np.vstack([-tau, tau]).T, np.zeros(len(v))))
        inst = algo.TOPPRA(cons, path, gridpoints=np.linspace(0, ss[-1], grid + 1),
                           parametrizer="ParametrizeConstAccel")
        return inst.compute_trajectory(0, 0)

    return solve


def trajectory_cases(ctx):
    """Cases of the section (see the module docstring); `ctx` is the run's context (sizes, ``quick``)."""
    from armkit.bench import Case

    import armkit
    from armkit import trajectory as tr

    try:
        import ruckig
    except ImportError:
        ruckig = None
    try:
        import toppra
    except ImportError:
        toppra = None
    rng = np.random.default_rng(3)
    c = dict(q0=rng.uniform(-1, 1, 7), q1=rng.uniform(-1, 1, 7), qd0=rng.uniform(-0.5, 0.5, 7),
             qdd0=rng.uniform(-1, 1, 7), v_max=np.full(7, 2.0), a_max=np.full(7, 5.0), j_max=np.full(7, 30.0))
    env = dict(tr=tr, c=c)
    peer = None
    if ruckig is not None:
        env.update(_ruckig_env(ruckig, c))
        peer = "otg.calculate(inp, out)"
    note = ["trajectory: state_to_state vs Ruckig.calculate (one 7-DoF profile, time-synchronised)"]
    cases = [Case("panda", "state_to_state 7-DoF", "tr.state_to_state(**c)", peer, env, notes=note)]
    robot = armkit.models.load("panda")
    ss = np.linspace(0, 1, 6)
    wp = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8]) + 0.5 * rng.uniform(-1, 1, (6, 7))
    v, a = np.asarray(robot.velocity_limits, dtype=float), np.full(7, 8.0)
    tau = 0.5 * np.asarray(robot.effort_limits, dtype=float)
    path = tr.spline(ss, wp, "clamped")
    for name, t in [("v, a", None), ("v, a, tau", tau)]:
        env = dict(tr=tr, path=path, robot=robot, v=v, a=a, tau=t)
        peer = None
        if toppra is not None:
            env["solve"] = _toppra_solver(toppra, ss, wp, v, a, robot, t)
            peer = "solve()"
        stmt = "tr.retime(path, robot=robot, v_max=v, a_max=a, tau_max=tau, grid=100)"
        cases.append(Case("panda", f"retime {name}", stmt, peer, env,
                          notes=["trajectory: retime vs TOPP-RA on the same spline and grid (100 intervals)"]))
    return cases
