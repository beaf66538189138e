"""The type stubs of armkit._core match the compiled module (mypy.stubtest) and type-check the examples;
a deliberately wrong call is caught, so the stubs are really the ones mypy uses. Skipped without mypy (a failure when CI is set)."""

import os
import subprocess
import sys
import textwrap

import pytest

from conftest import require

require("mypy")  # in the test extra

import armkit  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
EXAMPLES = os.path.join(HERE, "..", "..", "examples")


def _run(*args, cwd):
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True, cwd=cwd, timeout=300)


def test_the_package_ships_its_stubs():
    pkg = os.path.dirname(armkit.__file__)
    assert os.path.isfile(os.path.join(pkg, "_core.pyi"))
    assert os.path.isfile(os.path.join(pkg, "py.typed"))


def test_stubtest_finds_no_difference(tmp_path):
    # PEP 800 disjoint bases are too new for the type checkers we target: not checked
    r = _run("mypy.stubtest", "--ignore-disjoint-bases", "armkit._core", "armkit.spatial", cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr


def test_examples_type_check_and_a_wrong_call_is_caught(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text(
        textwrap.dedent(
            """
            import armkit
            robot = armkit.models.load("panda")
            n: int = robot.nq
            name: str = robot.end_effector
            robot.fk(robot.neutral(), frame=1.5)       # a float is not a frame
            s: str = robot.ik(robot.fk(robot.neutral())).success   # a bool, not a str
            """
        )
    )
    r = _run("mypy", "--no-incremental", "--ignore-missing-imports", str(bad), cwd=tmp_path)
    assert r.returncode == 1, r.stdout + r.stderr
    assert "bad.py:6" in r.stdout and "bad.py:7" in r.stdout, r.stdout
    assert "bad.py:4" not in r.stdout and "bad.py:5" not in r.stdout, r.stdout
    examples = sorted(os.path.join(EXAMPLES, f) for f in os.listdir(EXAMPLES) if f.endswith(".py"))
    r = _run("mypy", "--no-incremental", "--ignore-missing-imports", *examples, cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
