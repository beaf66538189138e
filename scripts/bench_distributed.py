"""Throughput of armkit.distributed.map_batch against chunk size, and its overhead over the local batch.

Usage: python scripts/bench_distributed.py [--cpus 2] [--repeats 3]
Starts a local Ray instance with --cpus CPUs (or connects to RAY_ADDRESS), times the local batched call
and map_batch at several chunk sizes for RNEA (200,000 states) and IK (2,000 targets) on the Panda, and
prints medians. A benchmark, never a test.
"""

import argparse
import os
import statistics
import time

import numpy as np
import ray

import armkit
from armkit.distributed import map_batch


def median_time(f, repeats):
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cpus", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    address = os.environ.get("RAY_ADDRESS")
    if address:
        ray.init(address=address, log_to_driver=False)
    else:
        ray.init(num_cpus=args.cpus, include_dashboard=False, log_to_driver=False)
    robot = armkit.models.load("panda")
    q = robot.random_configurations(200_000, seed=0)
    qd = np.random.default_rng(1).normal(size=q.shape)
    targets = robot.fk(robot.random_configurations(2_000, seed=2))
    cases = [
        ("inverse_dynamics", (q, qd, qd), {}, [2_000, 10_000, 50_000, 100_000]),
        ("ik_batch", (targets,), {"max_time": 0.005}, [50, 250, 1_000]),
    ]
    for method, arrays, kw, sizes in cases:
        n = len(arrays[0])
        local = median_time(lambda: getattr(robot, method)(*arrays, **kw), args.repeats)
        print(f"{method}: n = {n}, local batch {local * 1e3:.1f} ms ({n / local:,.0f} items/s)")
        map_batch(robot, method, *arrays, chunk_size=sizes[-1], progress=False, **kw)  # warm the workers
        for size in sizes:
            t = median_time(
                lambda: map_batch(robot, method, *arrays, chunk_size=size, progress=False, **kw), args.repeats
            )
            print(
                f"  chunk {size:>7}: {t * 1e3:8.1f} ms  {n / t:>12,.0f} items/s  "
                f"{t / local:5.2f}x the local call"
            )
    ray.shutdown()


if __name__ == "__main__":
    main()
