"""Joint and Cartesian trajectories, evaluated in Rust.

Every constructor returns a `JointTrajectory` or a `CartesianTrajectory`:

- ``traj(t) -> (q, qd, qdd)``, each ``(dof,)`` (a joint trajectory), or ``(T (4, 4), twist (6,), acc (6,))``
  (a Cartesian one: world axes, twist rows ``[v; w]`` with ``v`` the velocity of the frame's origin and
  ``w`` the angular velocity, as ``robot.jacobian(q, reference="world") @ qd``; ``acc`` its derivative);
- ``traj.sample(ts)``: the same at every time of ``ts`` (``(n,)``), stacked on a leading axis;
- ``traj.duration`` (s) and, for joint trajectories, ``traj.dof``.

On the closed interval ``[0, duration]`` a trajectory is its motion: ``traj(duration)`` is the end position,
velocity and acceleration of the profile (``quintic(1, 2, 10, qd1=1)(10)[1] == 1``, a trapezoid ends with
``qdd = -a``). Outside it the trajectory is held: the start before 0, the end after ``duration``, both with
zero velocity and acceleration. Trajectories are evaluated in the Rust core, so a controller given one
(``armkit.control.PD(robot, reference=traj)``, ...) follows it inside the simulation loop without Python.
They pickle (the constructor call is replayed).

Time laws (``profile=``) are rest-to-rest scalar profiles ``s(t)`` from 0 to 1; a point-to-point motion
is ``q(t) = q0 + (q1 - q0) s(t)``, the same ``s`` for every coordinate (they finish together):

- ``"cubic"``: ``s = 3 tau^2 - 2 tau^3``, ``tau = t / T``; peak ``sd = 1.5 / T``, ``sdd = 6 / T^2``;
- ``"quintic"`` = ``"minimum_jerk"``: ``s = 10 tau^3 - 15 tau^4 + 6 tau^5`` (zero boundary velocity and
  acceleration; the minimiser of the integrated squared jerk, Flash & Hogan 1985); peak
  ``sd = 1.875 / T``, ``sdd = 5.774 / T^2``;
- ``"trapezoidal"`` (LSPB): constant acceleration ``A`` for ``ta``, cruise at ``V = A ta``, constant
  deceleration, ``V (T - ta) = 1``;
- ``"double_s"``: jerk-limited seven-segment profile (Biagiotti & Melchiorri 2008, sec. 3.4).

Limits (``v_max``, ``a_max``, ``j_max``: a scalar or one per coordinate, ``inf`` = none; ``robot=`` takes
``v_max = robot.velocity_limits``) make the motion synchronised and as short as allowed: with
``h = q1 - q0``, the law runs at ``V = min_j v_max_j / |h_j|`` (likewise ``A``, ``J``), so the slowest
coordinate reaches its limit and the others stay below theirs. Given both a duration and limits, the
duration is used and checked against the limits (``ArmkitError`` when too short).

Errors: ``armkit.ShapeError`` (wrong lengths, NaN), ``armkit.ArmkitError`` (non-positive durations,
non-increasing times, limits ``<= 0``, a non-rigid transform, unknown profile or kind).
"""

import numpy as np

from armkit import _core
from armkit._core import CartesianTrajectory, JointTrajectory

__all__ = [
    "JointTrajectory",
    "CartesianTrajectory",
    "cubic",
    "quintic",
    "minimum_jerk",
    "trapezoidal",
    "double_s",
    "point_to_point",
    "spline",
    "lspb_via",
    "line",
    "arc",
    "via_poses",
    "state_to_state",
    "retime",
]


def _recorded(traj, name, **kwargs):
    """Remembers the public call `name(**kwargs)` that built `traj` (replayed by pickling)."""
    clean = {}
    for k, v in kwargs.items():
        if isinstance(v, np.ndarray):
            v = v.copy()
        clean[k] = v
    traj._set_recipe((name, clean))
    return traj


def _rebuild(name, kwargs):
    """Rebuilds a trajectory from its recorded constructor call (used by pickle)."""
    return globals()[name](**kwargs)


def _limits(robot, v_max):
    """`v_max`, defaulting to the robot's velocity limits when `robot` is given."""
    if v_max is None and robot is not None:
        return np.asarray(robot.velocity_limits, dtype=float)
    return v_max


def point_to_point(q0, q1, duration=None, profile="quintic", *, v_max=None, a_max=None, j_max=None, robot=None):
    """A synchronised rest-to-rest joint motion ``q(t) = q0 + (q1 - q0) s(t)`` along the law ``profile``.

    q0, q1: ``(dof,)`` start and goal (rad or m). duration: ``T`` (s) or None for the shortest motion
    within the limits. profile: "cubic", "quintic", "minimum_jerk", "trapezoidal" or "double_s" (see the
    module docstring for each ``s(t)``). v_max, a_max, j_max: scalars or ``(dof,)``, ``> 0`` (``inf`` =
    none); robot: supplies ``v_max = robot.velocity_limits`` when v_max is None. The coordinate with the
    smallest ``limit / |q1 - q0|`` sets the duration and every coordinate arrives at ``T``.

    Returns a `JointTrajectory`. Errors: ``ShapeError`` (lengths, NaN), ``ArmkitError`` (bad duration,
    limits, profile, a duration too short for the limits).
    """
    v_max = _limits(robot, v_max)
    t = _core._joint_profile(q0, q1, profile, duration, v_max, a_max, j_max)
    return _recorded(t, "point_to_point", q0=q0, q1=q1, duration=duration, profile=profile, v_max=v_max,
                     a_max=a_max, j_max=j_max)


def _nonzero(x):
    return x is not None and np.any(np.asarray(x, dtype=float) != 0.0)


def cubic(q0, q1, duration=None, qd0=None, qd1=None, *, v_max=None, a_max=None, robot=None):
    """Cubic point-to-point motion, per coordinate ``q(t) = a0 + a1 t + a2 t^2 + a3 t^3``.

    With ``h = q1 - q0``: ``a0 = q0``, ``a1 = qd0``, ``a2 = (3 h - (2 qd0 + qd1) T) / T^2``,
    ``a3 = (-2 h + (qd0 + qd1) T) / T^3``, so that ``q(0) = q0``, ``q(T) = q1``, ``qd(0) = qd0``,
    ``qd(T) = qd1`` (zeros by default). The acceleration is linear in t and jumps at the ends.

    q0, q1, qd0, qd1: ``(dof,)``; duration ``T`` (s). Without a duration (rest to rest only) the shortest
    cubic within the limits v_max, a_max (scalars or ``(dof,)``; robot: supplies ``v_max =
    robot.velocity_limits``): ``T = max(1.5 |h_j| / v_max_j, sqrt(6 |h_j| / a_max_j))`` over j.
    At ``T`` it returns ``(q1, qd1, qdd(T))``; after ``T`` it holds ``q1`` at rest (also when ``qd1 != 0``).
    """
    if _nonzero(qd0) or _nonzero(qd1):
        if duration is None:
            raise _core.ArmkitError("cubic: boundary velocities need a duration")
        t = _core._joint_polynomial(q0, q1, duration, 3, qd0, qd1)
    else:
        t = _core._joint_profile(q0, q1, "cubic", duration, _limits(robot, v_max), a_max, None)
    return _recorded(t, "cubic", q0=q0, q1=q1, duration=duration, qd0=qd0, qd1=qd1, v_max=_limits(robot, v_max),
                     a_max=a_max)


def quintic(q0, q1, duration=None, qd0=None, qd1=None, qdd0=None, qdd1=None, *, v_max=None, a_max=None,
            robot=None):
    """Quintic point-to-point motion meeting position, velocity and acceleration at both ends.

    Per coordinate ``q(t) = sum_{i<=5} a_i t^i`` with ``a0 = q0``, ``a1 = qd0``, ``a2 = qdd0 / 2`` and (with
    ``h = q1 - q0``; Biagiotti & Melchiorri 2008, eq. 2.5)
    ``a3 = (20 h - (8 qd1 + 12 qd0) T - (3 qdd0 - qdd1) T^2) / (2 T^3)``,
    ``a4 = (-30 h + (14 qd1 + 16 qd0) T + (3 qdd0 - 2 qdd1) T^2) / (2 T^4)``,
    ``a5 = (12 h - 6 (qd1 + qd0) T + (qdd1 - qdd0) T^2) / (2 T^5)``.
    Rest to rest (the default) it is ``q0 + h (10 tau^3 - 15 tau^4 + 6 tau^5)``, ``tau = t / T``; then,
    without a duration, the shortest one within the limits v_max, a_max (robot: supplies ``v_max =
    robot.velocity_limits``):
    ``T = max(1.875 |h_j| / v_max_j, sqrt(5.774 |h_j| / a_max_j))``.

    All vectors ``(dof,)``; duration ``T`` (s). After ``T`` it holds ``q1`` at rest.
    """
    if _nonzero(qd0) or _nonzero(qd1) or _nonzero(qdd0) or _nonzero(qdd1):
        if duration is None:
            raise _core.ArmkitError("quintic: boundary velocities or accelerations need a duration")
        t = _core._joint_polynomial(q0, q1, duration, 5, qd0, qd1, qdd0, qdd1)
    else:
        t = _core._joint_profile(q0, q1, "quintic", duration, _limits(robot, v_max), a_max, None)
    return _recorded(t, "quintic", q0=q0, q1=q1, duration=duration, qd0=qd0, qd1=qd1, qdd0=qdd0, qdd1=qdd1,
                     v_max=_limits(robot, v_max), a_max=a_max)


def minimum_jerk(q0, q1, duration=None, *, v_max=None, a_max=None, robot=None):
    """Minimum-jerk rest-to-rest motion: ``q(t) = q0 + (q1 - q0) (10 tau^3 - 15 tau^4 + 6 tau^5)``.

    ``tau = t / T``. Among motions from rest to rest in time ``T`` it minimises ``int |dddq|^2 dt``
    (Flash & Hogan 1985), and equals the rest-to-rest quintic. q0, q1: ``(dof,)``; duration ``T`` (s) or
    None with the limits v_max, a_max or robot (see `quintic`).
    """
    t = _core._joint_profile(q0, q1, "minimum_jerk", duration, _limits(robot, v_max), a_max, None)
    return _recorded(t, "minimum_jerk", q0=q0, q1=q1, duration=duration, v_max=_limits(robot, v_max),
                     a_max=a_max)


def trapezoidal(q0, q1, duration=None, *, v_max=None, a_max=None, robot=None):
    """Trapezoidal-velocity (LSPB) synchronised motion ``q = q0 + (q1 - q0) s(t)``.

    ``s`` accelerates at ``A`` for ``ta``, cruises at ``V = A ta``, decelerates at ``A``; ``V (T - ta) = 1``.

    - ``v_max``/``a_max`` (or ``robot=`` and ``a_max``), no duration: the shortest motion,
      ``V = min_j v_max_j / |h_j|``, ``A = min_j a_max_j / |h_j|``, ``ta = V / A``, ``T = 1 / V + V / A``;
      triangular (``ta = 1 / sqrt(A)``, ``T = 2 ta``) when ``V^2 > A``.
    - a duration and ``a_max``: the blend using the full acceleration (Siciliano et al., Robotics, 4.6),
      ``ta = T / 2 - sqrt(A^2 T^2 - 4 A) / (2 A)`` (needs ``A >= 4 / T^2``), checked against ``v_max``.
    - a duration only: ``ta = T / 3`` (``V = 1.5 / T``), or cruise exactly at ``v_max`` if that is lower.

    q0, q1: ``(dof,)``; duration (s); limits scalars or ``(dof,)``. Errors: ``ArmkitError`` when the limits
    cannot be met in the duration, or are ``<= 0``.
    """
    v_max = _limits(robot, v_max)
    t = _core._joint_profile(q0, q1, "trapezoidal", duration, v_max, a_max, None)
    return _recorded(t, "trapezoidal", q0=q0, q1=q1, duration=duration, v_max=v_max, a_max=a_max)


def double_s(q0, q1, duration=None, *, v_max=None, a_max=None, j_max=None, robot=None):
    """Jerk-limited double-S (seven-segment) synchronised motion ``q = q0 + (q1 - q0) s(t)``.

    ``s`` has jerk ``+J, 0, -J`` while accelerating (the acceleration saturating at ``A`` if reached),
    cruises at ``vlim <= V``, and mirrors while decelerating (Biagiotti & Melchiorri 2008, sec. 3.4, with
    zero boundary velocities). With ``vlim`` the peak velocity the acceleration phase lasts
    ``ta = A / J + vlim / A`` when ``vlim >= A^2 / J``, else ``2 sqrt(vlim / J)``; the shortest motion
    cruises at ``V`` if ``V ta(V) <= 1``, else peaks at the ``vlim < V`` with ``vlim ta(vlim) = 1``.

    v_max, a_max, j_max are required (scalars or ``(dof,)``; ``robot=`` supplies v_max); a duration, when
    given, must be at least the minimum and stretches the law in time (all limits still hold).
    """
    v_max = _limits(robot, v_max)
    t = _core._joint_profile(q0, q1, "double_s", duration, v_max, a_max, j_max)
    return _recorded(t, "double_s", q0=q0, q1=q1, duration=duration, v_max=v_max, a_max=a_max, j_max=j_max)


def spline(times, waypoints, kind="natural", *, qd0=None, qd1=None, velocities=None):
    """A joint trajectory through ``waypoints[k]`` at ``times[k]`` (``t_0 >= 0``, strictly increasing).

    times: ``(n + 1,)`` (s); waypoints: ``(n + 1, dof)``. kind:

    - ``"natural"``: the C2 cubic spline with ``qdd = 0`` at both ends (scipy ``CubicSpline``,
      ``bc_type="natural"``); the second derivatives ``M_k`` solve
      ``h_{k-1} M_{k-1} + 2 (h_{k-1} + h_k) M_k + h_k M_{k+1} = 6 (d_k - d_{k-1})``,
      ``h_k = t_{k+1} - t_k``, ``d_k = (q_{k+1} - q_k) / h_k``;
    - ``"clamped"``: the C2 cubic spline with end velocities ``qd0``, ``qd1`` (zeros: scipy's
      ``"clamped"``);
    - ``"heuristic"``: C1 piecewise cubic (Hermite) with via velocities ``(d_{k-1} + d_k) / 2`` where the
      adjacent slopes have the same sign and 0 where they change sign (Siciliano et al., eq. 4.9), end
      velocities ``qd0``, ``qd1``; with ``velocities=`` (``(n + 1, dof)``) those velocities instead
      (also ``kind="hermite"``);
    - ``"quintic"``: C2 piecewise quintic meeting, at each knot, the position and the velocity and
      acceleration of the clamped cubic spline, with zero end accelerations (starts and ends at rest,
      without an acceleration jump).

    Before ``times[0]`` and after ``times[-1]`` it holds the end waypoints at rest; ``duration`` is
    ``times[-1]``. Errors: ``ArmkitError`` (fewer than 2 times, times not increasing, unknown kind),
    ``ShapeError`` (waypoints not one row per time, NaN).
    """
    t = _core._joint_spline(times, waypoints, kind, qd0, qd1, velocities)
    return _recorded(t, "spline", times=times, waypoints=waypoints, kind=kind, qd0=qd0, qd1=qd1,
                     velocities=velocities)


def lspb_via(times, waypoints, a_max):
    """Linear segments with parabolic blends through via points (Craig, Introduction to Robotics, 7.3).

    Per coordinate, with ``|qdd| = a_max`` in every blend: it starts at rest at ``waypoints[0]`` and ends at
    rest at ``waypoints[-1]`` exactly at ``times[0]`` / ``times[-1]``; the linear segments lie on the lines
    through the interior waypoints (velocity ``(q_{k+1} - q_k) / (t_{k+1} - t_k)``), joined by blends of
    ``|v_k - v_{k-1}| / a_max`` centred on ``t_k`` (so interior waypoints are approached, not passed
    through). The end blends last ``td - sqrt(td^2 - 2 |h| / a_max)``. C1.

    times ``(n + 1,)``; waypoints ``(n + 1, dof)``; a_max scalar or ``(dof,)``. Errors: ``ArmkitError``
    when a_max is too small for the timing (a blend would not fit), or ``<= 0``.
    """
    t = _core._joint_lspb_via(times, waypoints, a_max)
    return _recorded(t, "lspb_via", times=times, waypoints=waypoints, a_max=a_max)


_LIMIT_DOC = """v_max (m/s), a_max (m/s^2), j_max (m/s^3): linear limits along the path; w_max (rad/s), dw_max
    (rad/s^2): angular limits of the orientation geodesic. Without a duration the shortest motion within
    them (the stricter of linear and angular sets it); with one, it is checked against them."""


def line(T0, T1, duration=None, profile="quintic", *, v_max=None, a_max=None, j_max=None, w_max=None,
         dw_max=None):
    """A straight line from ``T0`` to ``T1`` (``(4, 4)`` world_from_frame), orientation on the geodesic.

    ``p(s) = p0 + s (p1 - p0)``, ``R(s) = R0 exp(s log(R0^T R1))`` with ``s = s(t)`` the law ``profile``
    ("cubic", "quintic", "minimum_jerk", "trapezoidal", "double_s"). Twist (world axes)
    ``[v; w] = [(p1 - p0) sd; R0 log(R0^T R1) sd]``, acceleration the same with ``sdd``.

    {limits}

    Returns a `CartesianTrajectory`. Errors: ``ArmkitError`` (a non-rigid transform, a bad duration or
    limit), ``ShapeError`` (not ``(4, 4)``, NaN).
    """
    t = _core._cartesian_line(T0, T1, duration, profile, v_max, a_max, j_max, w_max, dw_max)
    return _recorded(t, "line", T0=T0, T1=T1, duration=duration, profile=profile, v_max=v_max, a_max=a_max,
                     j_max=j_max, w_max=w_max, dw_max=dw_max)


def arc(T0, T1, duration=None, *, centre=None, via=None, axis=None, profile="quintic", v_max=None, a_max=None,
        j_max=None, w_max=None, dw_max=None):
    """A circular arc from ``T0``'s position to ``T1``'s, orientation on the geodesic from ``T0`` to ``T1``.

    Either ``centre=c`` (``(3,)``; ``|p0 - c| = |p1 - c|`` to 1e-6 of the radius): the short way in the
    plane of the two radii, or with ``axis=n`` turning positively about ``n`` (angle in ``(0, 2 pi]``, a
    full circle when the positions coincide); or ``via=p`` (``(3,)``): the circle through ``p0``, ``p``,
    ``p1`` in that order. ``p(s) = c + Rot(n, s phi) (p0 - c)``; ``v = phi sd n x r``,
    ``a = phi sdd n x r + (phi sd)^2 n x (n x r)``, ``r = p - c``; ``w = R0 log(R0^T R1) sd``.

    profile: the time law along the arc (as in `line`). {limits} ``a_max`` bounds the tangential acceleration.

    Errors: ``ArmkitError`` (unequal radii, collinear points, neither or both of centre and via, ...).
    """
    t = _core._cartesian_arc(T0, T1, duration, centre, via, axis, profile, v_max, a_max, j_max, w_max, dw_max)
    return _recorded(t, "arc", T0=T0, T1=T1, duration=duration, centre=centre, via=via, axis=axis,
                     profile=profile, v_max=v_max, a_max=a_max, j_max=j_max, w_max=w_max, dw_max=dw_max)


def via_poses(poses, times=None, profile="quintic", *, v_max=None, a_max=None, j_max=None, w_max=None,
              dw_max=None):
    """Straight-line segments through ``poses`` (``(n, 4, 4)``), each a `line` at rest at its ends.

    With ``times`` (``(n,)``, ``t_0 >= 0``, strictly increasing) segment ``k`` runs on
    ``[t_k, t_{k+1}]``; without, each segment takes the shortest time within the limits, one after the
    other from ``t = 0``; profile: each segment's time law (as in `line`). {limits}

    Errors: ``ArmkitError`` (fewer than 2 poses, bad times, a non-rigid pose), ``ShapeError``.
    """
    t = _core._cartesian_via_poses(poses, times, profile, v_max, a_max, j_max, w_max, dw_max)
    return _recorded(t, "via_poses", poses=poses, times=times, profile=profile, v_max=v_max, a_max=a_max,
                     j_max=j_max, w_max=w_max, dw_max=dw_max)


def state_to_state(q0, q1, qd0=None, qdd0=None, qd1=None, qdd1=None, *, v_max, a_max, j_max, synchronize="time",
                   duration=None, via=None, pass_through=False):
    """The time-optimal jerk-limited motion from ``(q0, qd0, qdd0)`` to ``(q1, qd1, qdd1)``.

    Per coordinate the jerk is piecewise constant in ``{-j_max, 0, +j_max}`` with ``|qd| <= v_max`` and
    ``|qdd| <= a_max`` throughout (exactly: the velocity and acceleration extremes are analytic). The profile
    is a brake when the start state is beyond the limits (``|qdd0| > a_max``, or ``qd0 + qdd0 |qdd0| / (2
    j_max)`` beyond ``+-v_max``: braking first, as Ruckig does), then the fastest change of ``(qd, qdd)`` to a
    peak velocity ``vp`` at zero acceleration, a cruise at ``vp``, and the fastest change to ``(qd1, qdd1)``
    (the seven-phase profiles of Berscheid & Kroeger, RSS 2021). Its duration is the minimum over ``vp``.

    q0, q1: ``(dof,)`` start and target positions (rad or m); qd0, qdd0, qd1, qdd1: ``(dof,)`` or scalars
    (default 0). v_max, a_max, j_max: scalars or ``(dof,)``, ``> 0`` (``v_max``, ``a_max`` may be ``inf``;
    ``j_max`` finite). synchronize: ``"time"`` (every coordinate re-planned, not scaled, to end with the
    slowest at the smallest common duration, skipping each one's blocked intervals of durations),
    ``"phase"`` (as ``"time"``, but when every boundary velocity and acceleration is parallel to ``q1 - q0``
    one profile scaled per coordinate: a straight line in joint space) or ``"none"`` (each coordinate on
    its own minimum time, then holding its end acceleration). duration: a minimum duration (s).

    via: ``(m, dof)`` intermediate waypoints (default none): the motion is one time-synchronised profile per
    leg ``q0 -> via[0] -> ... -> q1``. pass_through: ``False`` stops at each waypoint (zero velocity and
    acceleration: each leg is exactly ``state_to_state`` between them); ``True`` passes each at zero
    acceleration with velocities chosen by a local search, started at stopping, for a shorter total time
    (never slower than stopping; every leg still exact, so the limits and the waypoints hold exactly).
    With ``via``, ``synchronize`` must be ``"time"`` and ``duration`` None.

    Returns a `JointTrajectory`: ``traj.duration`` (s), ``traj.sample(ts) -> (Q, QD, QDD)``; at
    ``t = duration`` it is in the target state, after it holds ``q1`` at rest.

    Errors: ``ShapeError`` (lengths, NaN), ``ArmkitError`` (limits ``<= 0``, a target velocity or
    acceleration beyond the limits, an unknown ``synchronize``).
    """
    if via is not None:
        if synchronize != "time" or duration is not None:
            raise _core.ArmkitError("state_to_state: with via, synchronize must be 'time' and duration None")
        t = _core._state_to_state_via(q0, via, q1, qd0, qdd0, qd1, qdd1, v_max=v_max, a_max=a_max, j_max=j_max,
                                      pass_through=bool(pass_through))
        return _recorded(t, "state_to_state", q0=q0, q1=q1, qd0=qd0, qdd0=qdd0, qd1=qd1, qdd1=qdd1, v_max=v_max,
                         a_max=a_max, j_max=j_max, via=via, pass_through=pass_through)
    t = _core._state_to_state(q0, q1, qd0, qdd0, qd1, qdd1, v_max=v_max, a_max=a_max, j_max=j_max,
                              synchronize=synchronize, duration=duration)
    return _recorded(t, "state_to_state", q0=q0, q1=q1, qd0=qd0, qdd0=qdd0, qd1=qd1, qdd1=qdd1, v_max=v_max,
                     a_max=a_max, j_max=j_max, synchronize=synchronize, duration=duration)


def _joint_path_of(path, robot, grid):
    """A `JointTrajectory` for `path`: itself, or for a `CartesianTrajectory` the clamped cubic spline
    through IK solutions of its poses at ``grid + 1`` evenly spaced times (each seeded with the last)."""
    if isinstance(path, JointTrajectory):
        return path
    if not isinstance(path, CartesianTrajectory):
        raise _core.ArmkitError("retime: path must be a JointTrajectory or a CartesianTrajectory")
    if robot is None:
        raise _core.ArmkitError("retime: a Cartesian path needs robot= (its IK gives the joint path)")
    ts = np.linspace(0.0, path.duration, grid + 1)
    poses, _, _ = path.sample(ts)
    seed = None
    qs = []
    for T in poses:
        r = robot.ik(T, seed=seed)
        if not r.success:
            raise _core.ArmkitError(f"retime: no IK solution for the pose at t = {ts[len(qs)]:.4g} s")
        qs.append(r.q)
        seed = r.q
    return spline(ts, np.array(qs), "clamped")


def retime(path, *, robot=None, v_max=None, a_max=None, tau_max=None, j_max=None, grid=None):
    """The time-optimal timing of a path under joint velocity, acceleration and torque limits (TOPP-RA).

    path: a `JointTrajectory`, its time read as the path parameter ``s`` (only its geometry ``q(s)`` is
    kept), or a `CartesianTrajectory` (then ``robot`` is required: its poses at ``grid + 1`` times are
    solved by ``robot.ik`` and joined by a clamped cubic spline). With ``x = sd^2`` and ``u = sdd`` the
    limits are linear in ``(x, u)``: ``|q'(s)| sqrt(x) <= v_max``, ``|q' u + q'' x| <= a_max``,
    ``|m(s) u + c(s) x + g(s)| <= tau_max`` with ``m = H q'``, ``c = H q'' + C(q, q') q'`` and ``g`` from
    armkit's RNEA on ``robot``. Reachability analysis (Pham & Pham, IEEE T-RO 2018) on ``grid`` intervals of
    ``s`` (default 100): a backward pass of controllable sets, then the greedy forward pass, from rest to
    rest. The result is checked between grid points (16 times per interval, with the exact RNEA torque) and
    the bounds backed off where a check exceeds a limit, so that no sample exceeds them.

    v_max, a_max, tau_max: scalars or ``(dof,)`` (``inf`` = none); robot: an `armkit.Robot` (needed for
    tau_max; ``v_max`` defaults to ``robot.velocity_limits`` when a robot is given and no limit is).
    j_max: not supported yet (raises). Returns a `JointTrajectory` (``.duration``, ``.sample``).

    Errors: ``ArmkitError`` (a statically infeasible path: gravity alone beyond ``tau_max`` somewhere; no
    limit given; IK failure on a Cartesian path), ``ShapeError`` (limit lengths, NaN).
    """
    if j_max is not None:
        raise _core.ArmkitError("retime: a jerk limit is not supported yet (use state_to_state for jerk limits)")
    n_grid = 100 if grid is None else int(grid)
    jpath = _joint_path_of(path, robot, n_grid)
    if v_max is None and a_max is None and tau_max is None:
        if robot is None:
            raise _core.ArmkitError("retime: give at least one of v_max, a_max, tau_max")
        v_max = np.asarray(robot.velocity_limits, dtype=float)
    t = _core._retime(jpath, robot, v_max, a_max, tau_max, n_grid)
    return _recorded(t, "retime", path=path, robot=robot, v_max=v_max, a_max=a_max, tau_max=tau_max, grid=grid)


# The Cartesian constructors share the paragraph on limits (a docstring cannot be an expression).
for _f in (line, arc, via_poses):
    _f.__doc__ = _f.__doc__.replace("{limits}", _LIMIT_DOC)
del _f
