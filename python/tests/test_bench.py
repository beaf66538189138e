"""The benchmark script runs end to end (tiny sizes: timings never decide a test)."""

import io

import pytest

pytest.importorskip("pinocchio")

from armkit import bench  # noqa: E402


def test_bench_kin_runs(monkeypatch):
    monkeypatch.setattr(bench, "BATCH", 20)
    monkeypatch.setattr(bench, "per_call_us", lambda stmt, env, repeat: bench.timeit.timeit(stmt, globals=env,
                                                                                          number=10) / 10 * 1e6)
    out = io.StringIO()
    results = bench.run(["kin", "dyn", "ik"], repeat=1, out=out)
    text = out.getvalue()
    assert "panda" in text and "ur5" in text and "fk + all frames" in text
    kin = [r for r in results if r["section"] == "kin"]
    assert len(kin) >= 6 and all(r["armkit_us"] > 0 for r in kin)
    assert all(r["pin_batch_ms"] is None or r["pin_batch_ms"] > 0 for r in kin)
