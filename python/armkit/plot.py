"""Plots of robots and simulation logs (matplotlib; install with ``pip install "armkit[plot]"``).

Every function returns the matplotlib ``Figure`` it drew and saves it when given ``save=PATH`` (any
format matplotlib knows from the suffix: ``.png``, ``.pdf``, ``.svg``). None of them calls ``plt.show()``.

- `plot_log(log)`: joint positions against their joint reference (or the tool position against a
  task-space reference), tracking errors, torques against their limits, the contact force (when there is
  contact) and the energy of a simulation run, one subplot each, against time.
- `plot_path(log)`: the tool path in 3-D with the environment's planes.
- `plot_ellipsoids(robot, q)`: the translational velocity and force manipulability ellipsoids at the tool.
- `plot_workspace(robot)`: sampled reachable tool positions coloured by manipulability.

Logs are duck-typed: any object with numpy-array attributes named like `armkit.Simulation.run`'s `Log`
(``t (n,)``, ``q``/``qd``/``tau``/``tau_cmd`` ``(n, nq)``, ``ee_pose (n, 4, 4)``, ``contact_wrench``/``ft``
``(n, 6)``, ``energy (n,)``, ``reference (n, k)``, ``error (n, m)``) works; missing attributes
(absent, ``None`` or empty) just leave their subplot out.
"""

import numpy as np

__all__ = ["plot_log", "plot_path", "plot_ellipsoids", "plot_workspace", "ellipsoid_axes"]


def _plt():
    try:
        import matplotlib.pyplot as plt  # headless machines fall back to Agg by themselves
    except ImportError as e:  # pragma: no cover - exercised only without matplotlib
        raise ImportError('armkit.plot needs matplotlib: pip install "armkit[plot]"') from e
    return plt


def _arr(log, name):
    """`log.name` as a float array, or None when absent, None or empty."""
    value = getattr(log, name, None)
    if value is None:
        return None
    value = np.asarray(value, dtype=float)
    if value.size == 0:
        return None
    return value


def _finish(fig, save):
    if save is not None:
        fig.savefig(save, dpi=110)
    return fig


def _joint_labels(robot, nq):
    if robot is not None and len(getattr(robot, "joint_names", [])) == nq:
        return list(robot.joint_names)
    return [f"q{k + 1}" for k in range(nq)]


def _task_reference(ref, log, kind):
    """Whether ``ref (n, k)`` is a task-space pose reference ``[x, y, z, qw, qx, qy, qz]`` (a task-space
    controller's ``log.reference``) rather than a joint reference: ``kind`` "pose" or "joint" says so; "auto"
    decides from the data (7 columns whose last four are unit quaternions on every row, and a log with
    ``ee_pose``)."""
    if kind == "pose":
        return True
    if kind == "joint" or ref is None or ref.ndim != 2 or ref.shape[1] != 7 or _arr(log, "ee_pose") is None:
        return False
    return bool(np.all(np.abs(np.linalg.norm(ref[:, 3:], axis=1) - 1.0) < 1e-6))


def plot_log(log, robot=None, reference=None, save=None, title=None, reference_kind="auto"):
    """One figure with a subplot per recorded quantity of a simulation log, against time ``t`` [s].

    Subplots, each present only when the log has the data:
    1. joint positions ``q (n, nq)`` [rad] (solid) and, dashed, the joint reference: ``reference`` (an
       ``(n, nq)`` array given here) or ``log.reference`` when it has ``nq`` columns and is not a pose;
    2. with a task-space (pose) reference ``[x, y, z, qw, qx, qy, qz]`` (a task-space controller's
       ``log.reference``): the tool position ``log.ee_pose[:, :3, 3]`` [m] (solid) against the reference
       position (dashed), x, y, z;
    3. tracking errors ``log.error (n, m)``: with ``m == 6`` (a pose error ``[linear; angular]``) the norms of
       the position [m] and orientation [rad] parts, otherwise one line per column;
    4. joint torques ``log.tau (n, nq)`` [N m] (or ``tau_cmd``); with ``robot`` given, its finite effort limits
       as dotted lines, the axis range covering them;
    5. contact force ``log.contact_wrench[:, :3]`` (or ``log.ft``) [N]: x, y, z and the norm, only when some
       force is nonzero (no empty panel without contact);
    6. energy ``log.energy (n,)`` [J].

    log: the `armkit.sim.Log` (or any object with those attributes); robot: the `armkit.Robot` (joint names,
    effort limits); reference: an ``(n, nq)`` joint reference overriding ``log.reference``; save: a path to
    save the figure; title: the figure's title; reference_kind: "auto", "joint" or "pose" (how to read
    ``log.reference``, see `_task_reference`).

    Returns the Figure (its axes in that order, each with a ``[unit]`` in its labels). Raises ValueError when
    the log has no ``t`` or nothing to plot.
    """
    plt = _plt()
    t = _arr(log, "t")
    if t is None:
        raise ValueError("plot_log: the log has no time array `t`")
    q = _arr(log, "q")
    ref = np.asarray(reference, dtype=float) if reference is not None else _arr(log, "reference")
    pose_ref = None
    if reference is None and _task_reference(ref, log, reference_kind):
        pose_ref, ref = ref, None
    err = _arr(log, "error")
    tau = _arr(log, "tau")
    if tau is None:
        tau = _arr(log, "tau_cmd")
    wrench = _arr(log, "contact_wrench")
    if wrench is None or not np.any(wrench[:, :3]):
        ft = _arr(log, "ft")
        wrench = ft if ft is not None and np.any(ft[:, :3]) else None
    energy = _arr(log, "energy")
    ee = _arr(log, "ee_pose")
    panels = [p for p, v in (("q", q), ("pose", pose_ref), ("error", err), ("tau", tau), ("force", wrench),
                             ("energy", energy)) if v is not None]
    if not panels:
        raise ValueError("plot_log: the log has none of q, error, tau, contact_wrench, energy")
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 2.3 * len(panels) + 0.6), sharex=True, squeeze=False)
    axes = axes[:, 0]
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, panel in zip(axes, panels):
        if panel == "q":
            labels = _joint_labels(robot, q.shape[1])
            for k in range(q.shape[1]):
                ax.plot(t, q[:, k], color=colors[k % len(colors)], label=labels[k])
            if ref is not None and ref.ndim == 2 and ref.shape == q.shape:
                for k in range(q.shape[1]):
                    ax.plot(t, ref[:, k], "--", color=colors[k % len(colors)], linewidth=0.9)
                ax.set_title("joint positions (dashed: reference)", fontsize=9)
            else:
                ax.set_title("joint positions", fontsize=9)
            ax.set_ylabel("q [rad]")
            ax.legend(fontsize=6, ncol=min(q.shape[1], 7), loc="upper right")
        elif panel == "pose":
            for k, name in enumerate("xyz"):
                if ee is not None:
                    ax.plot(t, ee[:, k, 3], color=colors[k], label=name)
                ax.plot(t, pose_ref[:, k], "--", color=colors[k], linewidth=0.9)
            ax.set_ylabel("tool position [m]")
            ax.set_title("tool position (dashed: task reference)", fontsize=9)
            ax.legend(fontsize=6, ncol=3, loc="upper right")
        elif panel == "error":
            err2 = err.reshape(len(err), -1)
            if err2.shape[1] == 6:
                ax.plot(t, np.linalg.norm(err2[:, :3], axis=1), label="|position error| [m]")
                ax2 = ax.twinx()
                ax2.plot(t, np.linalg.norm(err2[:, 3:], axis=1), color="C3", label="|orientation error| [rad]")
                ax2.set_ylabel("orientation [rad]", color="C3")
                ax.set_ylabel("position [m]")
                ax.set_title("tracking error norms", fontsize=9)
            else:
                for k in range(err2.shape[1]):
                    ax.plot(t, err2[:, k], label=f"e{k + 1}")
                ax.set_ylabel("error [rad or m]")
                ax.set_title("tracking error", fontsize=9)
                ax.legend(fontsize=6, ncol=min(err2.shape[1], 7), loc="upper right")
        elif panel == "tau":
            labels = _joint_labels(robot, tau.shape[1])
            for k in range(tau.shape[1]):
                ax.plot(t, tau[:, k], color=colors[k % len(colors)], label=labels[k])
            lim = np.asarray(robot.effort_limits, dtype=float) if robot is not None else np.array([])
            if lim.shape == (tau.shape[1],) and np.any(np.isfinite(lim)):
                for k in np.flatnonzero(np.isfinite(lim)):
                    for sign in (1.0, -1.0):
                        ax.axhline(sign * lim[k], color=colors[k % len(colors)], linestyle=":", linewidth=0.8)
                # The range covers every finite limit and every torque, so that each dotted line is visible.
                top = 1.08 * max(np.max(lim[np.isfinite(lim)]), np.max(np.abs(tau)))
                ax.set_ylim(-top, top)
                ax.set_title("joint torques (dotted: effort limits)", fontsize=9)
            else:
                ax.set_title("joint torques", fontsize=9)
            ax.set_ylabel("tau [N m]")
        elif panel == "force":
            for k, name in enumerate("xyz"):
                ax.plot(t, wrench[:, k], label=f"f{name}")
            ax.plot(t, np.linalg.norm(wrench[:, :3], axis=1), "k", linewidth=1.2, label="|f|")
            ax.set_ylabel("force [N]")
            ax.set_title("contact force", fontsize=9)
            ax.legend(fontsize=6, ncol=4, loc="upper right")
        elif panel == "energy":
            ax.plot(t, energy, "k")
            ax.set_ylabel("energy [J]")
            ax.set_title("total energy", fontsize=9)
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return _finish(fig, save)


def _plane_patch(point, normal, center, half):
    """Corners (4, 3) of a square of half-width `half` [m] in the plane through `point` with unit `normal`,
    centred on the projection of `center`."""
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    p = np.asarray(point, dtype=float)
    c = np.asarray(center, dtype=float)
    c = c - np.dot(c - p, n) * n
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(n, helper)
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    return np.array([c + half * (su * u + sv * v) for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1))])


def _planes_of(log, planes):
    if planes is None:
        planes = getattr(log, "planes", None) or getattr(log, "contacts", None) or []
    out = []
    for pl in planes:
        if isinstance(pl, dict):
            out.append((pl["point"], pl["normal"]))
        elif hasattr(pl, "point") and hasattr(pl, "normal"):
            out.append((pl.point, pl.normal))
        else:
            point, normal = pl[0], pl[1]
            out.append((point, normal))
    return out


def _set_equal_3d(ax, pts):
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    mid, half = (lo + hi) / 2, max((hi - lo).max() / 2, 1e-3)
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)


def plot_path(log, planes=None, reference=None, robot=None, q=None, save=None, title=None):
    """The tool path ``log.ee_pose[:, :3, 3]`` (world frame, m) as a 3-D line, with the environment's planes.

    ``planes``: a list of ``armkit.sim.Plane`` (anything with ``point`` and ``normal``), ``(point, normal)``
    pairs or dicts; default ``log.planes`` / ``log.contacts`` when present. Each is drawn as a translucent
    square centred under the path. ``reference``: an optional ``(n, 3)`` desired path (dashed).
    ``robot``/``q``: also draw the robot's frame chain at ``q`` (default: the log's first ``q``).
    Start and end are marked; ``title`` the figure's title, ``save`` a path to save it. Returns the Figure (one 3-D axes); ``fig.armkit_path`` holds ``{"path" (n, 3),
    "planes": [corners (4, 3) of each drawn square]}``.
    """
    plt = _plt()
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    poses = _arr(log, "ee_pose")
    if poses is None or poses.ndim != 3 or poses.shape[1:] != (4, 4):
        raise ValueError("plot_path: the log needs ee_pose of shape (n, 4, 4)")
    path = poses[:, :3, 3]
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(111, projection="3d")
    ax.plot(path[:, 0], path[:, 1], path[:, 2], "C0", linewidth=1.8, label="tool path")
    ax.scatter(*path[0], color="C2", s=25, label="start")
    ax.scatter(*path[-1], color="C3", s=25, label="end")
    pts = [path]
    if reference is not None:
        ref = np.asarray(reference, dtype=float)
        ax.plot(ref[:, 0], ref[:, 1], ref[:, 2], "k--", linewidth=0.9, label="reference")
        pts.append(ref)
    if robot is not None:
        qq = q if q is not None else (_arr(log, "q")[0] if _arr(log, "q") is not None else robot.neutral())
        chain = robot.fk_all(np.asarray(qq, dtype=float))[:, :3, 3]
        ax.plot(chain[:, 0], chain[:, 1], chain[:, 2], "o-", color="0.4", markersize=3, label="robot")
        pts.append(chain)
    span = np.ptp(np.concatenate(pts), axis=0).max()
    half = max(0.6 * span, 0.15)
    center = path.mean(axis=0)
    drawn = []
    for k, (point, normal) in enumerate(_planes_of(log, planes)):
        corners = _plane_patch(point, normal, center, half)
        drawn.append(corners)
        poly = Poly3DCollection([corners], alpha=0.25, facecolor="tan", edgecolor="0.5")
        poly.set_label("plane" if k == 0 else None)
        ax.add_collection3d(poly)
        pts.append(corners)
    _set_equal_3d(ax, np.concatenate(pts))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title(title or "tool path (world frame)")
    ax.legend(fontsize=7, loc="upper left")
    fig.armkit_path = {"path": path, "planes": drawn}
    fig.tight_layout()
    return _finish(fig, save)


def ellipsoid_axes(robot, q, frame=None):
    """The translational manipulability ellipsoids of ``frame`` at ``q``, from ``J_p``, the 3 linear rows of
    the world Jacobian: ``J_p = U diag(sigma) V^T``.

    Returns ``(axes (3, 3), sigma (3,))``: the principal directions (unit columns of U, world axes) and the
    singular values. The velocity ellipsoid ``{J_p qd : |qd| <= 1}`` has semi-axes ``sigma`` [m/s per rad/s];
    the force ellipsoid ``{f : |J_p^T f| <= 1}`` has the same directions and semi-axes ``1 / sigma``
    [N per N m] (infinite along a lost direction, ``sigma = 0``). ``robot.velocity_ellipsoid`` gives the
    6-D version, which mixes m/s and rad/s.
    """
    jp = np.asarray(robot.jacobian(np.asarray(q, dtype=float), frame), dtype=float)[:3]
    u, s, _ = np.linalg.svd(jp, full_matrices=True)
    sigma = np.zeros(3)
    sigma[: len(s)] = s
    return u, sigma


def _ellipsoid_surface(center, axes, lengths, n=24):
    uu, vv = np.meshgrid(np.linspace(0, 2 * np.pi, n), np.linspace(0, np.pi, n // 2))
    sphere = np.stack([np.cos(uu) * np.sin(vv), np.sin(uu) * np.sin(vv), np.cos(vv)], axis=-1)
    pts = (sphere * lengths) @ axes.T + center
    return pts[..., 0], pts[..., 1], pts[..., 2]


def plot_ellipsoids(robot, q, frame=None, scale=None, save=None, title=None):
    """The velocity and force manipulability ellipsoids (translational part) at the tool, side by side.

    Left: ``{J_p qd : |qd| <= 1}`` (semi-axes ``sigma_i``); right: ``{f : |J_p^T f| <= 1}`` (semi-axes
    ``1 / sigma_i``), both centred at the origin of ``frame`` (default the end effector) at ``q (nq,)`` and
    drawn over the robot's frame chain (world frame, m). The two are drawn to scale with a factor each
    (``scale``: a pair, default so that the longest semi-axis is 40 % of the arm's extent), given in the titles;
    a lost direction (``sigma < 1e-9``) is flat in the velocity ellipsoid and clipped at 10 times the largest
    finite semi-axis in the force ellipsoid (said in the title). The course's singularity section: near a
    singularity one velocity axis shrinks and the matching force axis grows.

    The semi-axes are those of `ellipsoid_axes`; ``save`` a path to save the figure. Returns the Figure (two 3-D
    axes); ``fig.armkit_ellipsoids``
    holds ``{"axes", "sigma", "center", "scale"}``.
    """
    plt = _plt()
    q = np.asarray(q, dtype=float)
    axes_u, sigma = ellipsoid_axes(robot, q, frame)
    center = np.asarray(robot.fk(q, frame), dtype=float)[:3, 3]
    chain = np.asarray(robot.fk_all(q), dtype=float)[:, :3, 3]
    extent = max(np.ptp(chain, axis=0).max(), np.linalg.norm(center - chain[0]), 0.1)
    lost = sigma < 1e-9
    vel_len = np.where(lost, 0.0, sigma)
    finite = 1.0 / sigma[~lost] if np.any(~lost) else np.array([1.0])
    force_len = np.where(lost, 10 * finite.max(), 1.0 / np.where(lost, 1.0, sigma))
    if scale is None:
        scale = (0.4 * extent / max(vel_len.max(), 1e-12), 0.4 * extent / max(force_len.max(), 1e-12))
    fig = plt.figure(figsize=(11, 5))
    for k, (name, lengths, unit) in enumerate(
        (("velocity", vel_len, "m/s per rad/s"), ("force", force_len, "N per N m"))
    ):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        ax.plot(chain[:, 0], chain[:, 1], chain[:, 2], "o-", color="0.3", markersize=3)
        x, y, z = _ellipsoid_surface(center, axes_u, scale[k] * lengths)
        ax.plot_surface(x, y, z, color="C0" if k == 0 else "C1", alpha=0.35, linewidth=0)
        for i in range(3):
            seg = np.stack([center - scale[k] * lengths[i] * axes_u[:, i], center + scale[k] * lengths[i] * axes_u[:, i]])
            ax.plot(seg[:, 0], seg[:, 1], seg[:, 2], color="k", linewidth=0.8)
        _set_equal_3d(ax, np.concatenate([chain, np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)]))
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        semi = ", ".join("inf" if (lost[i] and k == 1) else f"{lengths[i]:.3g}" for i in range(3))
        note = " (lost direction clipped)" if (k == 1 and lost.any()) else ""
        ax.set_title(f"{name} ellipsoid: semi-axes {semi} {unit}\ndrawn x{scale[k]:.3g}{note}", fontsize=8)
    if title:
        fig.suptitle(title)
    fig.armkit_ellipsoids = {"axes": axes_u, "sigma": sigma, "center": center, "scale": tuple(scale)}
    fig.tight_layout()
    return _finish(fig, save)


def manipulability_batch(robot, qs, frame=None):
    """Yoshikawa's manipulability ``sqrt(det(J J^T))`` (6-row world Jacobian; ``J^T J`` when nq < 6) of each
    row of ``qs (n, nq)``, one batched Jacobian call. Returns ``(n,)``."""
    jac = np.asarray(robot.jacobian(np.asarray(qs, dtype=float), frame), dtype=float)
    if jac.ndim == 2:
        jac = jac[None]
    gram = jac @ np.swapaxes(jac, 1, 2) if jac.shape[2] >= jac.shape[1] else np.swapaxes(jac, 1, 2) @ jac
    return np.sqrt(np.clip(np.linalg.det(gram), 0.0, None))


def plot_workspace(robot, n=4000, seed=0, frame=None, save=None, title=None):
    """The reachable workspace of ``frame`` (default the end effector): ``n`` configurations drawn uniformly
    within the joint limits (``robot.random_configurations(n, seed)``), their tool positions (world, m) as a
    3-D scatter coloured by the manipulability ``sqrt(det(J J^T))`` (`manipulability_batch`) with a colour bar.

    ``title``: the figure's title; ``save``: a path to save it. Returns the Figure; ``fig.armkit_workspace`` holds ``{"q", "positions", "manipulability"}``.
    """
    plt = _plt()
    qs = np.asarray(robot.random_configurations(int(n), seed=seed), dtype=float)
    poses = np.asarray(robot.fk(qs, frame), dtype=float)
    pos = poses[:, :3, 3]
    w = manipulability_batch(robot, qs, frame)
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(111, projection="3d")
    sc = ax.scatter(pos[:, 0], pos[:, 1], pos[:, 2], c=w, s=2, cmap="viridis")
    cb = fig.colorbar(sc, ax=ax, shrink=0.7)
    cb.set_label("manipulability sqrt(det(J J^T))")
    _set_equal_3d(ax, pos)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title(title or f"{robot.name}: {len(pos)} reachable tool positions")
    fig.armkit_workspace = {"q": qs, "positions": pos, "manipulability": w}
    fig.tight_layout()
    return _finish(fig, save)
