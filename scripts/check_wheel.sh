#!/usr/bin/env bash
# Builds the abi3 wheel (CPython >= 3.9), installs it in a clean virtualenv (no system packages) with
# the test dependencies, and runs the Python suite against it. Not part of scripts/test.sh (it builds
# a wheel and installs Pinocchio: minutes); run it before a release.
set -euo pipefail
cd "$(dirname "$0")/.."
out="$(mktemp -d)"
maturin build --release -o "$out/wheels"
python3 -m venv "$out/venv"
"$out/venv/bin/pip" install --quiet "$out"/wheels/armkit-*-cp39-abi3-*.whl
"$out/venv/bin/pip" install --quiet pytest hypothesis pin example-robot-data mypy
(cd python/tests && "$out/venv/bin/python" -m pytest -q -p no:cacheprovider .)
echo "abi3 wheel OK: $(ls "$out"/wheels)"
