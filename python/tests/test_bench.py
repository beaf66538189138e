"""The benchmark runs end to end in --quick mode (tiny sizes: timings never decide a test)."""

import io
import json

from conftest import require

require("pinocchio")

from armkit import bench  # noqa: E402


def rows(results, section, table=None):
    return [r for r in results if r["section"] == section and (table is None or r["table"] == table)]


def test_quick_run_prints_every_section():
    out = io.StringIO()
    results = bench.run(["kin", "dyn", "ik"], repeat=1, out=out, quick=True)
    text = out.getvalue()
    for word in ["== kin ==", "== dyn ==", "== ik ==", "fk + all frames", "inverse dynamics", "mass matrix",
                 "forward dynamics", "gravity torques", "rneaInParallel", "abaInParallel", "armkit robot.ik",
                 "pin CLIK (Python)", "ik_batch throughput", "load average"]:
        assert word in text, word

    kin = rows(results, "kin")
    # fk + all frames, fk of one frame, the Jacobian and the Jacobian with reference="world", per robot; every
    # per-call figure side by side with Pinocchio's (issue 15 item 3)
    assert len(kin) == 8 and all(r["armkit_us"] > 0 and r["pin_us"] > 0 for r in kin)
    assert {r["what"] for r in kin} == {"fk + all frames", "fk, one frame", "jacobian (world / LWA)",
                                        "jacobian, reference="}
    # batches: armkit on 1 thread against the loop, and on 2 threads (its scaling)
    assert all(r["armkit_batch_ms"] > 0 and r["armkit_batch_2t_ms"] > 0 for r in kin if r["pin_batch_ms"])
    assert "armkit 1 thr" in text and "scaling" in text

    per_call = rows(results, "dyn", "per call and batch")
    assert {(r["robot"], r["what"]) for r in per_call} == {
        (a, w) for a in ("panda", "ur5")
        for w in ("inverse dynamics", "mass matrix", "forward dynamics", "gravity torques")}
    assert all(r[k] > 0 for r in per_call for k in ("armkit_us", "pin_us", "armkit_batch_ms", "pin_batch_ms"))

    threads = rows(results, "dyn", "batch by thread count")
    assert {(r["robot"], r["pin_call"], r["threads"]) for r in threads} == {
        (a, c, k) for a in ("panda", "ur5") for c in ("pin.rneaInParallel", "pin.abaInParallel") for k in (1, 2)}

    ik = rows(results, "ik", "inverse kinematics, per solve from Python")
    solvers = {(r["robot"], r["solver"], r["seed"]) for r in ik}
    for a in ("panda", "ur5"):
        for s in ("mid-limit", "random"):
            assert (a, "armkit robot.ik", s) in solvers and (a, "pin CLIK (Python)", s) in solvers
    assert all(0 <= r["success_within_limits_pct"] <= r["success_pct"] <= 100 for r in ik)
    batch = rows(results, "ik", "ik_batch throughput")
    assert {(r["robot"], r["threads"] == 1) for r in batch} == {(a, t) for a in ("panda", "ur5") for t in (True, False)}


def test_cli_writes_json(tmp_path, capsys):
    path = tmp_path / "bench.json"
    assert bench.main(["kin", "--quick", "--json", str(path)]) == 0
    js = json.loads(path.read_text())
    assert js["quick"] is True and js["cores"] >= 1 and len(js["results"]) == 8
    assert "fk + all frames" in capsys.readouterr().out
