"""The command line: `armkit info NAME` and `python -m armkit info NAME`."""

import subprocess
import sys

import pytest

import armkit
from armkit import cli


def test_info_embedded(capsys):
    assert cli.main(["info", "planar2r"]) == 0
    out = capsys.readouterr().out
    assert "robot planar2r: nq = 2" in out
    assert "end effector: tool" in out
    assert "+1.800000" in out  # the tip at 1.0 + 0.8 m along x
    assert "rank at neutral: 2 of 2" in out


def test_info_unknown_robot(capsys):
    assert cli.main(["info", "no_such_robot"]) == 2
    assert "unknown robot 'no_such_robot'" in capsys.readouterr().err


def test_python_m_armkit_info_panda():
    r = subprocess.run([sys.executable, "-m", "armkit", "info", "panda"], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0, r.stderr
    assert "nq = 7" in r.stdout and "rank at neutral: 6 of 6" in r.stdout
