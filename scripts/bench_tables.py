"""README's "Measured speed" tables from the runs of scripts/bench.sh: medians over the runs.

    python3 scripts/bench_tables.py bench-results      # reads bench-results/run-*/

Each run directory holds armkit-native-ROBOT.json (benches/native.rs), pinocchio-native-ROBOT.json
(shared/bench/pinocchio-native/run.sh) and bench.json (python -m armkit.bench all --json). Every figure is
the median over the runs of that figure; every ratio is the median over the runs of the ratio measured in
that run (Pinocchio / armkit: above 1, armkit is faster), so a run disturbed by the shared machine moves
one sample, not the table. The tables are generated, never typed: a cell cannot be copied from a neighbour.
"""

import glob
import json
import os
import statistics
import sys

ROBOTS = [("panda", "Panda"), ("ur5", "UR5")]
# (column, armkit native key, Pinocchio native key)
NATIVE = [
    ("FK + link frames", "fk+updateFramePlacements", "fk+updateFramePlacements"),
    ("frame Jacobian", "computeFrameJacobian", "computeFrameJacobian"),
    ("RNEA", "rnea", "rnea"),
    ("CRBA", "crba", "crba"),
    ("ABA", "aba", "aba"),
    ("gravity", "computeGeneralizedGravity", "computeGeneralizedGravity"),
]
PIN_EXTRA = ["fk+updateFramePlacements(all frames)", "aba(LOCAL)", "aba(WORLD)"]
PY_CALLS = {
    ("kin", "fk + all frames"): "`fk_all` vs `framesForwardKinematics`",
    ("kin", "jacobian (world / LWA)"): "`jacobian` vs `computeFrameJacobian` (LOCAL_WORLD_ALIGNED)",
    ("dyn", "inverse dynamics"): "`inverse_dynamics` vs `rnea`",
    ("dyn", "mass matrix"): "`mass_matrix` vs `crba`",
    ("dyn", "forward dynamics"): "`forward_dynamics` vs `aba` (WORLD)",
    ("dyn", "gravity torques"): "`gravity_torques` vs `computeGeneralizedGravity`",
}


def med(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def native_algos(js, stat="median_us"):
    """{algo: us} of one native JSON file; `stat` "median_us" (the protocol's figure) or "min_us" (the
    fastest block of 20,000 calls: the least disturbed by other processes on a loaded machine)."""
    if not js:
        return {}
    (body,) = js["robots"].values()
    return {k: v[stat] for k, v in body["algos"].items()}


def f3(x):
    return "-" if x is None else f"{x:.3f}"


def fx(x):
    return "-" if x is None else f"{x:.2f}x"


def main(root):
    runs = sorted(glob.glob(os.path.join(root, "run-*")))
    if not runs:
        raise SystemExit(f"no {root}/run-*/ directories: run scripts/bench.sh first")
    print(f"{len(runs)} runs: {', '.join(os.path.basename(r) for r in runs)}\n")
    # native
    print("| robot | library | " + " | ".join(c for c, _, _ in NATIVE) + " |")
    print("|---|---|" + "---|" * len(NATIVE))
    raw = []
    for robot, label in ROBOTS:
        ak = [native_algos(load(os.path.join(r, f"armkit-native-{robot}.json"))) for r in runs]
        pn = [native_algos(load(os.path.join(r, f"pinocchio-native-{robot}.json"))) for r in runs]
        a_row = [med([x.get(k) for x in ak]) for _, k, _ in NATIVE]
        p_row = [med([x.get(k) for x in pn]) for _, _, k in NATIVE]
        r_row = [med([p.get(pk) / a[ak_] if a.get(ak_) and p.get(pk) else None for a, p in zip(ak, pn)])
                 for _, ak_, pk in NATIVE]
        print(f"| {label} | armkit | " + " | ".join(f3(x) for x in a_row) + " |")
        print(f"| {label} | Pinocchio native | " + " | ".join(f3(x) for x in p_row) + " |")
        print(f"| {label} | ratio | " + " | ".join(fx(x) for x in r_row) + " |")
        for k in PIN_EXTRA:
            raw.append(f"{label} Pinocchio {k}: {f3(med([x.get(k) for x in pn]))} us")
        for (c, ak_, pk) in NATIVE:
            raw.append(f"{label} {c}: armkit runs {[f3(x.get(ak_)) for x in ak]}, "
                       f"Pinocchio runs {[f3(x.get(pk)) for x in pn]}")
    print()
    for line in raw:
        print("  " + line)
    print("\nfastest block of 20,000 calls (min_us), medians over runs; ratio per run, median:")
    print("| robot | library | " + " | ".join(c for c, _, _ in NATIVE) + " |")
    print("|---|---|" + "---|" * len(NATIVE))
    for robot, label in ROBOTS:
        ak = [native_algos(load(os.path.join(r, f"armkit-native-{robot}.json")), "min_us") for r in runs]
        pn = [native_algos(load(os.path.join(r, f"pinocchio-native-{robot}.json")), "min_us") for r in runs]
        print(f"| {label} | armkit | " + " | ".join(f3(med([x.get(k) for x in ak])) for _, k, _ in NATIVE) + " |")
        print(f"| {label} | Pinocchio native | " + " | ".join(f3(med([x.get(k) for x in pn])) for _, _, k in NATIVE)
              + " |")
        print(f"| {label} | ratio | " + " | ".join(
            fx(med([p.get(pk) / a[ak_] if a.get(ak_) and p.get(pk) else None for a, p in zip(ak, pn)]))
            for _, ak_, pk in NATIVE) + " |")
    # Python, per call and batches
    benches = [load(os.path.join(r, "bench.json")) for r in runs]
    benches = [b for b in benches if b]
    if not benches:
        return
    loads = [(b.get("load_average_start"), b.get("load_average_end")) for b in benches]
    print(f"\nPython runs: {len(benches)}; load averages (start, end): {loads}\n")

    def rows(b, table):
        return [r for r in b["results"] if r.get("table") == table]

    def pick(table, robot, what, key, section=None):
        out = []
        for b in benches:
            for r in rows(b, table):
                if r["robot"] == robot and r.get("what") == what and (section is None or r["section"] == section):
                    out.append(r.get(key))
        return out

    def ratio_runs(table, robot, what, a_key, p_key, section=None):
        a, p = pick(table, robot, what, a_key, section), pick(table, robot, what, p_key, section)
        return med([y / x if x and y else None for x, y in zip(a, p)])

    print("| robot | operation | armkit | `pin` | ratio |")
    print("|---|---|---|---|---|")
    for robot, label in ROBOTS:
        for (section, what), text in PY_CALLS.items():
            t = "per call and batch"
            a = med(pick(t, robot, what, "armkit_us", section))
            p = med(pick(t, robot, what, "pin_us", section))
            print(f"| {label} | {text} | {f3(a)} | {f3(p)} | {fx(ratio_runs(t, robot, what, 'armkit_us', 'pin_us', section))} |")
    print("\n| robot | operation | armkit, 1 thread | Pinocchio loop | ratio | armkit, 2 threads | scaling |")
    print("|---|---|---|---|---|---|---|")
    for robot, label in ROBOTS:
        for (section, what), text in PY_CALLS.items():
            t = "per call and batch"
            a1 = med(pick(t, robot, what, "armkit_batch_ms", section))
            pl = med(pick(t, robot, what, "pin_batch_ms", section))
            a2 = med(pick(t, robot, what, "armkit_batch_2t_ms", section))
            r = ratio_runs(t, robot, what, "armkit_batch_ms", "pin_batch_ms", section)
            s = ratio_runs(t, robot, what, "armkit_batch_2t_ms", "armkit_batch_ms", section)
            print(f"| {label} | {what} | {f3(a1)} | {f3(pl)} | {fx(r)} | {f3(a2)} | {fx(s)} |")
    print("\n| robot | operation | threads | armkit | Pinocchio | ratio |")
    print("|---|---|---|---|---|---|")
    for robot, label in ROBOTS:
        for what, call in (("inverse dynamics", "rneaInParallel"), ("forward dynamics", "abaInParallel")):
            for k in (1, 2):
                sel = [[r for r in rows(b, "batch by thread count") if r["robot"] == robot and r["what"] == what
                        and r["threads"] == k] for b in benches]
                a = [s[0]["armkit_batch_ms"] for s in sel if s]
                p = [s[0]["pin_batch_ms"] for s in sel if s]
                print(f"| {label} | `{what}` vs `{call}` | {k} | {f3(med(a))} | {f3(med(p))} | "
                      f"{fx(med([y / x for x, y in zip(a, p)]))} |")
    print("\nIK (per solve from Python):")
    for robot, label in ROBOTS:
        for solver in ("armkit robot.ik", "pin CLIK (Python)", "Robotics Toolbox ik_LM (C++)"):
            for seed in ("mid-limit", "random"):
                sel = [[r for r in rows(b, "inverse kinematics, per solve from Python") if r["robot"] == robot
                        and r["solver"] == solver and r["seed"] == seed] for b in benches]
                sel = [s[0] for s in sel if s]
                if sel:
                    print(f"  {label} {solver} {seed}: success {med([s['success_pct'] for s in sel]):.1f} %, "
                          f"within limits {med([s['success_within_limits_pct'] for s in sel]):.1f} %, "
                          f"mean {med([s['mean_us'] for s in sel]):.1f} us, median {med([s['median_us'] for s in sel]):.1f} us")
        sel = [[r for r in rows(b, "ik_batch throughput") if r["robot"] == robot] for b in benches]
        for th in sorted({r["threads"] for s in sel for r in s}):
            per = [r["per_target_us"] for s in sel for r in s if r["threads"] == th]
            print(f"  {label} ik_batch on {th} thread(s): {med(per):.1f} us per target")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "bench-results")
