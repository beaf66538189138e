"""Optimal controllers (issue 18): the linear-quadratic regulator about a joint-space equilibrium, and
model-predictive control by DDP."""

from armkit import _core
from armkit._core import _LQR, _MPC

__all__ = ["LQR", "MPC"]


class LQR(_LQR):
    """The linear-quadratic regulator ``u = u_eq - K (x - x_ref)`` (N m), ``x = [q; qd]``.

    The believed `robot`'s dynamics are linearised exactly (the analytical derivatives of
    `Robot.forward_dynamics_derivatives`) about the equilibrium ``(q_ref, 0, u_eq = g(q_ref))``, and `K`
    minimises ``int (x - x_ref)^T Q (x - x_ref) + (u - u_eq)^T R (u - u_eq) dt`` for that linear model
    (the continuous Riccati equation), or its sampled sum when `dt` is given (the discrete Riccati
    equation of the zero-order-hold model, for a controller that runs every `dt` seconds).

    Parameters:
    - `robot`: the model the controller believes.
    - `reference`: ``q_ref`` (nq,), the equilibrium to hold.
    - `Q`: state weight, a scalar, (2 nq,) diagonal or (2 nq, 2 nq) symmetric positive semidefinite.
    - `R`: control weight, a scalar, (nq,) diagonal or (nq, nq) symmetric positive definite.
    - `dt`: None (continuous design) or the sampling period (s).

    Raises `ArmkitError` for bad weights or when no stabilising gain exists.
    """

    @property
    def gain(self):
        """The gain `K`, (nq, 2 nq): ``u = u_eq - K [q - q_ref; qd]``."""
        return _core._lqr_gain(self)

    @property
    def riccati(self):
        """The Riccati solution `P`, (2 nq, 2 nq): the cost-to-go of the linear model is ``x^T P x``."""
        return _core._lqr_riccati(self)

    @property
    def linearization(self):
        """``(A, B)``: the exact linearisation the gain was designed on, (2 nq, 2 nq) and (2 nq, nq)."""
        return _core._lqr_linearization(self)

    @property
    def closed_loop_poles(self):
        """The design's closed-loop poles, complex (2 nq,): eigenvalues of ``A - B K`` (1/s), or of
        ``A_d - B_d K`` (z-plane, inside the unit circle) for a discrete design (`dt` given)."""
        return _core._lqr_poles(self)


class MPC(_MPC):
    """Model-predictive control by control-limited DDP (`armkit.optimize.ddp`), run in the loop.

    Every ``1 / rate`` seconds it re-solves the optimal-control problem (`costs` over `horizon` knots of
    `dt` seconds, the believed `robot`'s semi-implicit Euler dynamics, the torque limits) from the measured
    state, warm-started from its previous plan shifted by the elapsed knots and rolled out through that
    plan's feedback gains; between solves it applies the plan with its Riccati feedback,
    ``tau = clip(tau_i + K_i ([q; qd] - x_i))`` at knot ``i = floor((t - t_solve) / dt)``. Inside
    `Simulation.run` the whole loop runs in Rust (no Python per step).

    Parameters:
    - `robot`: the model the controller believes.
    - `costs`: a list of cost terms of `armkit.optimize` (`StateCost`, `FramePositionCost`, ...).
    - `horizon`: the number of knots; `dt`: the knot spacing (s).
    - `iterations`: DDP iterations per update (1: one Newton-type step per update, warm-started).
    - `rate`: updates per second (Hz); the real-time budget of a solve is ``1 / rate``.
    - `tau_limits`: as in `armkit.optimize.ddp` (True: the robot's effort limits).
    - `first_iterations`: iterations of the first solve (after construction or `reset`).

    Raises `ArmkitError` for bad arguments (see `armkit.optimize.ddp`).
    """

    @property
    def solve_stats(self):
        """The solve times so far: a dict with `solves`, `mean`, `max`, `last` (wall-clock s per solve)
        and `iterations` (total DDP iterations)."""
        return _core._mpc_stats(self)

    def clear_stats(self):
        """Zeroes `solve_stats`."""
        _core._mpc_clear_stats(self)
