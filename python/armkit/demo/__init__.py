"""``armkit demo``: a URDF to a simulated, measured, plotted, force-controlled task in one command.

    armkit demo [--robot NAME|URDF] [--tip FRAME] [--out DIR] [--controller osc|jt-pd|ik-ct]
                [--dt S] [--integrator NAME] [--quiet] [--json] [--view] [--port N]

On the embedded Panda by default, or on any 6-7 joint arm URDF, in one simulated run: computed torque takes
the arm along a synchronised quintic to a pose above a table, operational-space control brings the tool down
a straight line, impedance control makes contact and holds 10 N, hybrid force/motion slides the tool 15 cm
along the table at 10 N, and the tool retracts. Each phase has a spec (motion: position error <= 2 mm and
orientation error <= 20 mrad; contact: 10 N within 1 %; no torque saturation); the table marks each phase
PASS or FAIL and the command exits 1 when one fails. It writes ``--out`` (default ``armkit-demo/``): PNG
plots, ``report.html``, ``log.npz`` and ``summary.json``. Bad arguments and impossible tasks give one line
on standard error and exit code 2 (`DemoError`).

The package: `armkit.demo.scene` (the tool frame, the table, the task's poses), `armkit.demo.phases` (gains,
laws, simulator, run), `armkit.demo.metrics` (the table, the specs), `armkit.demo.report` (plots, HTML,
JSON), `armkit.demo.cli` (the command).
"""

from armkit.demo.cli import main, run_demo
from armkit.demo.metrics import SPEC, format_table, phase_metrics, rotation_angle, verdict
from armkit.demo.phases import PHASES, build_phases, design_gains, make_simulation
from armkit.demo.report import write_outputs
from armkit.demo.scene import (
    APPROACH_HEIGHT,
    FORCE_N,
    PRE_HEIGHT,
    SLIDE_M,
    DemoError,
    Scene,
    check_out_dir,
    choose_tip,
    load_robot,
    plan_scene,
)

__all__ = ["DemoError", "Scene", "choose_tip", "load_robot", "plan_scene", "check_out_dir", "design_gains",
           "build_phases", "make_simulation", "run_demo", "phase_metrics", "verdict", "format_table",
           "rotation_angle", "write_outputs", "main", "PHASES", "SPEC", "FORCE_N", "SLIDE_M", "PRE_HEIGHT",
           "APPROACH_HEIGHT"]
