#!/usr/bin/env bash
# THE test command of armkit (README.md, .ci/run): installs the package with its test dependencies
# (maturin builds the Rust extension in release mode; pytest, hypothesis, Pinocchio as `pin`,
# example-robot-data, numpy come from the package index), then runs the Rust workspace's tests and the
# Python suite. Both suites always run; the script fails when either fails.
set -euo pipefail
cd "$(dirname "$0")/.."
export PIP_DISABLE_PIP_VERSION_CHECK=1

python3 -m pip install --quiet ".[test,demo,viewer]"  # demo/viewer: the plot, viewer and demo tests

status=0
# The test profile is optimised (opt-level 2, see Cargo.toml): the numerical suites run many states.
cargo test --workspace --no-fail-fast || status=1

# Run from outside the source tree so that `import armkit` finds the installed package.
(cd python/tests && python3 -m pytest -q -p no:cacheprovider .) || status=1

exit "$status"
