#!/usr/bin/env bash
# Run the benchmarks (bench/) and the whole-process tool timings, and write one table as CSV and
# Markdown with the machine (nproc, CPU model), the git commit and the date.
#
# Usage: scripts/bench.sh [--quick] [--build DIR] [--out DIR] [--repetitions N] [--filter REGEX]
#   --build DIR        build folder with the tools and bench/ programs (default: $CDMP_BIN, else
#                      build/release under the source tree); configure it with
#                      -DCMAKE_BUILD_TYPE=Release for meaningful figures
#   --out DIR          where the results go (default: DIR/bench-results)
#   --repetitions N    repetitions of every benchmark; the table gives their median (default 5)
#   --filter REGEX     only benchmarks matching REGEX (Google Benchmark --benchmark_filter)
#   --quick            every benchmark for a minimal time and tiny tool inputs, only to prove that
#                      everything still runs (the figures mean nothing); exits 1 if any fails
# Outputs in --out: bench.csv, bench.md (the table), processes.csv (tool timings), raw/ (the
# Google Benchmark JSON of each program and the /usr/bin/time -v reports).
# Exit status: 0 all ran, 1 a benchmark or a tool failed, 2 usage error.
set -euo pipefail

usage() { sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
top=$(dirname "$here")
build=${CDMP_BIN:-$top/build/release}
out=""
quick=0
reps=5
filter=""
while [ $# -gt 0 ]; do
  case $1 in
    --quick) quick=1 ;;
    --build) [ $# -ge 2 ] || usage; build=$2; shift ;;
    --out) [ $# -ge 2 ] || usage; out=$2; shift ;;
    --repetitions) [ $# -ge 2 ] || usage; reps=$2; shift ;;
    --filter) [ $# -ge 2 ] || usage; filter=$2; shift ;;
    -h|--help) usage ;;
    *) echo "bench.sh: error: unknown argument '$1'" >&2; usage ;;
  esac
  shift
done
case $reps in ''|*[!0-9]*|0) echo "bench.sh: error: --repetitions '$reps': expected a positive integer" >&2; exit 2 ;; esac
[ -d "$build" ] || { echo "bench.sh: error: build folder '$build' does not exist" >&2; exit 2; }
build=$(cd "$build" && pwd)
out=${out:-$build/bench-results}
mkdir -p "$out/raw"
out=$(cd "$out" && pwd)
command -v python3 >/dev/null || { echo "bench.sh: error: python3 is needed to write the table" >&2; exit 1; }
timer=/usr/bin/time
[ -x "$timer" ] || { echo "bench.sh: error: $timer is missing (Debian package 'time')" >&2; exit 1; }

programs=()
for p in "$build"/bench/cdmp_bench_*; do
  [ -x "$p" ] && programs+=("$p")
done
[ ${#programs[@]} -gt 0 ] || { echo "bench.sh: error: no benchmark programs in $build/bench (built with CDMP_BUILD_BENCH=ON?)" >&2; exit 1; }

failed=0
# ---- Google Benchmark programs --------------------------------------------------------------
for p in "${programs[@]}"; do
  name=$(basename "$p")
  args=(--benchmark_out="$out/raw/$name.json" --benchmark_out_format=json)
  if [ "$quick" -eq 1 ]; then
    args+=(--quick --benchmark_min_time=0 --benchmark_repetitions=1)
  else
    args+=(--benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true
           --benchmark_enable_random_interleaving=true)
  fi
  [ -n "$filter" ] && args+=(--benchmark_filter="$filter")
  echo "== $name" >&2
  if ! "$p" "${args[@]}" >"$out/raw/$name.txt" 2>&1; then
    echo "bench.sh: error: $name failed (exit status $?):" >&2
    tail -n 20 "$out/raw/$name.txt" >&2
    failed=1
  elif grep -q '"error_occurred": true' "$out/raw/$name.json"; then
    echo "bench.sh: error: $name: a benchmark reported an error:" >&2
    grep -B2 -A2 '"error_message"' "$out/raw/$name.json" >&2
    failed=1
  fi
done

# ---- whole processes with /usr/bin/time -v ----------------------------------------------------
work=$(mktemp -d "${TMPDIR:-/tmp}/cdmp-bench.XXXXXX")
trap 'rm -rf "$work"' EXIT
echo "step,command,wall_s,max_rss_MB,input_MB,exit_status" >"$out/processes.csv"

# timed STEP 'COMMAND': run COMMAND with bash under /usr/bin/time -v, in the scratch folder, and
# append wall time and peak resident memory (the largest single process of the command).
timed() {
  local step=$1 cmd=$2 input_mb=${3:-}
  local report="$out/raw/time-$step.txt" status=0
  (cd "$work" && PATH="$build:$PATH" "$timer" -v bash -c "set -o pipefail; $cmd") \
    >"$work/$step.out" 2>"$report" || status=$?
  local wall rss
  wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {n = split($2, a, ":"); s = 0;
         for (i = 1; i <= n; i++) s = s * 60 + a[i]; print s}' "$report")
  rss=$(awk -F': ' '/Maximum resident set size/ {printf "%.1f", $2 / 1024}' "$report")
  printf '%s,"%s",%s,%s,%s,%s\n' "$step" "$cmd" "${wall:-nan}" "${rss:-nan}" "$input_mb" \
    "$status" >>"$out/processes.csv"
  if [ "$status" -ne 0 ] && [ "${4:-}" != "may-fail" ]; then
    echo "bench.sh: error: '$cmd' exited $status:" >&2
    grep -v '^\s' "$report" | tail -n 5 >&2
    failed=1
  fi
}
size_mb() { python3 -c 'import os,sys; print(f"{os.path.getsize(sys.argv[1]) / 1e6:.2f}")' "$1"; }

if [ "$quick" -eq 1 ]; then
  duration=1; batch=20; grid=4
else
  duration=10; batch=1000; grid=100
fi
echo "== processes" >&2
# A 1 kHz trajectory (10 s; 1 s in quick mode) through cdmp-fit | cdmp-run | quat-diff.
timed make_trajectory "make-synthetic slerp --truth 45 --duration $duration --rate 1000 --translation 0.3,-0.1,0.2 -o traj.csv"
traj_mb=$(size_mb "$work/traj.csv" 2>/dev/null || echo nan)
timed baseline_cat3 "cat traj.csv | cat | cat >/dev/null" "$traj_mb"
timed cdmp_fit "cdmp-fit traj.csv -o traj.json" "$traj_mb"
timed cdmp_run "cdmp-run traj.json -o run.csv" "$traj_mb"
timed quat_diff "quat-diff run.csv traj.csv" "$traj_mb" may-fail
timed pipeline "cdmp-fit traj.csv | cdmp-run - | quat-diff - traj.csv" "$traj_mb" may-fail
# Ten pipelines in a row, for a wall time finer than /usr/bin/time's 10 ms (per run: / 10), and
# the same without the tools' huge-page heap (CDMP_HUGEPAGES=0, cli::tune_allocator) as the
# baseline of that change.
pipeline10="for i in 1 2 3 4 5 6 7 8 9 10; do cdmp-fit traj.csv | cdmp-run - | quat-diff - traj.csv >/dev/null; done"
timed pipeline_x10 "$pipeline10" "$traj_mb" may-fail
timed pipeline_x10_small_pages "export CDMP_HUGEPAGES=0; $pipeline10" "$traj_mb" may-fail
# Batch fitting: a database of $batch demos x 1000 samples in HDF5.
timed make_batch "make-synthetic slerp --count $batch --rate 499.5 -o batch.h5"
batch_mb=$(size_mb "$work/batch.h5" 2>/dev/null || echo nan)
timed fit_batch "cdmp-fit batch.h5 -o batch.json" "$batch_mb"
if PATH="$build:$PATH" cdmp-fit --help 2>/dev/null | grep -q -- '--jobs'; then
  # Three interleaved rounds (the table takes the median of each step): --jobs 1, --jobs 2, and
  # the baseline of what two cores give on this machine: two --jobs 1 processes at once, each on
  # the whole file (their wall time / 2 is the best time a file can take on two cores).
  two_processes="cdmp-fit batch.h5 --no-provenance -o two1.json & "
  two_processes+="cdmp-fit batch.h5 --no-provenance -o two2.json && wait \$!"
  for round in 1 2 3; do
    timed fit_batch_jobs1 "cdmp-fit batch.h5 --no-provenance --jobs 1 -o batch1.json" "$batch_mb"
    timed fit_batch_jobs2 "cdmp-fit batch.h5 --no-provenance --jobs 2 -o batch2.json" "$batch_mb"
    timed fit_batch_two_processes "$two_processes" "$batch_mb"
  done
  timed fit_batch_identical "cmp batch1.json batch2.json"
  timed fit_batch_jobs2_small_pages \
    "CDMP_HUGEPAGES=0 cdmp-fit batch.h5 --no-provenance --jobs 2 -o batch2s.json" "$batch_mb"
else
  echo "bench.sh: note: cdmp-fit has no --jobs option; batch fitting timed with one process" >&2
fi
# Generalization from a 2-D grid database (100 x 100 demos of 201 samples; 4 x 4 in quick mode).
if [ -x "$build/lwr-generalize" ]; then
  timed make_grid "make-synthetic slerp --count $grid --count2 $grid --rate 100 -o grid.h5"
  grid_mb=$(size_mb "$work/grid.h5" 2>/dev/null || echo nan)
  timed generalize_grid "lwr-generalize grid.h5 --query 40.1234,50.4321 -N 30 -o grid.json" "$grid_mb"
else
  echo "bench.sh: note: lwr-generalize is not built; its process timing is skipped" >&2
fi

# ---- the table ----------------------------------------------------------------------------------
commit=$(git -C "$top" rev-parse --short HEAD 2>/dev/null || echo unknown)
if [ -n "$(git -C "$top" status --porcelain --untracked-files=no 2>/dev/null)" ]; then
  commit="$commit+dirty"
fi
cpu=$(awk -F': ' '/^model name/ {print $2; exit}' /proc/cpuinfo 2>/dev/null || true)
python3 - "$out" "$(nproc)" "${cpu:-unknown}" "$commit" "$(date -u +%Y-%m-%dT%H:%M:%SZ)" \
  "$quick" "$reps" <<'PY'
import csv, glob, json, os, statistics, sys

out, nproc, cpu, commit, date, quick, reps = sys.argv[1:8]
quick = quick == "1"
rows = {}  # benchmark name -> dict
for path in sorted(glob.glob(os.path.join(out, "raw", "cdmp_bench_*.json"))):
    program = os.path.basename(path)[: -len(".json")]
    with open(path) as f:
        data = json.load(f)
    for b in data["benchmarks"]:
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        name = b.get("run_name", b["name"])
        r = {"program": program, "name": name, "time_unit": b["time_unit"],
             "real_time": b["real_time"], "cpu_time": b["cpu_time"],
             "iterations": b["iterations"]}
        skip = {"name", "run_name", "run_type", "repetitions", "repetition_index", "threads",
                "iterations", "real_time", "cpu_time", "time_unit", "family_index",
                "per_family_instance_index", "aggregate_name", "aggregate_unit",
                "error_occurred", "error_message"}
        r["counters"] = {k: v for k, v in b.items() if k not in skip and isinstance(v, (int, float))}
        rows[name] = r

to_ns = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}
# Ratios use CPU time: every benchmark is single-threaded, and on a shared machine the real time
# also counts the time the process waited for a core.
def ns(name):
    r = rows.get(name)
    return None if r is None else r["cpu_time"] * to_ns[r["time_unit"]]
def rate(name, key):
    r = rows.get(name)
    return None if r is None else r["counters"].get(key)

# (what, value, baseline, how the ratio reads); a ratio is value / baseline of the same run.
ratios = []
def ratio(what, a, b, note, per=1.0):
    va, vb = ns(a), ns(b)
    if va is not None and vb is not None and vb > 0:
        ratios.append((what, a, b, va / vb / per, note))
def ratio_rate(what, a, b, key, note):
    va, vb = rate(a, key), rate(b, key)
    if va is not None and vb:
        ratios.append((what, a, b, va / vb, note))

ratio("step() vs reference step", "BM_step/euler/N:50",
      "BM_baseline_reference_step/N:50/banded:0", "1 = no library overhead over the plain loop")
ratio("banded reference step vs step()", "BM_baseline_reference_step/N:50/banded:1",
      "BM_step/euler/N:50", "what evaluating only the active kernels saves")
ratio("step() vs banded reference step", "BM_step/euler/N:50",
      "BM_baseline_reference_step/N:50/banded:1", "the same kernels, evaluated the plain way")
ratio("kernels of a step vs the same with std::exp", "BM_gaussian_kernels/dispatched",
      "BM_gaussian_kernels/baseline_scalar", "the AVX2 path where the CPU has it (see label)")
ratio("step() in std::exp calls", "BM_step/euler/N:50", "BM_baseline_exp",
      "step cost in units of one exp")
ratio("step() vs trivial loop", "BM_step/euler/N:50", "BM_baseline_trivial_loop", "")
ratio("rk4 step vs euler step", "BM_step/rk4/N:50", "BM_step/euler/N:50", "4 stages")
ratio("step N=200 vs N=10", "BM_step/euler/N:200", "BM_step/euler/N:10", "")
ratio("rollout per sample vs bare step loop", "BM_rollout/N:50", "BM_baseline_step_loop/N:50",
      "storing 2001 samples with derivatives")
ratio("qmul vs Eigen product", "BM_qmul", "BM_baseline_eigen_product", "renormalization")
ratio("qexp vs std::exp", "BM_qexp", "BM_baseline_exp", "")
ratio("qlog vs std::exp", "BM_qlog", "BM_baseline_exp", "")
ratio("phase vs std::exp", "BM_phase", "BM_baseline_exp", "")
ratio("regressors N=50 per kernel vs std::exp", "BM_basis_regressors/N:50", "BM_baseline_exp",
      "per kernel", per=50.0)
for n in (10, 50, 200):
    ratio(f"fit T=1e5 vs T=1e3, N={n}", f"BM_fit/T:100000/N:{n}", f"BM_fit/T:1000/N:{n}",
          "100 = linear in T")
for t in (1000, 100000):
    ratio(f"fit N=200 vs N=10, T={t}", f"BM_fit/T:{t}/N:200", f"BM_fit/T:{t}/N:10",
          "20 = linear in N, 400 = quadratic")
ratio("fit estimated vs recorded derivatives, T=1e3", "BM_fit_estimated/T:1000/N:50",
      "BM_fit/T:1000/N:50", "smoothing and differentiation")
for t in (1000, 10000):
    for n in (50, 200):
        ratio(f"solve_weights vs dense solve, T={t} N={n}", f"BM_solve_weights/T:{t}/N:{n}",
              f"BM_baseline_dense_solve/T:{t}/N:{n}", "< 1: the banded solve wins")
ratio_rate("read_csv vs strtod (MB/s)", "BM_read_csv", "BM_baseline_strtod", "bytes_per_second",
           "1 = as fast as bare strtod")
ratio_rate("format_csv vs to_chars (MB/s)", "BM_format_csv", "BM_baseline_to_chars",
           "bytes_per_second", "1 = as fast as bare to_chars")
ratio("query 10000 vs 100 demos, 1-D", "BM_query_scaling/n1:10000/n2:0",
      "BM_query_scaling/n1:100/n2:0", "target <= 2")
ratio("query 10000 vs 100 demos, 2-D", "BM_query_scaling/n1:100/n2:100",
      "BM_query_scaling/n1:10/n2:10", "target <= 2")
ratio("query 1000 vs 11 demos, 1-D", "BM_query_scaling/n1:1000/n2:0",
      "BM_query_scaling/n1:11/n2:0", "")

procs = []
with open(os.path.join(out, "processes.csv")) as f:
    procs = list(csv.DictReader(f))
walls = {}  # a step timed more than once (the --jobs rounds) counts with its median
for p in procs:
    if p["wall_s"] not in ("", "nan"):
        walls.setdefault(p["step"], []).append(float(p["wall_s"]))
wall = {step: statistics.median(times) for step, times in walls.items()}
def pratio(what, a, b, note):
    if a in wall and b in wall and wall[b] > 0:
        ratios.append((what, a, b, wall[a] / wall[b], note))
pratio("pipeline wall vs cat | cat | cat", "pipeline", "baseline_cat3", "process start-up floor")
pratio("fit --jobs 2 vs --jobs 1", "fit_batch_jobs2", "fit_batch_jobs1", "target about 0.5")
if "fit_batch_two_processes" in wall and "fit_batch_jobs2" in wall:
    ratios.append(("fit --jobs 2 vs two --jobs 1 processes at once, per file", "fit_batch_jobs2",
                   "fit_batch_two_processes / 2",
                   wall["fit_batch_jobs2"] / (wall["fit_batch_two_processes"] / 2),
                   "1.0: --jobs 2 is as fast as two cores of this machine allow"))
pratio("pipeline vs the same on 4 KiB pages", "pipeline_x10", "pipeline_x10_small_pages",
       "CDMP_HUGEPAGES=0: what the huge-page heap saves")
pratio("fit --jobs 2 vs the same on 4 KiB pages", "fit_batch_jobs2",
       "fit_batch_jobs2_small_pages", "CDMP_HUGEPAGES=0")
if "pipeline_x10" in wall:
    ratios.append(("pipeline wall, one run (ms)", "pipeline_x10", "", wall["pipeline_x10"] * 100,
                   "pipeline_x10 / 10, in ms; target well under 100"))

header = [f"machine: {nproc} cores, {cpu}", f"commit: {commit}", f"date: {date}",
          ("mode: --quick (minimal time, figures meaningless)" if quick
           else f"mode: median of {reps} repetitions, interleaved; ratios of CPU times")]

def fmt_time(r):
    return f"{r['cpu_time']:.4g} {r['time_unit']}"
def fmt_real(r):
    return f"{r['real_time']:.4g} {r['time_unit']}"
def fmt_counters(r):
    parts = []
    for k, v in sorted(r["counters"].items()):
        if k == "bytes_per_second":
            parts.append(f"{v / 1e6:.1f} MB/s")
        elif k == "items_per_second":
            parts.append(f"{v:.4g} items/s")
        else:
            parts.append(f"{k}={v:.4g}")
    return "; ".join(parts)

with open(os.path.join(out, "bench.csv"), "w", newline="") as f:
    w = csv.writer(f)
    for h in header:
        w.writerow(["#", h])
    w.writerow(["kind", "program", "name", "real_time", "cpu_time", "time_unit", "iterations",
                "counters", "baseline", "ratio", "note"])
    for r in rows.values():
        w.writerow(["benchmark", r["program"], r["name"], f"{r['real_time']:.6g}",
                    f"{r['cpu_time']:.6g}", r["time_unit"], r["iterations"], fmt_counters(r),
                    "", "", ""])
    for p in procs:
        w.writerow(["process", "", p["step"], p["wall_s"], "", "s", 1,
                    f"max_rss={p['max_rss_MB']} MB; input={p['input_MB']} MB; "
                    f"exit={p['exit_status']}", "", "", p["command"]])
    for what, a, b, v, note in ratios:
        w.writerow(["ratio", "", a, "", "", "", "", what, b, f"{v:.4g}", note])

def md(text):
    return str(text).replace("|", "\\|")

with open(os.path.join(out, "bench.md"), "w") as f:
    f.write("# cdmp benchmarks\n\n")
    for h in header:
        f.write(f"- {h}\n")
    f.write("\n## Benchmarks\n\n| program | benchmark | CPU time | real time | counters |\n"
            "|---|---|---|---|---|\n")
    for r in rows.values():
        f.write(f"| {r['program']} | `{r['name']}` | {fmt_time(r)} | {fmt_real(r)} | "
                f"{fmt_counters(r)} |\n")
    f.write("\n## Processes (/usr/bin/time -v)\n\n| step | command | wall s | peak RSS MB | "
            "input MB | exit |\n|---|---|---|---|---|---|\n")
    for p in procs:
        f.write(f"| {p['step']} | `{md(p['command'])}` | {p['wall_s']} | {p['max_rss_MB']} | "
                f"{p['input_MB']} | {p['exit_status']} |\n")
    f.write("\n## Ratios (same run)\n\n| ratio | value | baseline | = | note |\n"
            "|---|---|---|---|---|\n")
    for what, a, b, v, note in ratios:
        f.write(f"| {md(what)} | `{a}` | `{b}` | {v:.3g} | {note} |\n")
print(os.path.join(out, "bench.md"))
PY
if [ "$failed" -ne 0 ]; then
  echo "bench.sh: error: some benchmarks or tools failed (see above and $out/raw)" >&2
  exit 1
fi
