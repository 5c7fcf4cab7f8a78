#!/usr/bin/env bash
# The whole test suite on a fresh Debian 12 machine: installs what is missing,
# builds, runs every unit test with ctest.
# Usage: scripts/test.sh [--sanitize]   (--sanitize: the tests built with ASan + UBSan, all but
# those labelled long, which repeat what the short ones run)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
# The dashboard's browser test drives Debian's Chromium with playwright-core (npm).
if ! [ -d tests/dashboard/node_modules/playwright-core ] ||
  [ tests/dashboard/package-lock.json -nt tests/dashboard/node_modules/.package-lock.json ]; then
  (cd tests/dashboard && npm ci --no-audit --no-fund)
fi
# The FHIR export's test validates bundles with Ajv against HL7's FHIR R4 JSON schema (npm).
if ! [ -d tests/fhir/node_modules/ajv ] ||
  [ tests/fhir/package-lock.json -nt tests/fhir/node_modules/.package-lock.json ]; then
  (cd tests/fhir && npm ci --no-audit --no-fund)
fi
if [ "${1:-}" = "--sanitize" ]; then
  bash scripts/build.sh --sanitize
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  # Without the tests labelled long (tests/CMakeLists.txt): the release build runs them.
  ctest --test-dir build-asan --output-on-failure -j "$(nproc)" -LE long
else
  bash scripts/build.sh
  ctest --test-dir build --output-on-failure -j "$(nproc)"
fi
