"""The demo's outputs: PNG plots with the phases as named bands, ``log.npz``, ``summary.json`` and
``report.html`` (what each phase does and what to look at, the table with its verdicts, the plots)."""

import html
import json
import os
import time

import numpy as np

from armkit.demo.metrics import LEGEND, SPEC
from armkit.demo.phases import EXPLAIN
from armkit.demo.scene import FORCE_N

__all__ = ["write_outputs", "write_summary", "write_html", "PLOTS"]

PLOTS = ("joints.png", "errors.png", "path.png", "force.png", "torques.png", "manipulability.png")


def write_outputs(out, robot, scene, log, rows, info):
    """Writes the plots of ``log`` (`armkit.demo.cli.run_demo`'s dict) for ``robot`` on ``scene``, ``log.npz``,
    ``summary.json`` and ``report.html`` (with the table ``rows``) into ``out``; returns the wall time
    spent (s) and the list of files. ``info``: extra keys of the summary (tool-frame note, gains, options)."""
    t0 = time.perf_counter()
    np.savez(os.path.join(out, "log.npz"), **{k: v for k, v in log.items() if isinstance(v, np.ndarray)})
    pngs = _write_plots(out, robot, scene, log)
    files = ["log.npz"] + pngs + ["summary.json", "report.html"]
    write_summary(out, robot, scene, rows, info, {})
    write_html(out, robot, scene, rows, pngs, info, {})
    return time.perf_counter() - t0, files


def write_summary(out, robot, scene, rows, info, timings):
    """Writes ``out/summary.json``: the robot, the tool frame, the scene, the rows (per phase ``pos_max_m``,
    ``ori_max_rad``, ``force_mean_N``, ``saturations``, ``pass``, ...), ``passed``, the keys of ``info`` and the ``timings``."""
    summary = {"robot": robot.name, "tip": robot.end_effector, "phases": rows, "passed": all(r["pass"] for r in rows),
               "timings_s": timings, "table_z_m": scene.table_z, "table_point_m": list(map(float, scene.contact)),
               "table_normal": list(map(float, scene.normal)), "force_target_N": FORCE_N, "spec": SPEC, **info}
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)


def _write_plots(out, robot, scene, log):
    import matplotlib

    if matplotlib.get_backend().lower() != "agg":
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from armkit import plot

    # Plot at most ~2000 points per line (log.npz keeps every sample).
    n = len(log["t"])
    stride = max(1, n // 2000)
    t = log["t"][::stride]
    sub = {k: v[::stride] for k, v in log.items() if isinstance(v, np.ndarray) and len(v) == n}
    names = []
    bounds = log["phase_bounds"]
    t_edges = [log["t"][min(b, n - 1)] for b in bounds]
    phase_names = [str(p) for p in log["phase_names"]]

    def save(fig, name):
        fig.savefig(os.path.join(out, name), dpi=80)
        plt.close(fig)
        names.append(name)

    def bands(ax):
        """Alternate grey bands with the phase's name at the top of each."""
        for k, name in enumerate(phase_names):
            a, b = t_edges[k], t_edges[k + 1]
            if k % 2:
                ax.axvspan(a, b, color="0.92", zorder=0)
            ax.text(0.5 * (a + b), 0.98, name, transform=ax.get_xaxis_transform(), ha="center", va="top",
                    fontsize=7, color="0.35")

    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    # Joint positions against their reference.
    fig, ax = plt.subplots(figsize=(9, 4))
    for k in range(robot.nq):
        ax.plot(t, sub["q"][:, k], color=colors[k % len(colors)], label=robot.joint_names[k])
        ax.plot(t, sub["q_ref"][:, k], "--", color=colors[k % len(colors)], linewidth=0.8)
    bands(ax)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("q [rad]")
    ax.set_title("joint positions (dashed: joint reference, in the joint-space phase)")
    ax.legend(fontsize=6, ncol=7, loc="lower right")
    fig.subplots_adjust(left=0.09, right=0.98, top=0.9, bottom=0.13)
    save(fig, "joints.png")
    # Tracking errors against the specs.
    fig, axes = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    axes[0].semilogy(t, np.maximum(sub["pos_error"], 1e-9))
    axes[0].axhline(SPEC["pos_max_m"], color="k", linestyle=":", linewidth=0.8)
    axes[0].set_ylabel("position error [m]")
    axes[1].semilogy(t, np.maximum(sub["ori_error"], 1e-9), color="C3")
    axes[1].axhline(SPEC["ori_max_rad"], color="k", linestyle=":", linewidth=0.8)
    axes[1].set_ylabel("orientation error [rad]")
    axes[1].set_xlabel("t [s]")
    for ax in axes:
        bands(ax)
    axes[0].set_title("tool tracking errors (dotted: the motion spec; contact phases: tangential position only)")
    fig.subplots_adjust(left=0.09, right=0.98, top=0.9, bottom=0.13)
    save(fig, "errors.png")
    # Tool path with the table.
    path_log = type("PathLog", (), {"ee_pose": sub["ee_pose"]})()
    fig = plot.plot_path(path_log, planes=[(scene.contact, scene.normal)], reference=sub["p_ref"],
                         title="tool path (dashed: reference) and the table")
    save(fig, "path.png")
    # Contact force.
    fig, ax = plt.subplots(figsize=(9, 3.5))
    ax.plot(t, sub["force_n"], label="normal force on the table")
    ax.axhline(FORCE_N, color="k", linestyle="--", linewidth=0.8, label=f"{FORCE_N:.0f} N target")
    bands(ax)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("force [N]")
    ax.legend(fontsize=8, loc="center left")
    fig.subplots_adjust(left=0.09, right=0.98, top=0.9, bottom=0.13)
    save(fig, "force.png")
    # Torques against the limits.
    fig, ax = plt.subplots(figsize=(9, 4))
    lim = np.asarray(robot.effort_limits, dtype=float)
    for k in range(robot.nq):
        ax.plot(t, sub["tau"][:, k] / (lim[k] if np.isfinite(lim[k]) else 1.0), color=colors[k % len(colors)],
                label=robot.joint_names[k])
    ax.axhline(1.0, color="k", linestyle=":")
    ax.axhline(-1.0, color="k", linestyle=":")
    ax.set_ylim(-1.1, 1.1)
    bands(ax)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("tau / effort limit [-]")
    ax.set_title("joint torques against their limits (dotted: +-1)")
    ax.legend(fontsize=6, ncol=7, loc="lower right")
    fig.subplots_adjust(left=0.09, right=0.98, top=0.9, bottom=0.13)
    save(fig, "torques.png")
    # Manipulability along the path.
    fig, ax = plt.subplots(figsize=(9, 3))
    ax.plot(t, sub["manipulability"])
    bands(ax)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("sqrt(det(J J^T)) [-]")
    ax.set_title("manipulability along the path")
    fig.subplots_adjust(left=0.09, right=0.98, top=0.9, bottom=0.13)
    save(fig, "manipulability.png")
    return names


def write_html(out, robot, scene, rows, pngs, info, timings):
    """Writes ``out/report.html`` for ``robot`` on ``scene``: a few sentences per phase (what it does, what to look at), the table with each
    phase's verdict and the reasons of a failure (``rows``), the notes of ``info``, the legend, the plots
    ``pngs`` and the wall ``timings``."""
    cols = [("phase", "phase"), ("controller", "law"), ("duration_s", "T [s]"), ("pos_rms_m", "pos RMS [mm]"),
            ("pos_max_m", "pos max [mm]"), ("ori_rms_rad", "ori RMS [mrad]"), ("ori_max_rad", "ori max [mrad]"),
            ("force_mean_N", "force mean [N]"), ("force_std_N", "force std [N]"), ("force_error_pct", "error [%]"),
            ("force_peak_N", "peak F [N]"), ("peak_torque_ratio", "peak |tau|/limit [%]"),
            ("saturations", "saturations"), ("work_J", "work [J]"), ("realtime_factor", "sim/wall")]
    scale = {"pos_rms_m": 1e3, "pos_max_m": 1e3, "ori_rms_rad": 1e3, "ori_max_rad": 1e3, "peak_torque_ratio": 100}
    body = ["<tr>" + "".join(f"<th>{html.escape(h)}</th>" for _, h in cols) + "<th>spec</th></tr>"]
    for r in rows:
        cells = []
        for key, _ in cols:
            v = r[key]
            if v is None:
                cells.append("-")
            elif isinstance(v, float):
                cells.append(f"{v * scale.get(key, 1):.3g}")
            else:
                cells.append(html.escape(str(v)))
        verdict = "PASS" if r["pass"] else "FAIL: " + html.escape("; ".join(r["failed"]))
        colour = "#dfd" if r["pass"] else "#fdd"
        body.append("<tr>" + "".join(f"<td>{c}</td>" for c in cells) + f'<td style="background:{colour}">{verdict}'
                    "</td></tr>")
    phases = "\n".join(f"<li><b>{html.escape(r['phase'])}</b> ({html.escape(r['controller'])}): "
                       f"{html.escape(EXPLAIN.get(r['phase'], ''))}</li>" for r in rows)
    legend = "\n".join(f"<li><b>{html.escape(k)}</b>: {html.escape(v)}</li>" for k, v in LEGEND)
    imgs = "\n".join(f'<figure><img src="{p}" alt="{p}"><figcaption>{p}</figcaption></figure>' for p in pngs)
    times = ", ".join(f"{k} {v:.2f} s" for k, v in timings.items()) or "-"
    passed = all(r["pass"] for r in rows)
    notes = "".join(f"<li>{html.escape(str(v))}</li>" for v in info.values() if isinstance(v, str))
    page = f"""<!doctype html>
<html><head><meta charset="utf-8"><title>armkit demo: {html.escape(robot.name)}</title>
<style>body{{font-family:sans-serif;margin:2em;max-width:1000px}} table{{border-collapse:collapse}}
td,th{{border:1px solid #bbb;padding:3px 8px;text-align:right}} img{{max-width:900px}}</style></head>
<body><h1>armkit demo: {html.escape(robot.name)} (tool {html.escape(robot.end_effector)}):
{"every phase in spec" if passed else "a phase out of spec"}</h1>
<p>The arm moves its tool to a table, presses on it with 10 N, slides 15 cm along it at 10 N and lifts off,
in one simulated run ({html.escape(scene.describe())}). Every number below is measured from the simulated
log. A motion phase is in spec when its tool stays within {1e3 * SPEC['pos_max_m']:.0f} mm and
{1e3 * SPEC['ori_max_rad']:.0f} mrad of its reference, a contact phase when its mean force is 10 N within
{SPEC['force_error_pct']:.0f} %; no phase may saturate a joint.</p>
<ul>{notes}</ul>
<h2>The phases</h2><ol>{phases}</ol>
<h2>The measurements</h2>
<table>{''.join(body)}</table>
<ul>{legend}</ul>
<p>Wall time: {html.escape(times)}. Raw arrays: <a href="log.npz">log.npz</a>; the numbers: <a href="summary.json">summary.json</a>.</p>
<h2>The plots</h2>
<p>Grey and white bands are the phases, named at the top of each plot.</p>
{imgs}
</body></html>
"""
    with open(os.path.join(out, "report.html"), "w") as f:
        f.write(page)
