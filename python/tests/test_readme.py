"""The README's code runs: every ```python block after the tour (simulation, trajectories, joint-space,
task-space and interaction control), executed in order in one namespace as a reader would paste them."""

import pathlib
import re

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_readme_sections_run(monkeypatch):
    monkeypatch.setenv("MPLBACKEND", "Agg")
    readme = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", readme, flags=re.S)[1:]
    assert len(blocks) >= 4, "the README has a code block per capability after the tour"
    ns = {}
    exec(compile("\n".join(blocks), "README.md", "exec"), ns)
    # what the blocks claim in their comments, checked on the objects they built
    assert ns["log"].q.shape[1] == 7
    assert abs(ns["log"].contact_wrench[-1][2] - 10.0) < 0.01 * 10.0, "the impedance block holds 10 N"
    assert np.all(np.isfinite(ns["batch"].q)) and ns["batch"].q.shape[0] == 16
