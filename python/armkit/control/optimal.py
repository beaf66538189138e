"""Optimal controllers (issue 18): the linear-quadratic regulator about a joint-space equilibrium."""

from armkit import _core
from armkit._core import Controller

__all__ = ["LQR"]


class LQR(Controller):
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

    def __new__(cls, robot, reference, Q, R, dt=None):
        return super().__new__(cls, "lqr", robot, dict(reference=reference, Q=Q, R=R, dt=dt))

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
