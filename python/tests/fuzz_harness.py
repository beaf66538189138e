"""The fuzz harness of issue 20: hypothesis draws hostile inputs, a worker subprocess (fuzz_worker.py) runs
each one under a per-case timeout and a memory limit, and the outcome must be one of

- a result whose numbers are all finite (infinity only where an op documents it, e.g. the condition
  number at a singularity),
- an ``armkit.ArmkitError`` subclass, ``MemoryError`` or ``TypeError`` (any ordinary ``Exception`` for a
  mutated pickle, whose bytes may name any class),

never a hang (the timeout), a crash (the worker's exit: an abort, a segfault, an allocation failure), a
``PanicException`` or a silent NaN.

Profiles (``HYPOTHESIS_PROFILE``): ``ci`` (the default: a bounded number of examples per test, about 60-90 s
for every fuzz test together on a loaded 2-core machine) and ``long`` (ten times as many, for a local
run). The number of cases tried and the findings are printed at the end of the session (``-s``) and
written to ``$ARMKIT_FUZZ_REPORT`` when set.
"""

import atexit
import json
import os
import pickle
import selectors
import struct
import subprocess
import sys
import time

from hypothesis import HealthCheck, Phase, settings

# ci: reproducible (derandomised, no example database) and without shrinking, so that a failure reports at
# once; long: random, shrinks a failure to a minimal case
settings.register_profile(
    "ci",
    max_examples=25,
    deadline=None,
    suppress_health_check=list(HealthCheck),
    derandomize=True,
    database=None,
    phases=[Phase.explicit, Phase.generate],
)
settings.register_profile("long", max_examples=400, deadline=None, suppress_health_check=list(HealthCheck))
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

WORKER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "fuzz_worker.py")
#: Seconds a case may take (generous: the machine is shared; a hang shows as minutes, not seconds).
TIMEOUT = float(os.environ.get("ARMKIT_FUZZ_TIMEOUT", "30"))
#: The worker's address-space limit (RLIMIT_AS), bytes.
MEMORY = int(os.environ.get("ARMKIT_FUZZ_MEMORY_BYTES", str(6 << 30)))

ALLOWED = ("ArmkitError", "MemoryError", "TypeError")

STATS = {"cases": 0, "ok": 0, "raised": 0, "known": 0, "findings": [], "classes": {}}

#: Findings in other teams' areas, reported in issue 20 and tolerated until they are fixed: (class name, a
#: fragment of the message). Each entry is exact, so any other failure still fails the test.
KNOWN = [
    # 20.13 (binding): a frame index out of range is an IndexError (a ShapeError elsewhere)
    ("IndexError", "frame index"),
    # pyo3's conversion of a negative int into an unsigned parameter (control_every, record_every): a clear
    # Python error, though not an ArmkitError (sim)
    ("OverflowError", "can't convert negative int to unsigned"),
    # 20.7 (sim): run_batch / run with a duration of 1e300 s
    ("RuntimeError", "capacity overflow"),
]

#: Ops whose silent non-finite results from finite but huge inputs (|x| >= 1e150) are issue 20 item 9's
#: robot-level part (binding): the Robot's dynamics and kinematics at |q| >= 1e300 and the like.
KNOWN_NONFINITE_OPS = {"robot", "gravity", "frame"}


def _huge(x):
    """True when a finite number of magnitude >= 1e150 appears anywhere in `x` (nested data)."""
    if isinstance(x, dict):
        return any(_huge(v) for v in x.values())
    if isinstance(x, (list, tuple)):
        return any(_huge(v) for v in x)
    return isinstance(x, float) and x == x and 1e150 <= abs(x) < float("inf")


class Worker:
    """One fuzz_worker.py subprocess, restarted after a timeout or a crash."""

    def __init__(self):
        self.proc = None

    def start(self):
        env = dict(os.environ, ARMKIT_FUZZ_MEMORY_BYTES=str(MEMORY), RAYON_NUM_THREADS="2")
        self.proc = subprocess.Popen(
            [sys.executable, WORKER], stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, env=env
        )

    def stop(self):
        if self.proc is not None:
            self.proc.kill()
            self.proc.wait()
            self.proc = None

    def run(self, op, args, timeout=TIMEOUT):
        """``(kind, detail)`` of one case: the worker's reply, ``("timeout", s)`` or ``("crash", status)``."""
        if self.proc is None or self.proc.poll() is not None:
            self.start()
        msg = pickle.dumps((op, args))
        try:
            self.proc.stdin.write(struct.pack("<Q", len(msg)) + msg)
            self.proc.stdin.flush()
        except BrokenPipeError:
            return self._dead()
        reply = _read_with_timeout(self.proc, timeout)
        if reply is None:
            if self.proc.poll() is None:
                self.stop()
                return "timeout", timeout
            return self._dead()
        return pickle.loads(reply)

    def _dead(self):
        status = self.proc.wait()
        self.proc = None
        return "crash", status


def _read_with_timeout(proc, timeout):
    """One length-prefixed message from the worker, or None when it does not come within `timeout` s."""
    out = proc.stdout
    sel = selectors.DefaultSelector()
    sel.register(out, selectors.EVENT_READ)
    buf = b""
    need = 8
    header_done = False
    deadline = time.monotonic() + timeout
    try:
        while True:
            left = deadline - time.monotonic()
            if left <= 0 or not sel.select(left):
                return None
            chunk = os.read(out.fileno(), need - len(buf))
            if not chunk:
                return None
            buf += chunk
            if len(buf) == need:
                if header_done:
                    return buf
                (need,) = struct.unpack("<Q", buf)
                buf, header_done = b"", True
                if need == 0:
                    return b""
    finally:
        sel.close()


_WORKER = Worker()
atexit.register(_WORKER.stop)


def _report():
    line = (
        f"armkit fuzz: {STATS['cases']} cases, {STATS['ok']} returned finite results, {STATS['raised']} raised "
        f"an allowed error, {len(STATS['findings'])} findings"
    )
    sys.__stderr__.write(line + f" (and {STATS['known']} known ones, see fuzz_harness.KNOWN)\n")
    raised = sorted(STATS["classes"].items(), key=lambda kv: -kv[1])
    sys.__stderr__.write("  raised: " + ", ".join(f"{k} x{v}" for k, v in raised) + "\n")
    seen = set()
    for op, args, kind, detail in STATS["findings"]:
        key = (op, kind, str(detail)[:60])
        if key not in seen:  # hypothesis shrinks a finding through many similar cases: one line per kind
            seen.add(key)
            sys.__stderr__.write(f"  finding: {op} {kind} {detail!r:.300}\n    case: {args!r:.600}\n")
    path = os.environ.get("ARMKIT_FUZZ_REPORT")
    if path:
        with open(path, "a") as fh:
            json.dump(STATS, fh, default=repr)
            fh.write("\n")


atexit.register(_report)


def check(op, *args, pickle_case=False, known=()):
    """Runs one case in the worker and asserts its outcome (see the module docs).

    `known`: ``(exception class name, message fragment)`` pairs of findings in other teams' areas that are
    reported in the issue and tolerated here until fixed; each must name the exact class and message.
    """
    STATS["cases"] += 1
    kind, detail = _WORKER.run(op, list(args))
    if kind == "ok":
        STATS["ok"] += 1
        return
    if kind == "raised":
        name, module, mro, message = detail
        allowed = "PanicException" not in mro and (
            any(c in mro for c in ALLOWED) or (pickle_case and "Exception" in mro)
        )
        if allowed:
            STATS["raised"] += 1
            key = f"{op}: {name}"
            STATS["classes"][key] = STATS["classes"].get(key, 0) + 1
            return
        if any(name == k and frag in message for k, frag in list(known) + KNOWN):
            STATS["known"] += 1
            return
    if kind == "nonfinite" and op in KNOWN_NONFINITE_OPS and _huge(args):
        STATS["known"] += 1
        return
    STATS["findings"].append((op, args, kind, detail))
    raise AssertionError(f"{op}{tuple(args)!r}: {kind}: {detail!r}")
