"""Every example under examples/ runs to completion (each checks its own results with asserts)."""

import pathlib
import runpy

import pytest

EXAMPLES = sorted((pathlib.Path(__file__).resolve().parents[2] / "examples").glob("*.py"))


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_runs(path):
    runpy.run_path(str(path), run_name="__main__")


def test_readme_tour_is_the_example():
    root = pathlib.Path(__file__).resolve().parents[2]
    readme = (root / "README.md").read_text()
    tour = readme.split("```python\n")[1].split("```")[0]
    assert tour in (root / "examples" / "tour.py").read_text()
