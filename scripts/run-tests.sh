#!/usr/bin/env bash
# Set everything up and run the whole test suite: the developer build (warnings as errors) and the
# AddressSanitizer/UBSan build, each with all unit, CLI and documentation tests.
# Usage: scripts/run-tests.sh            (CI calls exactly this through .ci/run)
#        CDMP_LONG=1 scripts/run-tests.sh   long mode: cli.hostile with a 1 GB line, then each
#                                           reader's fuzz target for CDMP_FUZZ_SECONDS (60) s
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
top=$(dirname "$here")
cd "$top"
jobs=$(nproc 2>/dev/null || echo 2)
for preset in dev asan; do
  echo "== $preset: build" >&2
  bash "$here/setup.sh" "$preset"
  echo "== $preset: test" >&2
  ctest --preset "$preset" -j "$jobs"
done
if [ "${CDMP_LONG:-0}" = 1 ]; then
  echo "== long: fuzzing" >&2
  bash "$here/fuzz.sh" "${CDMP_FUZZ_SECONDS:-60}"
fi
