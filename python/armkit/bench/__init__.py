"""armkit and Pinocchio side by side, in one process:
``python -m armkit.bench [kin|dyn|ik|sim|control|all ...] [--repeat N] [--json PATH] [--quick]``.

One module per section (``armkit.bench.kin``, ``dyn``, ``ik``, ``sim``, ``control``; shared pieces in
``armkit.bench.common``). The peers here are timing peers only: the test suite's oracles live in
``python/tests/peers.py``.

Robots: example-robot-data's ``panda.urdf`` with the fingers locked (armkit ``tip="panda_hand_tcp"``,
Pinocchio ``buildReducedModel`` locking both finger joints) and ``ur5_robot.urdf``.

For each case it prints medians of:

- per call from Python: one call on one configuration (``timeit``, statements without a lambda so both
  libraries pay only their own call overhead), the median over repeats;
- a batch of 10,000 configurations: armkit's batched call on 1 thread against Pinocchio's fastest
  1-thread path (a Python loop over the configurations), then armkit's batch on 2 threads as its scaling
  (not a ratio to Pinocchio: the thread-count table of ``dyn`` compares both libraries on 1 and 2 threads);
- native per-call figures, when JSON files are present: armkit's (``$ARMKIT_NATIVE_JSON``, default
  ``bench-results/armkit-native*.json`` as written by
  ``cargo bench -p armkit --bench native -- ROBOT.urdf TIP bench-results/armkit-native-ROBOT.json``, or the medians of the core's criterion benches named ``ROBOT/ALGO``
  found under ``target/criterion/``, e.g. after
  ``cargo bench -p armkit --bench kinematics -- --warm-up-time 1 --measurement-time 2``) and
  Pinocchio's C++ figures (``$PINOCCHIO_NATIVE_JSON``, a glob, default ``bench-results/pinocchio-native*.json``,
  as written by ``OUT=bench-results/pinocchio-native-ROBOT.json bash shared/bench/pinocchio-native/run.sh``).

Both JSON files use the layout ``{"robots": {ROBOT: {"algos": {ALGO: {"median_us": x}}}}}``.

Sections: ``kin`` (FK, Jacobians; Pinocchio's FK is its one-call ``framesForwardKinematics``, which places
all of its frames, a frame per joint besides one per link: more work than armkit's link frames, said in the
printed note), ``dyn`` (inverse/forward dynamics, mass matrix, gravity; Pinocchio's ABA in its faster
``pin.Convention.WORLD``; then the batch of inverse and forward dynamics on 1 and 2 threads against
``pin.rneaInParallel``/``pin.abaInParallel``),
``ik`` (``robot.ik`` against Pinocchio's textbook CLIK loop and, when ``roboticstoolbox`` is importable,
the Robotics Toolbox's C++ ``ik_LM``: success rates and times per solve; ``ik_batch`` throughput),
``ident`` (``robot.regressor`` against ``pin.computeJointTorqueRegressor``, the regressor-to-RNEA time ratio
natively and from Python, ``identification.identify`` on 10 s of 1 kHz data of the Panda).

Sections are pluggable: ``SECTIONS[name]`` is a function ``(ctx) -> list[Case | Table]``; ``run`` times
the ``Case`` objects itself, a ``Table`` holds figures the section measured (``ctx["repeat"]`` and the sizes
in ``ctx``). ``--json PATH`` writes every printed figure (and the run's circumstances: versions, cores, load
average); ``--quick`` runs tiny sizes once, a smoke test whose figures are not measurements.
"""


from armkit.bench import common, control, deriv, dyn, ident, ik, kin, sim
from armkit.bench.common import *  # noqa: F401,F403
from armkit.bench.common import json, run, sys

#: name -> ``(ctx) -> list[Case | Table]``; ``run`` times the cases of the sections it is given.
SECTIONS = {"kin": kin.kin_cases, "dyn": dyn.dyn_cases, "ik": ik.ik_cases, "control": control.control_cases,
            "sim": sim.sim_cases, "deriv": deriv.deriv_cases, "ident": ident.ident_cases}


def _trajectory_cases(ctx):
    """Section ``trajectory`` (armkit.bench_trajgen): state_to_state vs Ruckig, retime vs TOPP-RA."""
    from armkit.bench_trajgen import trajectory_cases

    return trajectory_cases(ctx)


SECTIONS["trajectory"] = _trajectory_cases
common.SECTIONS = SECTIONS
CONTROL_Q0 = control.CONTROL_Q0

def main(argv=None):
    """``python -m armkit.bench [SECTION ...] [--repeat N] [--json PATH] [--quick]``: runs the sections and
    prints their tables. argv: the arguments (default ``sys.argv[1:]``)."""
    p = argparse.ArgumentParser(prog="python -m armkit.bench", description=__doc__.split("\n\n")[0])
    p.add_argument("section", nargs="*", default=["all"], choices=[*SECTIONS, "all"],
                   help="sections to run (default: all)")
    p.add_argument("--repeat", type=int, default=7, help="timed repeats per figure (median reported)")
    p.add_argument("--json", default=None, metavar="PATH", help="also write every figure to this JSON file")
    p.add_argument("--quick", action="store_true", help="tiny sizes, one repeat: a smoke test, not a measurement")
    args = p.parse_args(argv)
    sections = list(SECTIONS) if "all" in args.section else list(dict.fromkeys(args.section))
    meta = {}
    results = run(sections, repeat=1 if args.quick else args.repeat, quick=args.quick, meta=meta)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({**meta, "results": results}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
