#!/usr/bin/env bash
# The side-by-side comparison behind README.md's "Measured speed" tables (nothing here is a test). Each
# benchmark runs RUNS times (default 3), the libraries alternating within each run, with the load average
# logged before each step; scripts/bench_tables.py then prints the medians as the README's tables.
#   1. armkit natively (crates/armkit/benches/native.rs, the protocol of bench_pin.cpp) on
#      example-robot-data's panda.urdf (fingers locked: tip panda_hand_tcp) and ur5_robot.urdf;
#   2. Pinocchio natively (-O3 -march=native) with ../shared/bench/pinocchio-native/run.sh, when present
#      (its FK row places the BODY frames only, one per link like armkit's; ABA is its faster convention);
#   3. python -m armkit.bench all: per call from Python, batches of 10,000 (armkit on 1 thread against
#      Pinocchio's 1-thread loop, then armkit's 2-thread scaling), IK.
# Needs: pip install .[bench] cmeel-eigen (Pinocchio's headers for step 2).
#   RUNS=3 PYTHON=.venv/bin/python bash scripts/bench.sh   # bench-results/run-K/, the log in bench-results/log.txt
#   python3 scripts/bench_tables.py bench-results
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${RUNS:-3}
py=${PYTHON:-python3}  # the Python with armkit installed (e.g. a venv's)
export PYTHON=$py      # run.sh runs its exporter with it too
mkdir -p bench-results
robots=$("$py" -c '
import os, sys
for p in sys.path:
    d = os.path.join(p, "cmeel.prefix", "share", "example-robot-data", "robots")
    if os.path.isdir(d):
        print(d)
        break
')
[ -n "$robots" ] || { echo "example-robot-data not found: pip install .[bench]" >&2; exit 1; }
panda=$robots/panda_description/urdf/panda.urdf
ur5=$robots/ur_description/urdf/ur5_robot.urdf
# shared/ sits beside the repository (PINBENCH overrides; a worktree one level deeper finds ../../shared)
pinbench=${PINBENCH:-../shared/bench/pinocchio-native/run.sh}
[ -f "$pinbench" ] || pinbench=../../shared/bench/pinocchio-native/run.sh
[ -f "$pinbench" ] || echo "no shared/bench/pinocchio-native/run.sh: native Pinocchio skipped (set PINBENCH)" >&2
log=bench-results/log.txt
export WORK=${WORK:-$PWD/bench-results/pinocchio-build}
mkdir -p "$WORK"
note() { echo "$(date -u +%H:%M:%S) $1 | $(uptime | sed 's/.*load average/load average/')" | tee -a "$log"; }
cargo bench -q -p armkit --bench native --no-run
for k in $(seq "${FIRST_RUN:-1}" "$runs"); do  # FIRST_RUN=4 RUNS=5: two more runs beside 1-3
  out=$PWD/bench-results/run-$k
  mkdir -p "$out"
  for robot in panda ur5; do
    if [ "$robot" = panda ]; then urdf=$panda; tip=panda_hand_tcp; lock="panda_finger_joint1 panda_finger_joint2"
    else urdf=$ur5; tip=tool0; lock=""; fi
    note "run $k: armkit native $robot"
    cargo bench -q -p armkit --bench native -- "$urdf" "$tip" "$out/armkit-native-$robot.json"
    if [ -f "$pinbench" ]; then
      note "run $k: pinocchio native $robot"
      # shellcheck disable=SC2086
      OUT=$out/pinocchio-native-$robot.json bash "$pinbench" "$urdf" "$tip" $lock
    fi
  done
  note "run $k: python -m armkit.bench all"
  ARMKIT_NATIVE_JSON="$out/armkit-native*.json" PINOCCHIO_NATIVE_JSON="$out/pinocchio-native*.json" \
    "$py" -m armkit.bench all --json "$out/bench.json" | tee "$out/bench.txt"
done
note "done"
"$py" scripts/bench_tables.py bench-results
