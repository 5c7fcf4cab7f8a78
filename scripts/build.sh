#!/usr/bin/env bash
# Configures and builds breathcam. Usage: scripts/build.sh [--sanitize] [--no-bench]
# Release build in build/, or an ASan+UBSan build of the tests in build-asan/.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=build
flags=(-DCMAKE_BUILD_TYPE=Release -DBREATHCAM_BUILD_BENCH=ON)
for arg in "$@"; do
  case "$arg" in
    --sanitize) dir=build-asan; flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DBREATHCAM_SANITIZE=ON -DBREATHCAM_BUILD_BENCH=OFF) ;;
    --no-bench) flags+=(-DBREATHCAM_BUILD_BENCH=OFF) ;;
    *) echo "build.sh: unknown option $arg" >&2; exit 2 ;;
  esac
done
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
if [ ! -f "$dir/CMakeCache.txt" ]; then
  cmake -S . -B "$dir" "${generator[@]}" "${flags[@]}"
else
  cmake -S . -B "$dir" "${flags[@]}" >/dev/null
fi
cmake --build "$dir" --parallel "$(nproc)"
