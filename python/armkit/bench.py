"""armkit and Pinocchio side by side, in one process: ``python -m armkit.bench [kin|dyn|ik|all]``.

Robots: example-robot-data's ``panda.urdf`` with the fingers locked (armkit ``tip="panda_hand_tcp"``,
Pinocchio ``buildReducedModel`` locking both finger joints) and ``ur5_robot.urdf``.

For each case it prints medians of:

- per call from Python: one call on one configuration (``timeit``, statements without a lambda so both
  libraries pay only their own call overhead), the median over repeats;
- a batch of 10,000 configurations: armkit's batched call against the fastest Pinocchio path (a Python
  loop over the configurations);
- native per-call figures, when JSON files are present: armkit's (``$ARMKIT_NATIVE_JSON``, default
  ``bench-results/armkit-native.json``, or the medians of the core's criterion benches named ``ROBOT/ALGO``
  found under ``target/criterion/``, e.g. after
  ``cargo bench -p armkit --bench kinematics -- --warm-up-time 1 --measurement-time 2``) and
  Pinocchio's C++ figures (``$PINOCCHIO_NATIVE_JSON``, a glob, default ``bench-results/pinocchio-native*.json``,
  as written by ``OUT=bench-results/pinocchio-native-ROBOT.json bash shared/bench/pinocchio-native/run.sh``).

Both JSON files use the layout ``{"robots": {ROBOT: {"algos": {ALGO: {"median_us": x}}}}}``.

Sections are pluggable: ``SECTIONS[name]`` is a function ``(ctx) -> list[Case]``. The ``dyn`` and ``ik``
sections are filled in by their owners (see ``dyn_cases`` and ``ik_cases``).
"""

import argparse
import glob
import json
import os
import statistics
import sys
import timeit
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional

import numpy as np

import armkit

BATCH = 10_000


@dataclass
class Arm:
    """One robot loaded in both libraries, with shared random inputs."""

    name: str
    robot: "armkit.Robot"
    pin_model: object
    pin_data: object
    frame: str
    pin_frame_id: int
    q: np.ndarray  # (BATCH, nq) random configurations within limits
    qd: np.ndarray  # (BATCH, nq) in [-1, 1]
    qdd: np.ndarray  # (BATCH, nq) in [-1, 1]


@dataclass
class Case:
    """One timed operation.

    ``armkit_stmt``/``pin_stmt`` are timeit statements run on one configuration with the names in ``env``
    (``q``, ``qd``, ``qdd`` are bound to the first configuration); ``armkit_batch``/``pin_batch`` take the
    whole ``(BATCH, nq)`` arrays. ``native`` names the algorithm in the native JSON files:
    ``(armkit key or tuple of candidate keys, pinocchio key)``; armkit's criterion benches name them
    ``ROBOT/ALGO`` (e.g. ``panda/fk_frames``).
    """

    arm: str
    what: str
    armkit_stmt: str
    pin_stmt: Optional[str]
    env: Dict[str, object]
    armkit_batch: Optional[Callable] = None
    pin_batch: Optional[Callable] = None
    native: tuple = (None, None)
    notes: List[str] = field(default_factory=list)


def erd_robots_dir():
    import sysconfig

    for base in [sysconfig.get_paths()["purelib"], *sys.path]:
        d = os.path.join(base, "cmeel.prefix", "share", "example-robot-data", "robots")
        if os.path.isdir(d):
            return d
    raise SystemExit("example-robot-data is not installed: pip install example-robot-data")


def load_arms(seed=0):
    import pinocchio as pin

    root = erd_robots_dir()
    specs = [
        ("panda", "panda_description/urdf/panda.urdf", "panda_hand_tcp", ["panda_finger_joint1", "panda_finger_joint2"]),
        ("ur5", "ur_description/urdf/ur5_robot.urdf", None, []),
    ]
    arms = []
    rng = np.random.default_rng(seed)
    for name, rel, tip, lock in specs:
        path = os.path.join(root, rel)
        robot = armkit.Robot.from_urdf(path, tip=tip)
        model = pin.buildModelFromUrdf(path)
        if lock:
            model = pin.buildReducedModel(model, [model.getJointId(j) for j in lock], pin.neutral(model))
        assert list(model.names)[1:] == robot.joint_names, (list(model.names), robot.joint_names)
        frame = robot.end_effector
        fid = model.getFrameId(frame, pin.FrameType.BODY)
        q = robot.random_configurations(BATCH, seed=seed)
        qd = rng.uniform(-1, 1, size=q.shape)
        qdd = rng.uniform(-1, 1, size=q.shape)
        arms.append(Arm(name, robot, model, model.createData(), frame, fid, q, qd, qdd))
    return arms


def kin_cases(ctx):
    import pinocchio as pin

    cases = []
    for arm in ctx["arms"]:
        m, d, r, fid = arm.pin_model, arm.pin_data, arm.robot, arm.pin_frame_id
        lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        env = dict(r=r, pin=pin, m=m, d=d, fid=fid, lwa=lwa, q=arm.q[0], qd=arm.qd[0], qdd=arm.qdd[0],
                   fk=pin.forwardKinematics, upd=pin.updateFramePlacements, jac=pin.computeFrameJacobian)

        def pin_fk_loop(Q, m=m, d=d):
            fk, upd = pin.forwardKinematics, pin.updateFramePlacements
            for q in Q:
                fk(m, d, q)
                upd(m, d)

        def pin_jac_loop(Q, m=m, d=d, fid=fid):
            jac = pin.computeFrameJacobian
            for q in Q:
                jac(m, d, q, fid, lwa)

        cases.append(Case(arm.name, "fk + all frames", "r.fk_all(q)", "fk(m, d, q); upd(m, d)", env,
                          armkit_batch=r.fk_all, pin_batch=pin_fk_loop,
                          native=(("fk_all", "fk_frames"), "fk+updateFramePlacements")))
        cases.append(Case(arm.name, "fk, one frame", "r.fk(q)", None, env, armkit_batch=r.fk,
                          native=(("fk", "fk_frame"), None)))
        cases.append(Case(arm.name, "jacobian (world / LWA)", "r.jacobian(q)", "jac(m, d, q, fid, lwa)", env,
                          armkit_batch=r.jacobian, pin_batch=pin_jac_loop,
                          native=(("jacobian", "frame_jacobian"), "computeFrameJacobian")))
    return cases


def dyn_cases(ctx):
    """Dynamics cases (inverse_dynamics vs pin.rnea, mass_matrix vs pin.crba, forward_dynamics vs pin.aba,
    gravity vs pin.computeGeneralizedGravity): filled in with the dynamics bindings."""
    return []


def ik_cases(ctx):
    """Inverse-kinematics cases (armkit's solver vs Pinocchio's textbook CLIK loop): filled in with the IK
    bindings."""
    return []


SECTIONS = {"kin": kin_cases, "dyn": dyn_cases, "ik": ik_cases}


def per_call_us(stmt, env, repeat, target_s=0.05):
    """The median per-call time (us) of `stmt` over `repeat` timed blocks of ~target_s each."""
    timer = timeit.Timer(stmt, globals=env)
    number, _ = timer.autorange()
    number = max(1, int(number * target_s / 0.2))
    times = timer.repeat(repeat=repeat, number=number)
    return 1e6 * statistics.median(times) / number


def batch_ms(fn, x, repeat):
    times = []
    for _ in range(repeat):
        t0 = timeit.default_timer()
        fn(x)
        times.append(timeit.default_timer() - t0)
    return 1e3 * statistics.median(times)


def load_native():
    """({robot: {algo: us}} for armkit, the same for Pinocchio C++), from whatever JSON is present."""

    def read(pattern):
        """Merges every JSON file matching `pattern` (one robot per file is fine)."""
        out = {}
        for path in sorted(glob.glob(pattern)):
            try:
                with open(path) as f:
                    js = json.load(f)
            except (OSError, ValueError):
                continue
            robots = js.get("robots", {})
            # run.sh names its robot after the model file: a file NAME-ROBOT.json with one robot is ROBOT's
            stem = os.path.splitext(os.path.basename(path))[0]
            tag = stem.rsplit("-", 1)[1] if "-" in stem else None
            for rob, body in robots.items():
                algos = {a: v["median_us"] for a, v in body.get("algos", {}).items() if "median_us" in v}
                key = tag if tag and len(robots) == 1 else rob
                out.setdefault(key, {}).update(algos)
        return out

    ak = read(os.environ.get("ARMKIT_NATIVE_JSON", "bench-results/armkit-native.json"))
    if not ak:
        # criterion's own output: target/criterion/DIR/new/{benchmark,estimates}.json, full_id ROBOT/ALGO
        for bench_json in glob.glob(os.path.join("target", "criterion", "**", "new", "benchmark.json"),
                                    recursive=True):
            try:
                with open(bench_json) as f:
                    full_id = json.load(f)["full_id"]
                with open(os.path.join(os.path.dirname(bench_json), "estimates.json")) as f:
                    ns = json.load(f)["median"]["point_estimate"]
            except (OSError, ValueError, KeyError):
                continue
            robot, _, algo = full_id.partition("/")
            if algo:
                ak.setdefault(robot, {})[algo] = ns * 1e-3
    pn = read(os.environ.get("PINOCCHIO_NATIVE_JSON", "bench-results/pinocchio-native*.json"))
    return ak, pn


def fmt(x, unit):
    return "-" if x is None else f"{x:8.3f} {unit}"


def ratio(a, b):
    return "-" if a is None or b is None or a == 0 else f"{b / a:5.2f}x"


def run(sections, repeat=7, out=sys.stdout):
    ctx = {"arms": load_arms()}
    native_ak, native_pin = load_native()
    results = []
    w = out.write
    w(f"armkit {armkit.__version__} vs Pinocchio, one process, medians of {repeat} repeats; "
      "ratio = Pinocchio time / armkit time (> 1: armkit faster)\n")
    for name in sections:
        cases = SECTIONS[name](ctx)
        w(f"\n== {name} ==\n")
        if not cases:
            w("  (no cases yet)\n")
            continue
        w(f"  {'robot':6} {'operation':24} {'armkit/call':>12} {'pin/call':>12} {'ratio':>7} "
          f"{'armkit 10k':>12} {'pin loop 10k':>13} {'ratio':>7} {'native ak':>11} {'native pin':>11}\n")
        for c in cases:
            arm = next(a for a in ctx["arms"] if a.name == c.arm)
            ak = per_call_us(c.armkit_stmt, c.env, repeat)
            pn = per_call_us(c.pin_stmt, c.env, repeat) if c.pin_stmt else None
            akb = batch_ms(c.armkit_batch, arm.q, repeat) if c.armkit_batch else None
            pnb = batch_ms(c.pin_batch, arm.q, max(3, repeat // 2)) if c.pin_batch else None
            keys = (c.native[0],) if isinstance(c.native[0], str) else (c.native[0] or ())
            nak = next((native_ak[c.arm][k] for k in keys if k in native_ak.get(c.arm, {})), None)
            npn = native_pin.get(c.arm, {}).get(c.native[1]) if c.native[1] else None
            w(f"  {c.arm:6} {c.what:24} {fmt(ak, 'us'):>12} {fmt(pn, 'us'):>12} {ratio(ak, pn):>7} "
              f"{fmt(akb, 'ms'):>12} {fmt(pnb, 'ms'):>13} {ratio(akb, pnb):>7} {fmt(nak, 'us'):>11} "
              f"{fmt(npn, 'us'):>11}\n")
            results.append(dict(section=name, robot=c.arm, what=c.what, armkit_us=ak, pin_us=pn,
                                armkit_batch_ms=akb, pin_batch_ms=pnb, native_armkit_us=nak, native_pin_us=npn))
    if not native_ak:
        w("\nnative armkit figures: none found (write bench-results/armkit-native.json or run the core's "
          "criterion benches from the repository root)\n")
    if not native_pin:
        w("native Pinocchio figures: none found (OUT=bench-results/pinocchio-native-ROBOT.json bash "
          "shared/bench/pinocchio-native/run.sh URDF FRAME [LOCKED JOINTS])\n")
    return results


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m armkit.bench", description=__doc__.split("\n\n")[0])
    p.add_argument("section", nargs="?", default="all", choices=[*SECTIONS, "all"])
    p.add_argument("--repeat", type=int, default=7, help="timed repeats per figure (median reported)")
    p.add_argument("--json", default=None, help="also write the figures to this JSON file")
    args = p.parse_args(argv)
    sections = list(SECTIONS) if args.section == "all" else [args.section]
    results = run(sections, repeat=args.repeat)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"batch": BATCH, "results": results}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
