#!/usr/bin/env bash
# THE test command of armkit: the Rust workspace's tests, then the Python suite against the installed
# package (install it first with `pip install .[test]`; .ci/run does both). Both suites always run; the
# script fails when either fails.
set -euo pipefail
cd "$(dirname "$0")/.."

status=0
# The test profile is optimised (opt-level 2, see Cargo.toml): the numerical suites run many states.
cargo test --workspace --no-fail-fast || status=1

python3 -m pytest python/tests -q || status=1

exit "$status"
