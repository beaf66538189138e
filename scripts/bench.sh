#!/usr/bin/env bash
# The side-by-side comparison behind README.md's tables (run it on a quiet machine; nothing here is a test):
#   1. armkit natively (crates/armkit/benches/native.rs, the protocol of bench_pin.cpp) on
#      example-robot-data's panda.urdf (fingers locked: tip panda_hand_tcp) and ur5_robot.urdf;
#   2. Pinocchio natively (-O3 -march=native) with ../shared/bench/pinocchio-native/run.sh, when present;
#   3. python -m armkit.bench all: per call from Python, batches of 10,000, IK, with the native columns
#      read from bench-results/*.json.
# Needs: pip install .[bench] cmeel-eigen (Pinocchio's headers for step 2).
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p bench-results
robots=$(python3 -c '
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
uptime
cargo bench -q -p armkit --bench native -- "$panda" panda_hand_tcp "$PWD/bench-results/armkit-native-panda.json"
cargo bench -q -p armkit --bench native -- "$ur5" tool0 "$PWD/bench-results/armkit-native-ur5.json"
pinbench=../shared/bench/pinocchio-native/run.sh
if [ -f "$pinbench" ]; then
  export WORK=${WORK:-$PWD/bench-results/pinocchio-build}
  mkdir -p "$WORK"
  OUT=bench-results/pinocchio-native-panda.json bash "$pinbench" "$panda" panda_hand_tcp panda_finger_joint1 panda_finger_joint2
  OUT=bench-results/pinocchio-native-ur5.json bash "$pinbench" "$ur5" tool0
fi
uptime
python3 -m armkit.bench all --json bench-results/bench.json
uptime
