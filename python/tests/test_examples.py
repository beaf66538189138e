"""Every example under examples/ runs to completion (each checks its own results with asserts), in fast mode
(ARMKIT_FAST=1). The course examples (examples/NN_*.py) must also print the claim of the notes they
demonstrate and save their plot into the folder given as their argument, never into the repository."""

import importlib.util
import os
import pathlib
import runpy
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))
HAVE_MPL = importlib.util.find_spec("matplotlib") is not None


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_runs(path, tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("ARMKIT_FAST", "1")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    out_dir = tmp_path / "not" / "yet"  # an example creates the folder it is given (issue 14 item 5)
    monkeypatch.setattr(sys, "argv", [str(path), str(out_dir)])
    before = set(p for p in ROOT.rglob("*.png") if ".venv" not in p.parts and "target" not in p.parts)
    runpy.run_path(str(path), run_name="__main__")
    out = capsys.readouterr().out
    if path.name[:2].isdigit():
        assert "claim" in out, "a course example prints the claim it demonstrates"
        if HAVE_MPL:
            assert list(out_dir.glob("*.png")), "a course example saves its plot into the folder it is given"
    after = set(p for p in ROOT.rglob("*.png") if ".venv" not in p.parts and "target" not in p.parts)
    assert after == before, f"an example wrote into the repository: {sorted(after - before)}"


# The sections of /work/shared/course-notes.md, in their order, then identification (issue 17: the notes'
# "we need to identify g(q)" at the end of PD + gravity).
SECTIONS = ["direct_kinematics", "jacobian", "inverse_kinematics", "redundancy", "singularities", "statics",
            "newton_euler", "joint_space_model", "direct_dynamics", "pd_pid", "decentralized_vs_computed_torque",
            "task_space_control", "orientation_errors", "direct_force", "impedance", "admittance",
            "impedance_parameters", "identification"]


def test_examples_are_numbered_in_the_order_of_the_notes():
    numbered = [p.name for p in EXAMPLES if p.name[:2].isdigit()]
    for name in numbered:
        k = int(name[:2])
        if k > len(SECTIONS):  # beyond the notes (e.g. 20_trajectory_generation, issue 19)
            continue
        assert name == f"{k:02d}_{SECTIONS[k - 1]}.py", name


def test_every_section_of_the_notes_has_its_example():
    names = {p.name for p in EXAMPLES}
    missing = [f"{k:02d}_{s}.py" for k, s in enumerate(SECTIONS, 1) if f"{k:02d}_{s}.py" not in names]
    assert not missing, missing


def test_an_example_runs_as_a_script_with_its_default_output_folder(tmp_path):
    """Without an argument an example writes into a fresh temporary folder (it says where)."""
    path = ROOT / "examples" / "01_direct_kinematics.py"
    env = {**os.environ, "ARMKIT_FAST": "1", "MPLBACKEND": "Agg", "TMPDIR": str(tmp_path)}
    env.pop("ARMKIT_EXAMPLES_OUT", None)
    res = subprocess.run([sys.executable, str(path)], capture_output=True, text=True, env=env, cwd=tmp_path,
                         timeout=120)
    assert res.returncode == 0, res.stderr
    if HAVE_MPL:
        assert list(tmp_path.glob("armkit-ex-*/01_direct_kinematics.png"))


def test_readme_tour_is_the_example():
    readme = (ROOT / "README.md").read_text()
    tour = readme.split("```python\n")[1].split("```")[0]
    assert tour in (ROOT / "examples" / "tour.py").read_text()
