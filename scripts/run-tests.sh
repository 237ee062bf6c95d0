#!/usr/bin/env bash
# Set everything up and run the whole test suite: the developer build (warnings as errors) and the
# AddressSanitizer/UBSan build, each with all unit, CLI and documentation tests.
# Usage: scripts/run-tests.sh            (CI calls exactly this through .ci/run)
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
