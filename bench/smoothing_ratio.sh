#!/usr/bin/env bash
# Issue 14, item 3: the cost of the default smoothing against the --no-smooth fit of the same
# T = 1000 demo (N = 50), as a ratio measured in one command:
#   bash bench/smoothing_ratio.sh [--rounds R] BUILD_DIR
# Each benchmark of bench/bench_fit.cpp (BM_fit_no_smooth, BM_fit_smooth_auto, BM_fit_smooth_fixed;
# the clean demo and the noisy one, 0.5 mm and 0.5 degree per axis) runs in a process of its own,
# the processes of one round one after the other, R rounds (default 5): within one process a
# benchmark's time depends on what the benchmarks before it left in the heap (glibc's trim and
# mapping thresholds move with the blocks freed), and the tools tune the allocator (tune_allocator)
# where a benchmark binary does not, so the thresholds are fixed here to the tools' (GLIBC_TUNABLES).
# Printed: each benchmark's smallest median over the rounds (the least disturbed by the other
# programs of a shared machine), and its ratio to BM_fit_no_smooth of the same demo.
set -euo pipefail
rounds=5
if [ "${1:-}" = "--rounds" ]; then rounds=$2; shift 2; fi
[ $# -eq 1 ] || { echo "usage: $0 [--rounds R] BUILD_DIR" >&2; exit 2; }
bench="$1/bench/cdmp_bench_fit"
[ -x "$bench" ] || { echo "$0: no $bench (build the bench targets)" >&2; exit 2; }
export GLIBC_TUNABLES=glibc.malloc.mmap_threshold=33554432:glibc.malloc.trim_threshold=268435456

names=()
for noisy in 0 1; do
  for kind in no_smooth smooth_auto smooth_fixed; do names+=("BM_fit_$kind/T:1000/noisy:$noisy"); done
done
declare -A best
for ((r = 0; r < rounds; ++r)); do
  for name in "${names[@]}"; do
    us=$("$bench" --benchmark_filter="^${name}\$" --benchmark_repetitions=3 \
      --benchmark_report_aggregates_only=true --benchmark_format=csv 2>/dev/null |
      awk -F, '$1 ~ /_median"?$/ {print $4}')
    [ -n "$us" ] || { echo "$0: $name gave no time" >&2; exit 1; }
    if [ -z "${best[$name]:-}" ] || awk -v a="$us" -v b="${best[$name]}" 'BEGIN {exit !(a < b)}'; then
      best[$name]=$us
    fi
  done
done
printf '%-40s %12s %8s\n' "benchmark (CPU time, us)" "best median" "ratio"
for name in "${names[@]}"; do
  baseline=$(sed -E 's/smooth_(auto|fixed)/no_smooth/' <<<"$name")
  base=${best[$baseline]}
  awk -v n="$name" -v t="${best[$name]}" -v b="$base" 'BEGIN {printf "%-40s %12.0f %7.2fx\n", n, t, t / b}'
done
