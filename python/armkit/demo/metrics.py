"""The demo's measurements: one table row per phase, computed from the simulated log, its spec and verdict.

Specs (`SPEC`): a motion phase passes when its position error stays within 2 mm and its orientation error
within 20 mrad; a contact phase when its mean normal force over the hold window is 10 N within 1 %; no
phase may saturate a joint's torque.
"""

import numpy as np

from armkit.demo.scene import FORCE_N

__all__ = ["SPEC", "LEGEND", "rotation_angle", "phase_metrics", "verdict", "format_table"]

SPEC = {"pos_max_m": 2e-3, "ori_max_rad": 20e-3, "force_error_pct": 1.0, "saturations": 0}

LEGEND = (
    ("T", "the phase's duration (s)"),
    ("pos RMS/max", "tool position error against the phase's reference (mm); (t): contact phases count only "
                    "the tangential part, the normal one is force-controlled"),
    ("ori RMS/max", "tool orientation error, the angle of R_ref^T R (mrad)"),
    ("force mean+-std", "normal force on the table over the phase's hold window (N), target 10 N"),
    ("err", "|mean force - 10 N| / 10 N (%)"),
    ("peak F", "the largest normal force of the phase (N): the impact"),
    ("peak |tau|/limit", "the largest torque against its effort limit, and which joint"),
    ("sat", "steps at which a joint's torque was saturated at its limit"),
    ("work", "actuator work sum_k int |tau_k qd_k| dt (J)"),
    ("sim/wall", "simulated time over wall time"),
    ("spec", "PASS or FAIL: motion pos max <= 2 mm and ori max <= 20 mrad; contact force within 1 % of 10 N; "
             "no saturation"),
)


def rotation_angle(r_ref, r):
    """The angle (rad) of ``R_ref^T R`` for batches ``r_ref``, ``r`` of rotations (n, 3, 3)."""
    rel = np.einsum("nji,njk->nik", r_ref, r)
    c = (np.trace(rel, axis1=1, axis2=2) - 1.0) / 2.0
    return np.arccos(np.clip(c, -1.0, 1.0))


def _rms(x):
    return float(np.sqrt(np.mean(np.square(x)))) if len(x) else float("nan")


def phase_metrics(name, law, t, q, qd, tau, ee_pose, force_n, p_ref, r_ref, effort, saturations, wall,
                  normal=None, kind="motion", force_window=None):
    """The table row of one phase (a dict; `format_table` prints it).

    Inputs: the phase's ``name``, its ``law`` (the controller's name) and ``kind`` ("motion" or "contact"), times ``t (n,)`` (s), ``q``, ``qd``, ``tau (n, nq)``, the tool poses ``ee_pose (n, 4, 4)``, the normal
    force on the table ``force_n (n,)`` (N), the reference ``p_ref (n, 3)``, ``r_ref (n, 3, 3)``, the effort
    limits ``effort (nq,)``, the saturation count, the wall time (s). ``normal`` (3,): when given, the position
    error drops its component along it (the tangential error of a contact phase). ``force_window``: a boolean
    mask of the hold samples (None: no force target).

    Row: duration; RMS and max position error (m) and orientation error (rad); the force's mean, std and error
    (%) over the window; its peak over the phase; peak ``|tau| / effort limit`` and its joint; saturations;
    actuator work ``sum_k int |tau_k qd_k| dt`` (J); simulated time / wall time; and the verdict.
    """
    dt = np.diff(t, prepend=t[0])
    err = p_ref - ee_pose[:, :3, 3]
    if normal is not None:
        n = np.asarray(normal, dtype=float)
        err = err - np.outer(err @ n, n)
    pos_err = np.linalg.norm(err, axis=1)
    ori_err = rotation_angle(r_ref, ee_pose[:, :3, :3])
    ratio = np.abs(tau) / np.where(np.isfinite(effort), effort, np.inf)
    peak_joint = int(np.argmax(np.max(ratio, axis=0)))
    row = {
        "phase": name,
        "kind": kind,
        "controller": law,
        "duration_s": round(float(t[-1] - t[0] + (dt[1] if len(dt) > 1 else 0.0)), 9),
        "pos_rms_m": _rms(pos_err),
        "pos_max_m": float(np.max(pos_err)),
        "pos_axes": "xyz" if normal is None else "tangential",
        "ori_rms_rad": _rms(ori_err),
        "ori_max_rad": float(np.max(ori_err)),
        "force_mean_N": None,
        "force_std_N": None,
        "force_error_pct": None,
        "force_peak_N": float(np.max(force_n)) if len(force_n) else 0.0,
        "peak_torque_ratio": float(np.max(ratio)),
        "peak_torque_joint": peak_joint,
        "peak_torque_Nm": float(np.max(np.abs(tau[:, peak_joint]))),
        "saturations": int(saturations),
        "work_J": float(np.sum(np.sum(np.abs(tau * qd), axis=1) * dt)),
        "realtime_factor": float((t[-1] - t[0]) / wall) if wall > 0 else float("inf"),
        "wall_s": float(wall),
    }
    if force_window is not None and np.any(force_window):
        f = force_n[force_window]
        row["force_mean_N"] = float(np.mean(f))
        row["force_std_N"] = float(np.std(f))
        row["force_error_pct"] = float(100.0 * abs(np.mean(f) - FORCE_N) / FORCE_N)
    row["pass"], row["failed"] = verdict(row)
    return row


def verdict(row):
    """``(passed, reasons)`` of a row against `SPEC`: a motion phase's position and orientation maxima, a
    contact phase's force error, and every phase's saturations."""
    why = []
    if row["kind"] == "motion":
        if not row["pos_max_m"] <= SPEC["pos_max_m"]:
            why.append(f"position max {1e3 * row['pos_max_m']:.2f} mm > {1e3 * SPEC['pos_max_m']:.0f} mm")
        if not row["ori_max_rad"] <= SPEC["ori_max_rad"]:
            why.append(f"orientation max {1e3 * row['ori_max_rad']:.1f} mrad > {1e3 * SPEC['ori_max_rad']:.0f} mrad")
    else:
        e = row["force_error_pct"]
        if e is None or not e <= SPEC["force_error_pct"]:
            got = "no contact" if e is None else f"{row['force_mean_N']:.2f} N"
            why.append(f"force {got}, not 10 N within {SPEC['force_error_pct']:.0f} %")
    if row["saturations"] > SPEC["saturations"]:
        why.append(f"{row['saturations']} saturated steps")
    return not why, why


def format_table(rows, legend=True):
    """The phase table of ``rows`` (`phase_metrics` dicts) as fixed-width text, one line per phase, then one
    line per failed phase with its reasons, then the legend of the columns unless ``legend`` is False."""
    head = (f"{'phase':<15} {'law':<18} {'T [s]':>5} {'pos RMS/max [mm]':>18} {'ori RMS/max [mrad]':>18} "
            f"{'force mean+-std [N]':>19} {'err %':>5} {'peak F [N]':>10} {'peak |tau|/limit':>16} {'sat':>4} "
            f"{'work [J]':>8} {'sim/wall':>8} {'spec':>4}")
    lines = [head, "-" * len(head)]
    for r in rows:
        force = "-" if r["force_mean_N"] is None else f"{r['force_mean_N']:.3f} +- {r['force_std_N']:.3f}"
        err = "-" if r["force_error_pct"] is None else f"{r['force_error_pct']:.2f}"
        pos = f"{1e3 * r['pos_rms_m']:.2f}/{1e3 * r['pos_max_m']:.2f}"
        if r["pos_axes"] != "xyz":
            pos = "(t) " + pos
        ori = f"{1e3 * r['ori_rms_rad']:.2f}/{1e3 * r['ori_max_rad']:.2f}"
        lines.append(
            f"{r['phase']:<15} {r['controller']:<18} {r['duration_s']:>5.2f} {pos:>18} {ori:>18} {force:>19} "
            f"{err:>5} {r['force_peak_N']:>10.2f} {100 * r['peak_torque_ratio']:>8.1f} % (j{r['peak_torque_joint'] + 1:<2}) "
            f"{r['saturations']:>4} {r['work_J']:>8.2f} {r['realtime_factor']:>7.1f}x {'PASS' if r['pass'] else 'FAIL':>4}")
    for r in rows:
        if not r["pass"]:
            lines.append(f"FAIL {r['phase']}: " + "; ".join(r["failed"]))
    if legend:
        lines.append("")
        lines += [f"  {k}: {v}" for k, v in LEGEND]
    return "\n".join(lines)
