"""Interaction controllers of `armkit.control` and the choice of their parameters.

Sign conventions: the force/torque sensor reports the wrench the *environment exerts on the tool* (in the
sensor frame); the controllers re-express it in world axes at the controlled frame's origin. A desired
force ``force`` is the force the *tool applies to the environment*.

Passive compliance (a physical spring between flange and tool) needs no controller: model it in the
environment, e.g. a compliant plane ``armkit.sim.Plane(..., stiffness=k)``, whose stiffness then acts in
series with the controller's (see `predicted_contact_force`), or a prismatic joint with a spring in the
URDF (a ``<joint type="prismatic">`` between flange and tool, its stiffness as a joint-space PD).

Choosing impedance parameters (the course notes' last section):

- stiffness ``K``: low against a stiff environment (the contact force is ``K k_e / (K + k_e)`` times the
  reference's penetration, so a low ``K`` bounds the force), high against a compliant one or in free space;
- inertia ``M``: high along directions where contact is expected (slow, gentle accelerations on impact),
  low where free motion is wanted;
- damping ``D = 2 zeta sqrt(M K)`` sets the transient (`impedance_gains`).

All controllers take the task-space keyword arguments of `armkit.control.task` (``reference``, ``frame``,
``orientation_error``, ``mask``, ``posture``, ``posture_gain``, ``projector``, ...) and
``force_filter`` (cut-off of a first-order low-pass on the reading, Hz; 0 = none) and ``force_bias``
(a known sensor offset ``(6,)`` in the sensor frame, subtracted).
"""

import numpy as np

from armkit._core import Admittance, DirectForce, HybridForceMotion, Impedance  # noqa: F401  (re-exported)

__all__ = ["DirectForce", "HybridForceMotion", "Impedance", "Admittance", "impedance_gains",
           "predicted_contact_force"]


def _as_matrix(x, n, what):
    a = np.asarray(x, dtype=float)
    if a.ndim == 0:
        return np.eye(n) * float(a)
    if a.shape == (n,):
        return np.diag(a)
    if a.shape == (n, n):
        return a.copy()
    raise ValueError(f"{what}: expected a scalar, shape ({n},) or ({n}, {n}), got {a.shape}")


def _sqrtm_spd(a):
    w, v = np.linalg.eigh((a + a.T) / 2)
    if np.any(w < 0):
        raise ValueError("expected a symmetric positive semi-definite matrix")
    return (v * np.sqrt(w)) @ v.T


def impedance_gains(stiffness, damping_ratio=0.7, inertia=1.0, n=6):
    """Impedance parameters from a stiffness, a damping ratio and an inertia.

    ``D = 2 zeta sqrt(M K)`` per axis; for full matrices the modal generalisation
    ``D = 2 zeta M^(1/2) sqrtm(M^(-1/2) K M^(-1/2)) M^(1/2)`` (every mode of ``M x'' + D x' + K x = 0`` gets
    the ratio ``zeta``). ``stiffness``, ``inertia``: scalar, ``(n,)`` or ``(n, n)`` (``n = 6`` by default:
    ``[linear; angular]``), ``damping_ratio`` a scalar or ``(n,)``. Returns
    ``dict(stiffness=K, damping=D, inertia=M)`` of ``(n, n)`` arrays, ready for ``Impedance(robot,
    **impedance_gains(...), reference=...)``. ``ValueError`` for negative stiffness/ratio or a non-SPD inertia.
    """
    k = _as_matrix(stiffness, n, "stiffness")
    m = _as_matrix(inertia, n, "inertia")
    z = np.asarray(damping_ratio, dtype=float)
    if not (np.all(np.isfinite(k)) and np.all(np.isfinite(m)) and np.all(np.isfinite(z))):
        raise ValueError("impedance_gains: non-finite input")
    if np.any(z < 0):
        raise ValueError("damping_ratio must be >= 0")
    if np.any(np.linalg.eigvalsh((m + m.T) / 2) <= 0):
        raise ValueError("inertia must be symmetric positive definite")
    m_half = _sqrtm_spd(m)
    m_half_inv = np.linalg.inv(m_half)
    s = _sqrtm_spd(m_half_inv @ k @ m_half_inv)
    if z.ndim == 0:
        d = 2.0 * float(z) * m_half @ s @ m_half
    elif z.shape == (n,):
        zs = np.sqrt(np.diag(z))
        d = 2.0 * m_half @ zs @ s @ zs @ m_half
    else:
        raise ValueError(f"damping_ratio: expected a scalar or shape ({n},)")
    return dict(stiffness=k, damping=(d + d.T) / 2, inertia=m)


def predicted_contact_force(stiffness, environment_stiffness, penetration, inertia=None, damping=None, dt=None):
    """The steady contact force of an impedance against a spring environment, and the contact mode.

    Along one axis, a controller of stiffness ``k`` whose reference is ``penetration`` (m) beyond the surface
    of an environment of stiffness ``environment_stiffness`` ``k_e`` (N/m) settles at ``F = k k_e / (k + k_e) * penetration`` (two
    springs in series). With ``inertia`` ``m`` (kg) the contact mode has ``omega = sqrt((k + k_e) / m)``
    (rad/s) and, with ``damping`` ``d``, the ratio ``d / (2 sqrt(m (k + k_e)))``. With ``dt`` as well the
    contact mode under a sampled controller (``k``, ``d`` held over each period ``dt``, the environment
    continuous) is checked: ``stable`` says whether that period is stable and ``dt_max`` is the largest
    stable period (the predicted stable range ``0 < dt < dt_max``; ``None`` when every tried period up to
    1 s is stable). Returns a dict with ``force``, ``effective_stiffness`` and, when computable,
    ``omega``, ``damping_ratio``, ``stable``, ``dt_max``. Scalars only (one axis).
    """
    k, ke, pen = float(stiffness), float(environment_stiffness), float(penetration)
    if k < 0 or ke < 0 or not np.isfinite(k + ke + pen):
        raise ValueError("stiffnesses must be finite and >= 0")
    keff = k * ke / (k + ke) if k + ke > 0 else 0.0
    out = dict(force=keff * max(pen, 0.0), effective_stiffness=keff)
    if inertia is None:
        return out
    m = float(inertia)
    if not m > 0:
        raise ValueError("inertia must be > 0")
    out["omega"] = float(np.sqrt((k + ke) / m))
    if damping is None:
        return out
    d = float(damping)
    out["damping_ratio"] = d / (2.0 * np.sqrt(m * (k + ke)))
    if dt is None:
        return out

    def radius(h):
        # exact discretisation of m x'' = -k_e x + u, u = -k x_k - d v_k held over h
        from scipy.linalg import expm
        a = np.array([[0.0, 1.0], [-ke / m, 0.0]])
        blk = np.zeros((3, 3))
        blk[:2, :2] = a
        blk[1, 2] = 1.0 / m
        e = expm(blk * h)
        phi, gam = e[:2, :2], e[:2, 2:3]
        return max(abs(np.linalg.eigvals(phi - gam @ np.array([[k, d]]))))

    out["stable"] = bool(radius(float(dt)) < 1.0)
    grid = np.geomspace(1e-6, 1.0, 200)
    bad = [h for h in grid if radius(h) >= 1.0]
    if not bad:
        out["dt_max"] = None
    else:
        hi = bad[0]
        lo = grid[max(0, np.searchsorted(grid, hi) - 1)]
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if radius(mid) < 1.0 else (lo, mid)
        out["dt_max"] = lo
    return out
