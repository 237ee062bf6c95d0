#!/usr/bin/env bash
# Compare the headline figures of two builds in one run: the DMP step, a fit and one query of the
# paper-size database, each build's benchmark programs run in turn, round after round, so that
# load on a shared machine hits both alike. Prints one Markdown table of medians (CPU time) and
# the ratio new / base; exits 1 when a ratio is above --limit (default 1.10, i.e. 10 % slower).
#
# Usage: scripts/bench-compare.sh BASE_BUILD NEW_BUILD [--rounds N] [--limit R]
#   BASE_BUILD, NEW_BUILD   build folders (Release) holding bench/cdmp_bench_{core,fit,generalize}
#   --rounds N              rounds of both builds (default 3); each round is 5 repetitions
set -euo pipefail
usage() { sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
[ $# -ge 2 ] || usage
base=$1 new=$2
shift 2
rounds=3 limit=1.10
while [ $# -gt 0 ]; do
  case $1 in
    --rounds) [ $# -ge 2 ] || usage; rounds=$2; shift ;;
    --limit) [ $# -ge 2 ] || usage; limit=$2; shift ;;
    *) usage ;;
  esac
  shift
done
for build in "$base" "$new"; do
  for program in core fit generalize; do
    [ -x "$build/bench/cdmp_bench_$program" ] ||
      { echo "bench-compare.sh: error: $build/bench/cdmp_bench_$program: no such program" >&2; exit 2; }
  done
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# program:filter of each figure (Google Benchmark regular expressions, anchored).
figures=(
  "core:^BM_step/euler/N:50$"
  "core:^BM_step/rk4/N:50$"
  "fit:^BM_fit/T:1000/N:50$"
  "fit:^BM_fit/T:100000/N:50$"
  "generalize:^BM_query_paper$"
  "generalize:^BM_prepare_paper$"
)
for ((round = 1; round <= rounds; ++round)); do
  for side in base new; do
    build=$base
    [ "$side" = new ] && build=$new
    for figure in "${figures[@]}"; do
      program=${figure%%:*} filter=${figure#*:}
      "$build/bench/cdmp_bench_$program" --benchmark_filter="$filter" --benchmark_repetitions=5 \
        --benchmark_report_aggregates_only=false --benchmark_format=json \
        >"$work/$side.$round.$program.$(echo "$filter" | tr -c 'A-Za-z0-9' _).json" 2>/dev/null
    done
  done
done

python3 - "$work" "$limit" <<'EOF'
import json, pathlib, statistics, sys
work, limit = pathlib.Path(sys.argv[1]), float(sys.argv[2])
times = {}  # (side, name) -> CPU times of every repetition, in ns
for path in work.glob("*.json"):
    side = path.name.split(".")[0]
    for b in json.loads(path.read_text())["benchmarks"]:
        if b.get("run_type") != "iteration":
            continue
        scale = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}[b["time_unit"]]
        times.setdefault((side, b["name"]), []).append(b["cpu_time"] * scale)
names = sorted({name for _, name in times})
def show(ns):
    return f"{ns:.1f} ns" if ns < 1e3 else f"{ns / 1e3:.1f} us" if ns < 1e6 else f"{ns / 1e6:.2f} ms"
print("| figure | base | new | new / base |")
print("|---|---|---|---|")
worst = 0.0
for name in names:
    b, n = statistics.median(times[("base", name)]), statistics.median(times[("new", name)])
    worst = max(worst, n / b)
    print(f"| `{name}` | {show(b)} | {show(n)} | {n / b:.3f} |")
print(f"\nmedians of {len(times[('base', names[0])])} repetitions each; worst ratio {worst:.3f}"
      f" (limit {limit})")
sys.exit(1 if worst > limit else 0)
EOF
