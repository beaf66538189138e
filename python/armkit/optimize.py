"""Optimal control (issue 18): the algebraic Riccati equations of the linear-quadratic regulator, and
control-limited DDP over a robot's dynamics with its cost terms.

The solvers run in the Rust core (`crates/armkit/src/optimize/`); `armkit.control.LQR` uses the Riccati
solvers on the exact linearisation of a robot about an equilibrium (`Robot.state_space`, built on the
analytical `Robot.forward_dynamics_derivatives`), `armkit.control.MPC` re-solves `ddp` in the loop.

Every cost term is a weighted least-squares residual ``l = weight / 2 * sum_i w_i r_i^2`` (Crocoddyl's
residual costs with a weighted quadratic activation); the running cost of a knot is ``dt * l(x, u)``, the
terminal one ``terminal_weight / 2 * sum_i w_i r_i^2``.
"""

from dataclasses import dataclass

import numpy as np

from armkit._core import _ddp, solve_continuous_are, solve_discrete_are

__all__ = [
    "solve_continuous_are",
    "solve_discrete_are",
    "lqr",
    "dlqr",
    "ddp",
    "DDPResult",
    "StateCost",
    "ControlCost",
    "FramePositionCost",
    "FrameOrientationCost",
    "JointLimitCost",
]


class _Cost:
    """The common part of the cost terms: `weight` (running, >= 0) and `terminal_weight` (>= 0)."""

    __slots__ = ("weight", "terminal_weight")

    def __init__(self, weight, terminal_weight):
        self.weight = weight
        self.terminal_weight = terminal_weight

    def __repr__(self):
        fields = ", ".join(f"{k}={getattr(self, k)!r}" for k in self._fields())
        return f"{type(self).__name__}({fields})"

    def _fields(self):
        return [k for cls in type(self).__mro__ for k in getattr(cls, "__slots__", ())][::-1]

    def __getstate__(self):
        return {k: getattr(self, k) for k in self._fields()}

    def __setstate__(self, state):
        for k, v in state.items():
            setattr(self, k, v)


class StateCost(_Cost):
    """Joint-state tracking: ``r = [q - q_ref; qd - qd_ref]``.

    Parameters: `q_ref` (nq,) target configuration (rad or m), `qd_ref` (nq,) target velocity (None:
    zero), `weights` a number or (2 nq,) per-residual weights, `weight` the running weight, `terminal_weight`
    the terminal weight.
    """

    __slots__ = ("q_ref", "qd_ref", "weights")

    def __init__(self, q_ref, qd_ref=None, weights=1.0, weight=1.0, terminal_weight=0.0):
        super().__init__(weight, terminal_weight)
        self.q_ref, self.qd_ref, self.weights = q_ref, qd_ref, weights

    def _spec(self):
        return ("state", None, self.q_ref, self.qd_ref, self.weights, self.weight, self.terminal_weight)


class ControlCost(_Cost):
    """Control regularisation: ``r = tau - reference`` (running knots only).

    Parameters: `weights` a number or (nq,) per-joint weights, `reference` (nq,) torque (N m; None: zero),
    `weight` the running weight.
    """

    __slots__ = ("weights", "reference")

    def __init__(self, weights=1.0, reference=None, weight=1.0):
        super().__init__(weight, 0.0)
        self.weights, self.reference = weights, reference

    def _spec(self):
        return ("control", None, self.reference, None, self.weights, self.weight, 0.0)


class FramePositionCost(_Cost):
    """Tool position: ``r = p_frame(q) - target`` in world axes (m).

    Parameters: `frame` a frame name or index, `target` (3,) position (m, world), `weights` a number or (3,)
    per-axis weights, `weight` the running weight, `terminal_weight` the terminal weight.
    """

    __slots__ = ("frame", "target", "weights")

    def __init__(self, frame, target, weights=1.0, weight=1.0, terminal_weight=0.0):
        super().__init__(weight, terminal_weight)
        self.frame, self.target, self.weights = frame, target, weights

    def _spec(self):
        return ("frame_position", self.frame, self.target, None, self.weights, self.weight, self.terminal_weight)


class FrameOrientationCost(_Cost):
    """Tool orientation: ``r = log(R_target^T R_frame(q))``, the rotation vector of the frame relative to
    the target, in the target's axes (rad).

    Parameters: `frame` a frame name or index, `target` (3, 3) rotation matrix or (4, 4) pose (its rotation
    is used), `weights` a number or (3,) per-axis weights, `weight`, `terminal_weight` as in `StateCost`.
    """

    __slots__ = ("frame", "target", "weights")

    def __init__(self, frame, target, weights=1.0, weight=1.0, terminal_weight=0.0):
        super().__init__(weight, terminal_weight)
        self.frame, self.target, self.weights = frame, target, weights

    def _spec(self):
        target = self.target
        if np.shape(target) == (4, 4):
            target = np.asarray(target, dtype=float)[:3, :3]
        return ("frame_orientation", self.frame, target, None, self.weights, self.weight, self.terminal_weight)


class JointLimitCost(_Cost):
    """Joint-limit barrier: ``r_i = q_i - clip(q_i, lower_i, upper_i)`` (zero inside the limits).

    Parameters: `lower`, `upper` (nq,) bounds (None: the robot's joint limits), `weights` a number or (nq,),
    `weight`, `terminal_weight` as in `StateCost`.
    """

    __slots__ = ("lower", "upper", "weights")

    def __init__(self, lower=None, upper=None, weights=1.0, weight=1.0, terminal_weight=0.0):
        super().__init__(weight, terminal_weight)
        self.lower, self.upper, self.weights = lower, upper, weights

    def _spec(self):
        return ("joint_limits", None, self.lower, self.upper, self.weights, self.weight, self.terminal_weight)


@dataclass(frozen=True)
class DDPResult:
    """The solution of `ddp`.

    Fields: `q`, `qd` (T + 1, nq) the states at the knots, `tau` (T, nq) the controls (N m), `gains`
    (T, nq, 2 nq) the Riccati feedback ``tau = tau_t + K_t ([q; qd] - x_t)``, `cost` the total cost,
    `costs` the cost before the first iteration and after each one, `iterations`, `reason`
    (``"converged"``, ``"max_iterations"`` or ``"regularization_limit"``), `stop` the last
    ``sum_t |Q_u,free|^2``, `dt` the knot spacing (s).
    """

    q: np.ndarray
    qd: np.ndarray
    tau: np.ndarray
    gains: np.ndarray
    cost: float
    costs: np.ndarray
    iterations: int
    reason: str
    stop: float
    dt: float

    @property
    def converged(self):
        """Whether the stopping criterion was met."""
        return self.reason == "converged"

    @property
    def states(self):
        """The states ``[q; qd]`` (T + 1, 2 nq)."""
        return np.hstack([self.q, self.qd])

    @property
    def t(self):
        """The knot times (T + 1,) (s)."""
        return np.arange(len(self.q)) * self.dt


def ddp(
    robot,
    q0,
    qd0,
    horizon,
    dt,
    costs,
    tau_limits=True,
    iterations=100,
    warm_start=None,
    tolerance=1e-9,
):
    """Control-limited DDP over the robot's discretised dynamics (box-constrained, Tassa et al. 2014).

    Minimises ``sum_t dt l(x_t, tau_t) + l_T(x_T)`` over `horizon` knots of `dt` seconds from
    ``x_0 = [q0; qd0]`` subject to the semi-implicit Euler step of forward dynamics
    (``qd+ = qd + dt FD(q, qd, tau)``, ``q+ = q + dt qd+``, its Jacobians from the analytical
    derivatives) and the torque limits.

    Parameters: `robot` the model, `q0`, `qd0` (nq,) the initial state, `horizon` the number of knots T,
    `dt` the knot spacing (s), `costs` a list of cost terms (`StateCost`, `ControlCost`,
    `FramePositionCost`, `FrameOrientationCost`, `JointLimitCost`), `tau_limits` True (the robot's effort
    limits), False/None (unbounded), a number or (nq,) array `l` (``-l <= tau <= l``) or a (2, nq) array
    ``[lower, upper]``, `iterations` the iteration budget, `warm_start` a previous `DDPResult` (its
    controls, states and gains, rolled out from `x_0` through its feedback) or a (T, nq) torque array (open
    loop), `tolerance` the convergence threshold on ``sum_t |Q_u,free|^2``. Without a warm start the guess is
    the gravity torque at `q0`. Returns a `DDPResult`. Raises `ShapeError`, `NonFiniteError`, `ArmkitError`
    for bad inputs (or a warm start whose rollout diverges).
    """
    warm = {}
    if isinstance(warm_start, DDPResult):
        warm = dict(warm_tau=warm_start.tau, warm_states=warm_start.states, warm_gains=warm_start.gains)
    elif warm_start is not None:
        warm = dict(warm_tau=warm_start)
    r = _ddp(robot, q0, qd0, int(horizon), dt, costs, tau_limits, int(iterations), tolerance, **warm)
    nq = robot.nq
    states = r["states"]
    return DDPResult(
        q=states[:, :nq],
        qd=states[:, nq:],
        tau=r["tau"],
        gains=r["gains"],
        cost=r["cost"],
        costs=np.asarray(r["costs"]),
        iterations=r["iterations"],
        reason=r["reason"],
        stop=r["stop"],
        dt=float(dt),
    )


def lqr(a, b, q, r):
    """The continuous LQR of ``x_dot = A x + B u`` with cost ``int x^T Q x + u^T R u dt``.

    Parameters: `a` (n, n), `b` (n, m), `q` (n, n) symmetric positive semidefinite, `r` (m, m)
    symmetric positive definite. Returns ``(K, P)``: the gain ``K = R^-1 B^T P`` (m, n) of
    ``u = -K x`` and the Riccati solution `P` (n, n) of `solve_continuous_are`. Raises `ArmkitError`
    when no stabilising solution exists.
    """
    import numpy as np

    p = solve_continuous_are(a, b, q, r)
    k = np.linalg.solve(np.asarray(r, dtype=float), np.asarray(b, dtype=float).T @ p)
    return k, p


def dlqr(a, b, q, r):
    """The discrete LQR of ``x+ = A x + B u`` with cost ``sum x^T Q x + u^T R u``.

    ``a`` (n, n) and ``b`` (n, m) the system, ``q`` (n, n) and ``r`` (m, m) the weights, as for `lqr`. Returns ``(K, P)``: ``K = (R + B^T P B)^-1 B^T P A`` (m, n) of ``u = -K x`` and
    `P` (n, n) of `solve_discrete_are`. Raises `ArmkitError` when no stabilising solution exists.
    """
    import numpy as np

    a, b, r = (np.asarray(x, dtype=float) for x in (a, b, r))
    p = solve_discrete_are(a, b, q, r)
    k = np.linalg.solve(r + b.T @ p @ b, b.T @ p @ a)
    return k, p
