"""Packaging: one version everywhere (the workspace Cargo.toml is the only place it is written), and the
installed extension is the stable-ABI (abi3) build with its stubs."""

import importlib.metadata
import os
import re

import armkit
import armkit._core
from conftest import skip_or_fail

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")


def test_one_version_everywhere():
    assert armkit.__version__ == armkit._core.__version__ == importlib.metadata.version("armkit")
    cargo = os.path.join(ROOT, "Cargo.toml")
    if not os.path.exists(cargo):
        skip_or_fail("not run from a source tree")
    text = open(cargo).read()
    ws = re.search(r"\[workspace\.package\][^\[]*?\nversion\s*=\s*\"([^\"]+)\"", text)
    assert ws and ws.group(1) == armkit.__version__


def test_the_extension_is_the_abi3_build():
    # maturin names the stable-ABI extension `_core.abi3.so` (`_core.pyd` on Windows)
    name = os.path.basename(armkit._core.__file__)
    assert name.startswith("_core.") and (".abi3." in name or name.endswith(".pyd")), name
