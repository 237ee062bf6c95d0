#!/usr/bin/env bash
# Peak memory of the tools on a large batch, by input mode (issue 18, item 1):
#   bash bench/memory.sh [BUILD_DIR [BASELINE_BUILD_DIR]]     (default build/dev under the source tree)
# Makes 1000 demos x 1000 samples with make-synthetic (HDF5 and the same demos as CSV) and
# measures the peak resident set size (/usr/bin/time -v, "Maximum resident set size") of
#   cdmp-fit on the CSV by path, the CSV through a pipe (cat | cdmp-fit -), the HDF5 by path, the
#   HDF5 on stdin (< file) and the HDF5 through a pipe (cat | cdmp-fit -), the DMPs written to a
#   file (-o);
#   lwr-generalize with one query (its peak is the database's preparation) on the HDF5 by path,
#   through a pipe and the CSV by path, with --basis auto (the default), and on the HDF5 by path
#   with -N 50, each against the prepared database's own size: the heap a PreparedDatabase of the
#   same file adds with the same options (bench/prepared_bytes.cpp, mallinfo2 after minus before);
#   with BASELINE_BUILD_DIR, its lwr-generalize on the same files in the same run (e.g. a build
#   of main: before and after a change);
# with two baselines in the same run: /usr/bin/time -v true, and cdmp-fit on one demo.
# Prints Markdown tables and the targets (cdmp-fit <= 64 MB in every mode; lwr-generalize
# <= 1.5x the prepared database). Exit status 0 when all ran (a missed target is printed, not an
# error), 1 when a command failed, 2 usage.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$(dirname "$here")/build/dev}
baseline=${2:-}
[ $# -le 2 ] || { sed -n '2,3p' "$0" >&2; exit 2; }
[ -x "$build/cdmp-fit" ] || { echo "memory.sh: error: no cdmp-fit in $build" >&2; exit 2; }
build=$(cd "$build" && pwd)
if [ -n "$baseline" ]; then
  [ -x "$baseline/lwr-generalize" ] || { echo "memory.sh: error: no lwr-generalize in $baseline" >&2; exit 2; }
  baseline=$(cd "$baseline" && pwd)
fi
timer=/usr/bin/time
[ -x "$timer" ] || { echo "memory.sh: error: $timer is missing (Debian package 'time')" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"

"$build/make-synthetic" slerp --count 1000 --rate 499.5 -o batch.h5
"$build/make-synthetic" slerp --count 1000 --rate 499.5 -o batch.csv
"$build/make-synthetic" slerp --count 1 --rate 499.5 -o one.h5

rows=()
# row NAME COMMAND: runs COMMAND (a shell line in which $T stands for the timer, placed before
# the measured program) and records that program's peak RSS and wall time.
row() {
  local name=$1 command=$2
  T="$timer -v -o $work/report.txt" B=$build bash -c "$command" > /dev/null
  local kb wall
  kb=$(sed -n 's/.*Maximum resident set size (kbytes): //p' report.txt)
  wall=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' report.txt)
  rows+=("$name|$kb|$wall")
  eval "kb_$3=$kb"
}

row "baseline: true" '$T true' true
row "baseline: cdmp-fit, one demo (HDF5 by path)" '$T $B/cdmp-fit one.h5 -o one.json' one
row "cdmp-fit, CSV by path" '$T $B/cdmp-fit batch.csv -o fit.json' csv_path
row "cdmp-fit, CSV through a pipe" 'cat batch.csv | $T $B/cdmp-fit - -o fit.json' csv_pipe
row "cdmp-fit, HDF5 by path" '$T $B/cdmp-fit batch.h5 -o fit.json' h5_path
row "cdmp-fit, HDF5 on stdin (< file)" '$T $B/cdmp-fit - -o fit.json < batch.h5' h5_stdin
row "cdmp-fit, HDF5 through a pipe" 'cat batch.h5 | $T $B/cdmp-fit - -o fit.json' h5_pipe
prepared=$("$build/bench/cdmp_prepared_bytes" batch.h5)
prepared_n50=$("$build/bench/cdmp_prepared_bytes" batch.h5 50)

# The lwr-generalize rows of one build (B), each with its prepared database's bytes.
grows=()
generalize_rows() {
  local label=$1 B=$2
  grow "$label" "HDF5 by path" '$T $B/lwr-generalize batch.h5 --query 45 -q -o gen.json' "$prepared"
  grow "$label" "HDF5 through a pipe" 'cat batch.h5 | $T $B/lwr-generalize - --query 45 -q -o gen.json' "$prepared"
  grow "$label" "CSV by path" '$T $B/lwr-generalize batch.csv --query 45 -q -o gen.json' "$prepared"
  grow "$label" "HDF5 by path, -N 50" '$T $B/lwr-generalize batch.h5 -N 50 --query 45 -q -o gen.json' "$prepared_n50"
}
grow() {
  local label=$1 name=$2 command=$3 bytes=$4
  T="$timer -v -o $work/report.txt" B=$B bash -c "$command" > /dev/null
  local kb wall
  kb=$(sed -n 's/.*Maximum resident set size (kbytes): //p' report.txt)
  wall=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' report.txt)
  grows+=("$label|$name|$kb|$bytes|$wall")
}
generalize_rows "this build" "$build"
[ -z "$baseline" ] || generalize_rows "baseline build" "$baseline"

mb() { awk -v k="$1" 'BEGIN { printf "%.1f", k / 1024 }'; }
echo "files: batch.h5 $(( $(stat -c %s batch.h5) / 1000000 )) MB, batch.csv $(( $(stat -c %s batch.csv) / 1000000 )) MB (1000 demos x 1000 samples); build $build"
echo
echo "| run | peak RSS (MiB) | x baseline cdmp-fit one demo | wall |"
echo "|---|---|---|---|"
for r in "${rows[@]}"; do
  IFS='|' read -r name kb wall <<< "$r"
  echo "| $name | $(mb "$kb") | $(awk -v k="$kb" -v b="$kb_one" 'BEGIN { printf "%.2f", k / b }') | $wall |"
done
echo
echo "| lwr-generalize --query 45 | build | peak RSS (MiB) | prepared database (MiB) | peak / prepared | wall |"
echo "|---|---|---|---|---|---|"
for r in "${grows[@]}"; do
  IFS='|' read -r label name kb bytes wall <<< "$r"
  echo "| $name | $label | $(mb "$kb") | $(awk -v p="$bytes" 'BEGIN { printf "%.1f", p / 1048576 }') | $(awk -v k="$kb" -v p="$bytes" 'BEGIN { printf "%.2f", k * 1024 / p }') | $wall |"
done
echo
echo "builds: this $build${baseline:+; baseline $baseline}"
for r in "${grows[@]}"; do
  IFS='|' read -r label name kb bytes wall <<< "$r"
  [ "$label" = "this build" ] || continue
  awk -v g="$kb" -v p="$bytes" -v n="$name" 'BEGIN {
    r = g * 1024 / p
    printf "lwr-generalize %s: peak / prepared database %.2f (target <= 1.5): %s\n", n, r, r <= 1.5 ? "met" : "MISSED" }'
done
for mode in csv_path csv_pipe h5_path h5_stdin h5_pipe; do
  eval "kb=\$kb_$mode"
  awk -v k="$kb" -v m="$mode" 'BEGIN {
    printf "cdmp-fit %s: %.1f MiB (target <= 64 MB): %s\n", m, k / 1024, k * 1024 <= 64e6 ? "met" : "MISSED" }'
done
