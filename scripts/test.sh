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
# The workspace includes fuzz/: its stable driver runs the sim, control and URDF fuzz targets over the
# checked-in seeds and then seeded random inputs for ARMKIT_FUZZ_SECONDS each (in parallel: ~20 s).
ARMKIT_FUZZ_SECONDS="${ARMKIT_FUZZ_SECONDS:-20}" cargo test --workspace --no-fail-fast || status=1

# Run from outside the source tree so that `import armkit` finds the installed package. The fuzz harness
# (test_fuzz_*.py) runs its bounded CI profile (HYPOTHESIS_PROFILE=long for a longer local run).
report="$(mktemp)"
(cd python/tests && HYPOTHESIS_PROFILE="${HYPOTHESIS_PROFILE:-ci}" \
    python3 -m pytest -q -rs -p no:cacheprovider --junitxml="$report" .) || status=1

# Under CI nothing may skip: a skipped test there is a missing dependency or a guard that hides a test.
case "$(echo "${CI:-}" | tr '[:upper:]' '[:lower:]')" in "" | 0 | false | no) ci="" ;; *) ci=1 ;; esac
if [ -n "$ci" ]; then
    skipped="$(python3 -c 'import sys, xml.etree.ElementTree as E; r = E.parse(sys.argv[1]).getroot(); print(sum(int(s.get("skipped", 0)) for s in r.iter("testsuite")))' "$report" 2>/dev/null || echo unknown)"
    if [ "$skipped" != "0" ]; then
        echo "CI is set and pytest skipped $skipped test(s) (listed above, -rs): every test must run in CI" >&2
        status=1
    fi
fi
rm -f "$report"

exit "$status"
