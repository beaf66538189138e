"""``armkit demo``: the command line, and `run_demo`, which turns a robot and a scene into a log and a table."""

import argparse
import json
import os
import sys
import time

import numpy as np

from armkit.demo import metrics, phases, report, scene as scn
from armkit.demo.scene import DemoError

__all__ = ["run_demo", "main"]


def run_demo(robot, scene, controller="osc", dt=1e-3, integrator="semi_implicit_euler", progress=True):
    """Simulates the phases (`armkit.demo.phases`) and measures them (`armkit.demo.metrics`).

    robot: the `armkit.Robot` (its end effector is the tool); scene: the `armkit.demo.scene.Scene`;
    controller: the task-space law of the motion phases (``"osc"``, ``"jt-pd"``, ``"ik-ct"``); dt (s) and
    integrator: the simulator's; progress: a progress bar on standard error. Returns ``(log, rows, gains,
    sim_wall_s)``: ``log`` a dict of arrays over the whole run (one clock; ``phase`` (n,) the phase index of
    each sample, ``phase_bounds`` the first sample of each phase), ``rows`` one `metrics.phase_metrics` row
    per phase.
    """
    gains = phases.design_gains(robot, scene, dt)
    plan = phases.build_phases(robot, scene, controller, gains)
    sim = phases.make_simulation(robot, scene, dt, integrator)
    parts, wall = phases.simulate(sim, plan, scene.q0, progress)
    rows, offset = [], 0.0
    for k, ((name, kind, duration, law, ref, axes, window), part) in enumerate(zip(plan, parts)):
        t_run = part["t"]
        t_local = t_run - offset
        pose_d = np.empty((len(t_local), 4, 4))
        q_ref = np.full((len(t_local), robot.nq), np.nan)
        for i, ti in enumerate(t_run):
            pose_d[i], qi = ref(ti)
            if qi is not None:
                q_ref[i] = qi
        force_n = part["contact_wrench"][:, :3] @ scene.normal
        mask = None if window is None else (t_local >= window[0]) & (t_local <= window[1])
        normal = scene.normal if axes == "tangential" else None
        label = getattr(law, "name", type(law).__name__)
        rows.append(metrics.phase_metrics(name, label, t_local, part["q"], part["qd"], part["tau"], part["ee_pose"],
                                          force_n, pose_d[:, :3, 3], pose_d[:, :3, :3], robot.effort_limits,
                                          part["saturations"], wall * duration / sum(p[2] for p in plan),
                                          normal=normal, kind=kind, force_window=mask))
        err = pose_d[:, :3, 3] - part["ee_pose"][:, :3, 3]
        if normal is not None:
            err = err - np.outer(err @ normal, normal)
        part.update(t=t_run, p_ref=pose_d[:, :3, 3], q_ref=q_ref, pos_error=np.linalg.norm(err, axis=1),
                    ori_error=metrics.rotation_angle(pose_d[:, :3, :3], part["ee_pose"][:, :3, :3]), force_n=force_n,
                    phase=np.full(len(t_local), k))
        offset += duration
    keys = [k for k in parts[0] if isinstance(parts[0][k], np.ndarray)]
    log = {k: np.concatenate([p[k] for p in parts]) for k in keys}
    log["phase_bounds"] = np.cumsum([0] + [len(p["t"]) for p in parts])
    log["phase_names"] = np.array([p[0] for p in plan])
    q10 = log["q"][::10]
    log["manipulability"] = np.repeat([robot.manipulability(q) for q in q10], 10)[: len(log["t"])]
    return log, rows, gains, wall


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (``armkit demo: error: ...``, exit code 2)."""

    def error(self, message):
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def _parser(prog):
    p = _Parser(prog=prog, description="Simulate, measure and plot a force-controlled task on an arm: joint-space "
                                       "motion, task-space descent, contact at 10 N, a slide along the table, "
                                       "retract. Exit code 0 when every phase is in spec, 1 when one is not, 2 "
                                       "for a bad argument or an impossible task.")
    p.add_argument("--robot", default="panda", help="embedded robot name or URDF path (default panda)")
    p.add_argument("--tip", default=None, help="the tool frame (default: chosen from the URDF and printed)")
    p.add_argument("--out", default="armkit-demo", help="output folder (default armkit-demo/)")
    p.add_argument("--controller", default="osc", help="task-space law: osc, jt-pd or ik-ct")
    p.add_argument("--dt", type=float, default=None,
                   help="simulation and control period in s (default 1e-3, smaller when the robot's joint damping "
                        "needs it: see armkit.demo.phases.choose_dt)")
    p.add_argument("--integrator", default="semi_implicit_euler",
                   help="semi_implicit_euler (default), euler, rk4 or rk45")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no table")
    p.add_argument("--json", action="store_true", help="print the table as JSON")
    p.add_argument("--view", action="store_true", help="play the run in the browser viewer afterwards")
    p.add_argument("--port", type=int, default=8080, help="the viewer's port (with --view)")
    return p


def main(argv=None, prog="armkit demo"):
    """The ``armkit demo`` command: returns 0 when every phase passes its spec, 1 when one fails, 2 for a bad
    argument or an impossible task (one line on standard error).

    argv: the arguments (default ``sys.argv[1:]``); prog: the name in messages.
    """
    parser = _parser(prog)
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:
        return int(e.code or 0)
    created = None
    try:
        wall0 = time.perf_counter()
        if args.controller not in phases.CONTROLLERS:
            raise DemoError(f"unknown controller '{args.controller}' (choose from {', '.join(phases.CONTROLLERS)})")
        if args.integrator not in phases.INTEGRATORS:
            raise DemoError(f"unknown integrator '{args.integrator}' (choose from {', '.join(phases.INTEGRATORS)})")
        if args.dt is not None and not (np.isfinite(args.dt) and 1e-5 <= args.dt <= 1e-2):
            raise DemoError(f"--dt {args.dt} s is outside [1e-5, 1e-2] s")
        existed = os.path.isdir(args.out)
        out = scn.check_out_dir(args.out)
        created = None if existed else out
        robot, tip_note = scn.load_robot(args.robot, args.tip)
        scene = scn.plan_scene(robot)
        dt, dt_note = (args.dt, None) if args.dt is not None else phases.choose_dt(robot, scene)
        if not args.quiet:
            print(tip_note, file=sys.stderr)
            if dt_note:
                print(dt_note, file=sys.stderr)
        log, rows, gains, sim_wall = run_demo(robot, scene, args.controller, dt, args.integrator,
                                              progress=not args.quiet)
        info = {"tool_frame": tip_note, "scene": scene.describe(), "gains": gains.summary(),
                "options": f"dt {dt} s, integrator {args.integrator}, controller {args.controller}"}
        if dt_note:
            info["dt"] = dt_note
        plot_wall, files = report.write_outputs(out, robot, scene, log, rows, info)
        total = time.perf_counter() - wall0
        timings = {"total": total, "simulation": sim_wall, "plots_and_files": plot_wall,
                   "setup": total - sim_wall - plot_wall}
        report.write_summary(out, robot, scene, rows, info, timings)
        report.write_html(out, robot, scene, rows, [p for p in files if p.endswith(".png")], info, timings)
    except DemoError as e:
        if created is not None and not os.listdir(created):
            os.rmdir(created)  # a refused task leaves no empty folder behind
        print(f"armkit demo: error: {e}", file=sys.stderr)
        return 2
    passed = all(r["pass"] for r in rows)
    if args.json:
        print(json.dumps({"robot": robot.name, "tip": robot.end_effector, "passed": passed, "phases": rows,
                          "timings_s": timings}, indent=2))
    elif not args.quiet:
        print(f"{scene.describe()}\n{gains.summary()}")
        print(metrics.format_table(rows))
        print(f"wall time {timings['total']:.2f} s: simulation {sim_wall:.2f} s, plots and files {plot_wall:.2f} s, "
              f"setup {timings['setup']:.2f} s")
        print(f"wrote {out}/: " + ", ".join(files))
        print("every phase in spec" if passed else "a phase is out of spec (exit code 1)")
    if args.view:
        from armkit import viewer

        run = type("Log", (), {"t": log["t"], "q": log["q"], "ee_pose": log["ee_pose"]})()
        urdf = args.robot if os.path.isfile(args.robot) else None  # its meshes (until robot.urdf_path says it)
        viewer.play(robot, run, urdf=urdf, planes=[(scene.contact, scene.normal)], port=args.port)
    return 0 if passed else 1


if __name__ == "__main__":
    sys.exit(main())
