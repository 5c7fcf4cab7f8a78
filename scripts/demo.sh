#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: installs what is missing, builds,
# simulates the paper's Table 1 protocol (board, calibration session and the
# 14 ventilator experiments), summarises what was written, calibrates the rig
# and turns experiment 1 into its volume-time curve (ROI found automatically).
# Usage: scripts/demo.sh [OUT_DIR] [extra `breathcam simulate` flags]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/paper-table1}
shift || true
bash scripts/install-deps.sh
bash scripts/build.sh
./build/src/app/breathcam simulate --preset paper-table1 --out "$out" --force "$@"
./build/src/app/breathcam inspect "$out"
./build/src/app/breathcam calibrate "$out/calib" --board "$out/board.json" -o "$out/rig.json"
./build/src/app/breathcam process "$out/exp01" --rig "$out/rig.json" -o "$out/exp01/processed"
