"""Shared pieces of the benchmark: the robots in both libraries, the case and table records, the timers
and the printer (``run``)."""

import os

# Pinocchio's *InParallel calls run on OpenMP, whose idle workers spin for a while after each call and keep
# the other core busy for whatever is timed next (armkit's batches or Pinocchio's own). Passive waiting,
# set before Pinocchio is first imported, lets both libraries use both cores (README's tables use it).
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import argparse
import contextlib
import glob
import json
import statistics
import sys
import timeit
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional

import numpy as np

import armkit

BATCH = 10_000
IK_TARGETS = 200
QUICK_BATCH = 40


@dataclass
class Arm:
    """One robot loaded in both libraries, with shared random inputs: its ``name``, the armkit ``robot``, the
    Pinocchio ``pin_model`` and ``pin_data``, the tool ``frame`` and its ``pin_frame_id``, and the random
    states ``q``, ``qd``, ``qdd`` (``(BATCH, nq)`` each)."""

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
    ``ROBOT/ALGO`` (e.g. ``panda/fk_frames``). ``arm`` names the `Arm`, ``what`` the operation; ``notes`` are
    printed under the table.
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


@dataclass
class Table:
    """Figures a section measured itself, printed under the section's cases: ``rows`` are dicts,
    ``columns`` are ``(key, header, width, kind)`` with kind ``s`` (text), ``d`` (integer), ``us``/``ms``
    (times), ``pct`` (percent), ``x`` (a ratio in the row) or ``ratio`` (key is ``(armkit key, pin key)``:
    pin / armkit, > 1 means armkit is faster). ``title`` heads the table and ``note`` says how it was
    measured."""

    title: str
    note: str
    columns: list
    rows: List[dict]


def erd_robots_dir():
    """example-robot-data's robots/ folder (under cmeel.prefix in a site-packages directory); exits with a
    message when it is not installed."""
    import sysconfig

    for base in [sysconfig.get_paths()["purelib"], *sys.path]:
        d = os.path.join(base, "cmeel.prefix", "share", "example-robot-data", "robots")
        if os.path.isdir(d):
            return d
    raise SystemExit("example-robot-data is not installed: pip install example-robot-data")


def load_arms(seed=0, n=None):
    """Both robots in both libraries, with `n` (default ``BATCH``) shared random states drawn with the
    generator of `seed`."""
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
        q = robot.random_configurations(n or BATCH, seed=seed)
        qd = rng.uniform(-1, 1, size=q.shape)
        qdd = rng.uniform(-1, 1, size=q.shape)
        arms.append(Arm(name, robot, model, model.createData(), frame, fid, q, qd, qdd))
    return arms


@contextlib.contextmanager
def armkit_threads(n):
    """armkit's batches on `n` threads inside the block (0: the default pool), then the default again."""
    armkit.set_num_threads(n)
    try:
        yield
    finally:
        armkit.set_num_threads(0)


def per_call_us(stmt, env, repeat, target_s=0.05, number=None):
    """The median per-call time (us) of `stmt` (a timeit statement over the names in `env`) over `repeat`
    timed blocks of ~`target_s` seconds each (of `number` calls each when given)."""
    timer = timeit.Timer(stmt, globals=env)
    if number is None:
        number, _ = timer.autorange()
        number = max(1, int(number * target_s / 0.2))
    times = timer.repeat(repeat=repeat, number=number)
    return 1e6 * statistics.median(times) / number


def batch_ms(fn, x, repeat):
    """The median wall time (ms) of `fn(x)` over `repeat` calls."""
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

    ak = read(os.environ.get("ARMKIT_NATIVE_JSON", "bench-results/armkit-native*.json"))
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
    """`x` with three decimals and its `unit`, or "-" for None."""
    return "-" if x is None else f"{x:8.3f} {unit}"


def ratio(a, b):
    """``b / a`` as "1.23x" (the peer's time `b` over armkit's `a`: > 1 means armkit is faster), or "-"."""
    return "-" if a is None or b is None or a == 0 else f"{b / a:5.2f}x"


def cell(row, key, width, kind):
    """The text of `row[key]` in a column of `width` characters formatted by `kind` (see `Table`)."""
    if kind == "ratio":
        return f"{ratio(row.get(key[0]), row.get(key[1])):>{width}}"
    x = row.get(key)
    if x is None:
        return f"{'-':>{width}}"
    if kind == "s":
        return f"{x:{width}}"
    if kind == "d":
        return f"{int(round(x)):>{width}d}"
    if kind == "pct":
        return f"{x:{width - 2}.1f} %"
    if kind == "x":
        return f"{x:{width - 1}.2f}x"
    return f"{fmt(x, kind):>{width}}"


def write_table(w, t):
    """Writes the `Table` `t` with the writer `w` (a ``write`` method): its title, note, header and rows."""
    w(f"\n  -- {t.title} --\n  ({t.note})\n")
    w("  " + " ".join(f"{h:{wd}}" if k == "s" else f"{h:>{wd}}" for _, h, wd, k in t.columns) + "\n")
    for row in t.rows:
        w("  " + " ".join(cell(row, key, wd, k) for key, h, wd, k in t.columns) + "\n")


def run(sections, repeat=7, out=None, quick=False, meta=None):
    """Runs `sections`, prints the tables to `out` and returns every figure as a list of dicts; each figure is
    the median of `repeat` timed blocks. `quick`: tiny sizes (a smoke test: the figures are not measurements).
    `meta`, a dict, receives the run's circumstances (versions, cores, load average, sizes)."""
    import pinocchio as pin

    n = QUICK_BATCH if quick else BATCH
    ctx = {"arms": load_arms(n=n), "repeat": repeat, "quick": quick, "ik_targets": 4 if quick else IK_TARGETS,
           "ik_batch": QUICK_BATCH if quick else BATCH}
    number = 20 if quick else None
    native_ak, native_pin = load_native()
    results = []
    w = (out or sys.stdout).write
    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    w(f"armkit {armkit.__version__} vs Pinocchio {pin.__version__}, one process, {os.cpu_count()} cores, "
      f"batch columns: armkit on 1 thread against Pinocchio's 1-thread loop (ratio), then armkit on 2 threads "
      f"(scaling = 1-thread time / 2-thread time), load average "
      f"{' '.join(f'{x:.2f}' for x in load) if load else '?'}{' (QUICK: not measurements)' if quick else ''}\n"
      f"medians of {repeat} repeats; ratio = Pinocchio time / armkit time (> 1: armkit faster)\n")
    for name in sections:
        items = SECTIONS[name](ctx)
        cases = [c for c in items if isinstance(c, Case)]
        tables = [t for t in items if isinstance(t, Table)]
        w(f"\n== {name} ==\n")
        if not items:
            w("  (no cases yet)\n")
            continue
        if cases:
            w(f"  {'robot':6} {'operation':24} {'armkit/call':>12} {'pin/call':>12} {'ratio':>7} "
              f"{'armkit 1 thr':>13} {'pin loop':>14} {'ratio':>7} {'armkit 2 thr':>13} {'scaling':>7} "
              f"{'native ak':>11} {'native pin':>11}\n")
        notes = []
        for c in cases:
            arm = next(a for a in ctx["arms"] if a.name == c.arm)
            ak = per_call_us(c.armkit_stmt, c.env, repeat, number=number)
            pn = per_call_us(c.pin_stmt, c.env, repeat, number=number) if c.pin_stmt else None
            # equal work and equal threads: armkit's batch on 1 thread against Pinocchio's (1-thread) loop;
            # the 2-thread figure is armkit's scaling, not a comparison
            akb = ak2 = None
            if c.armkit_batch:
                with armkit_threads(1):
                    akb = batch_ms(c.armkit_batch, arm.q, repeat)
                with armkit_threads(2):
                    c.armkit_batch(arm.q)  # warm-up: the pool's threads start
                    ak2 = batch_ms(c.armkit_batch, arm.q, repeat)
            pnb = batch_ms(c.pin_batch, arm.q, max(3, repeat // 2) if not quick else 1) if c.pin_batch else None
            keys = (c.native[0],) if isinstance(c.native[0], str) else (c.native[0] or ())
            # benches/native.rs writes Pinocchio's algorithm names (the same protocol as bench_pin.cpp)
            keys = tuple(keys) + ((c.native[1],) if c.native[1] else ())
            nak = next((native_ak[c.arm][k] for k in keys if k in native_ak.get(c.arm, {})), None)
            npn = native_pin.get(c.arm, {}).get(c.native[1]) if c.native[1] else None
            w(f"  {c.arm:6} {c.what:24} {fmt(ak, 'us'):>12} {fmt(pn, 'us'):>12} {ratio(ak, pn):>7} "
              f"{fmt(akb, 'ms'):>13} {fmt(pnb, 'ms'):>14} {ratio(akb, pnb):>7} {fmt(ak2, 'ms'):>13} "
              f"{ratio(ak2, akb):>7} {fmt(nak, 'us'):>11} {fmt(npn, 'us'):>11}\n")
            notes += [x for x in c.notes if x not in notes]
            results.append(dict(section=name, table="per call and batch", robot=c.arm, what=c.what, armkit_us=ak,
                                pin_us=pn, batch=n, armkit_batch_ms=akb, pin_batch_ms=pnb, armkit_batch_2t_ms=ak2,
                                native_armkit_us=nak, native_pin_us=npn, notes=c.notes))
        for x in notes:
            w(f"  note: {x}\n")
        for t in tables:
            write_table(w, t)
            results += [dict(section=name, table=t.title, **row) for row in t.rows]
    if not native_ak:
        w("\nnative armkit figures: none found (write bench-results/armkit-native.json or run the core's "
          "criterion benches from the repository root)\n")
    if not native_pin:
        w("native Pinocchio figures: none found (OUT=bench-results/pinocchio-native-ROBOT.json bash "
          "shared/bench/pinocchio-native/run.sh URDF FRAME [LOCKED JOINTS])\n")
    end_load = os.getloadavg() if hasattr(os, "getloadavg") else None
    if end_load:
        w(f"load average at the end: {' '.join(f'{x:.2f}' for x in end_load)}\n")
    if meta is not None:
        meta.update(armkit=armkit.__version__, pinocchio=pin.__version__, cores=os.cpu_count(), repeat=repeat,
                    batch=n, quick=quick, load_average_start=load, load_average_end=end_load)
    return results
