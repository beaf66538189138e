"""Optimal control: the algebraic Riccati equations of the linear-quadratic regulator (issue 18).

The solvers run in the Rust core (`crates/armkit/src/optimize/riccati.rs`); `armkit.control.LQR` uses them
on the exact linearisation of a robot about an equilibrium (`Robot.state_space`, built on the analytical
`Robot.forward_dynamics_derivatives`).
"""

from armkit._core import solve_continuous_are, solve_discrete_are

__all__ = ["solve_continuous_are", "solve_discrete_are", "lqr", "dlqr"]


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

    Parameters as `lqr`. Returns ``(K, P)``: ``K = (R + B^T P B)^-1 B^T P A`` (m, n) of ``u = -K x`` and
    `P` (n, n) of `solve_discrete_are`. Raises `ArmkitError` when no stabilising solution exists.
    """
    import numpy as np

    a, b, r = (np.asarray(x, dtype=float) for x in (a, b, r))
    p = solve_discrete_are(a, b, q, r)
    k = np.linalg.solve(r + b.T @ p @ b, b.T @ p @ a)
    return k, p
