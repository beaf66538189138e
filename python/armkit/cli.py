"""The ``armkit`` command.

    armkit info NAME_OR_URDF [--tip FRAME]
    armkit demo [--robot NAME|URDF] [--tip FRAME] [--out DIR] [--controller osc|jt-pd|ik-ct] [--dt S]
                [--integrator NAME] [--quiet] [--json] [--view]

`info` prints a robot's summary (coordinates with limits, frames, end effector), the end-effector pose at the
neutral configuration and the rank of its Jacobian there. NAME_OR_URDF is an embedded robot name
(``armkit.models.names()``) or a path to a URDF file. `demo` simulates, measures and plots a force-controlled
task (`armkit.demo`).
"""

import argparse
import os
import sys

import numpy as np

import armkit


def _load(spec, tip=None):
    if os.path.exists(spec) or spec.endswith(".urdf"):
        return armkit.Robot.from_urdf(spec, tip=tip)
    robot = armkit.models.load(spec)
    if tip is not None:
        robot.end_effector = tip
    return robot


def _limit(x):
    return "unbounded" if not np.isfinite(x) else f"{x:+.4f}"


def info(robot, out=None):
    """Writes the summary of `robot` to `out` (default: standard output)."""
    w = (out or sys.stdout).write
    w(f"robot {robot.name}: nq = {robot.nq}, {len(robot.frame_names)} frames\n")
    w("coordinates (lower, upper, velocity limit, effort limit):\n")
    width = max((len(n) for n in robot.joint_names), default=4)
    for k, name in enumerate(robot.joint_names):
        lo, hi = robot.lower[k], robot.upper[k]
        vel, eff = robot.velocity_limits[k], robot.effort_limits[k]
        vel_s = "-" if not np.isfinite(vel) else f"{vel:.3f}"
        eff_s = "-" if not np.isfinite(eff) else f"{eff:.3f}"
        w(f"  {k:2d} {name:<{width}}  [{_limit(lo)}, {_limit(hi)}]  v_max {vel_s}  effort {eff_s}\n")
    w("frames: " + ", ".join(robot.frame_names) + "\n")
    w(f"end effector: {robot.end_effector}\n")
    q0 = robot.neutral()
    pose = robot.fk(q0)
    w(f"end-effector pose at the neutral configuration q = {np.array2string(q0, precision=4)}:\n")
    for row in pose:
        w("  [" + "  ".join(f"{v:+.6f}" for v in row) + "]\n")
    rpy = armkit.spatial.matrix_to_rpy(pose[:3, :3])
    pos = np.array2string(pose[:3, 3], precision=6, suppress_small=True)
    w(f"  position {pos} m, rpy {np.array2string(rpy, precision=6, suppress_small=True)} rad\n")
    jac = robot.jacobian(q0)
    rank = np.linalg.matrix_rank(jac, tol=1e-9)
    sv = np.linalg.svd(jac, compute_uv=False)
    w(f"Jacobian (world reference) rank at neutral: {rank} of {min(6, robot.nq)}")
    w(f" (singular values {np.array2string(sv, precision=4)})\n")


def main(argv=None):
    """The ``armkit`` command: ``info`` or ``demo``; argv: the arguments (default ``sys.argv[1:]``). Returns the
    exit code (2 for a robot that does not load)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] == "demo":
        from armkit import demo

        return demo.main(argv[1:])
    parser = argparse.ArgumentParser(prog="armkit", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p_info = sub.add_parser("info", help="summarise a robot (embedded name or URDF path)")
    p_info.add_argument("robot", help="embedded robot name (%s) or URDF path" % ", ".join(armkit.models.names()))
    p_info.add_argument("--tip", default=None, help="end-effector frame (for a URDF: the chain's tip link)")
    sub.add_parser("demo", help="simulate, measure and plot a force-controlled task (armkit demo --help)")
    args = parser.parse_args(argv)
    try:
        if args.command == "info":
            info(_load(args.robot, args.tip))
    except (armkit.ArmkitError, OSError) as e:
        print(f"armkit: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
