#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: installs what is missing, builds,
# and runs `breathcam demo`: the paper's Table 1 protocol simulated in memory,
# calibrated, processed with both methods and compared with the paper's Table 2.
# Usage: scripts/demo.sh [breathcam demo flags, e.g. --full or -o DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
./build/src/app/breathcam demo "$@"
