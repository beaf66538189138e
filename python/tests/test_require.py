"""conftest.require and skip_or_fail: a missing test dependency is a skip on a developer's machine and a
failure when CI is set (so that CI cannot pass a comparison that never ran)."""

import pytest

from conftest import in_ci, require, skip_or_fail


@pytest.mark.parametrize("value, ci", [("1", True), ("true", True), ("yes", True), ("", False), ("0", False),
                                       ("false", False)])
def test_in_ci_reads_the_variable(monkeypatch, value, ci):
    monkeypatch.setenv("CI", value)
    assert in_ci() is ci


def test_missing_module_fails_under_ci_and_skips_otherwise(monkeypatch):
    monkeypatch.setenv("CI", "1")
    with pytest.raises(pytest.fail.Exception, match="no_such_module_for_armkit_tests"):
        require("no_such_module_for_armkit_tests")
    with pytest.raises(pytest.fail.Exception, match="missing data"):
        skip_or_fail("missing data")
    monkeypatch.delenv("CI")
    with pytest.raises(pytest.skip.Exception):
        require("no_such_module_for_armkit_tests")
    with pytest.raises(pytest.skip.Exception):
        skip_or_fail("missing data")
    assert require("numpy").__name__ == "numpy"


def test_every_test_dependency_of_ci_imports():
    # .ci/run sets CI and pyproject's `test` extra installs these: under CI each must import
    for name in ("pinocchio", "hypothesis", "mujoco", "scipy", "numpy"):
        require(name)
