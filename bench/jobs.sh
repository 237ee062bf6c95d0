#!/usr/bin/env bash
# Threads against processes on this machine's cores (issue 18, item 3):
#   bash bench/jobs.sh [BUILD_DIR] [ROUNDS]     (default build/dev under the source tree, 5)
# Makes 1000 demos x 1000 samples in HDF5 with make-synthetic, and the same 1000 query angles as
# two files of 500 demos each, and times (wall, the median of ROUNDS interleaved rounds):
#   cdmp-fit --jobs 1 on the whole batch (the baseline), cdmp-fit --jobs 2 on the whole batch,
#   and two cdmp-fit --jobs 1 processes at once, one on each half (both done).
# Prints a Markdown table with each time as a ratio to --jobs 1. lwr-generalize has no --jobs.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$(dirname "$here")/build/dev}
rounds=${2:-5}
[ -x "$build/cdmp-fit" ] || { echo "jobs.sh: error: no cdmp-fit in $build" >&2; exit 2; }
build=$(cd "$build" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"

fit=$build/cdmp-fit
"$build/make-synthetic" slerp --count 1000 --rate 499.5 -o batch.h5
# The whole batch's angles are 90 k / 999, k = 0..999: the halves are k < 500 and k >= 500.
"$build/make-synthetic" slerp --count 500 --rate 499.5 --angle-max "$(awk 'BEGIN { printf "%.17g", 90 * 499 / 999 }')" \
  --name-prefix a_ -o half1.h5
"$build/make-synthetic" slerp --count 500 --rate 499.5 --angle-min "$(awk 'BEGIN { printf "%.17g", 90 * 500 / 999 }')" \
  --name-prefix b_ -o half2.h5
jobs_option=1
"$fit" --help | grep -q -- '--jobs' || jobs_option=0

now() { date +%s.%N; }
# seconds NAME: runs the case NAME once and prints its wall time.
seconds() {
  local start end
  start=$(now)
  case $1 in
    jobs1) "$fit" batch.h5 --jobs 1 -o j1.json ;;
    jobs2) "$fit" batch.h5 --jobs 2 -o j2.json ;;
    one) "$fit" batch.h5 -o j1.json ;;
    two) "$fit" half1.h5 -o h1.json & "$fit" half2.h5 -o h2.json; wait $! ;;
  esac
  end=$(now)
  awk -v s="$start" -v e="$end" 'BEGIN { printf "%.3f", e - s }'
}
cases=(two)
if [ "$jobs_option" -eq 1 ]; then cases=(jobs1 jobs2 two); else cases=(one two); fi
declare -A times
for ((r = 0; r < rounds; ++r)); do
  for c in "${cases[@]}"; do times[$c]+="$(seconds "$c") "; done
done
median() { tr ' ' '\n' <<< "$1" | grep . | sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
base=$(median "${times[${cases[0]}]}")
echo "1000 demos x 1000 samples, HDF5 $(( $(stat -c %s batch.h5) / 1000000 )) MB; $rounds rounds, median wall; $(nproc) cores; build $build"
echo
echo "| run | wall (s) | / ${cases[0]} | all rounds |"
echo "|---|---|---|---|"
for c in "${cases[@]}"; do
  m=$(median "${times[$c]}")
  case $c in
    jobs1) what="cdmp-fit --jobs 1, whole batch" ;;
    jobs2) what="cdmp-fit --jobs 2, whole batch" ;;
    one) what="cdmp-fit, whole batch" ;;
    two) what="two cdmp-fit at once, one per half" ;;
  esac
  echo "| $what | $m | $(awk -v m="$m" -v b="$base" 'BEGIN { printf "%.3f", m / b }') | ${times[$c]}|"
done
