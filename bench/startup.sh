#!/usr/bin/env bash
# Start-up of the tools (issue 18, item 2), every figure against baselines of the same run:
#   bash bench/startup.sh [--runs N] [--rounds R] BUILD [BUILD...]
# For each BUILD (a folder with cdmp-fit, cdmp-run, make-synthetic; a release build, e.g.
# `cmake --preset release && cmake --build --preset release`), hyperfine times, without a shell:
#   cdmp-fit --version                  the process alone
#   cdmp-fit d10.csv                    a CSV-only fit of a 10-sample demo (to stdout)
# beside `jq --version` and `/bin/true`; then, through sh (hyperfine subtracts the shell's own
# start-up), the fit-then-run pipeline `cdmp-fit d1000.csv | cdmp-run - --dt DT` of a 1000-sample
# demo, beside the Python peer bench/peer_dmp.py (plain NumPy: the same DMP fitted and run again in
# one interpreter) as a process, and beside two floors: `jq --version | jq --version` and
# `cdmp-fit --version | cdmp-run --version`, pipelines of two processes that only start. Each command runs N times (default 200), in R rounds (default 5)
# that interleave the commands, so that a burst of load on the shared machine hits all of them; the
# table gives the median wall time of all runs. Page faults and peak memory: the median of 11 runs
# under /usr/bin/time -v; instructions by valgrind --tool=callgrind when installed. The peer's in-process time (fit and rollout only, reading and writing
# the CSV excluded, warm: the median of 21 repetitions in one interpreter) is its own line; the
# pipeline's ratio is taken against it. CPU time (hyperfine's user + system, mean) is given beside
# the wall time: on a loaded machine the wall time is mostly waiting for a core. Needs hyperfine, jq, GNU time, python3 with NumPy.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
runs=200
rounds=5
usage() { sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
while [ $# -gt 0 ]; do
  case $1 in
    --runs) [ $# -ge 2 ] || usage; runs=$2; shift ;;
    --rounds) [ $# -ge 2 ] || usage; rounds=$2; shift ;;
    -h|--help) usage ;;
    -*) echo "startup.sh: error: unknown option '$1'" >&2; usage ;;
    *) break ;;
  esac
  shift
done
[ $# -ge 1 ] || usage
for tool in hyperfine jq /usr/bin/time; do
  command -v "$tool" >/dev/null || { echo "startup.sh: error: $tool is not installed (scripts/packages.txt)" >&2; exit 1; }
done
python=""
for candidate in python3 /usr/bin/python3; do
  if "$candidate" -c 'import numpy' 2>/dev/null; then python=$(command -v "$candidate"); break; fi
done
[ -n "$python" ] || { echo "startup.sh: error: no python3 with NumPy (Debian: python3-numpy)" >&2; exit 1; }
builds=()
for b in "$@"; do
  [ -x "$b/cdmp-fit" ] || { echo "startup.sh: error: $b/cdmp-fit is not an executable" >&2; exit 2; }
  builds+=("$(cd "$b" && pwd)")
done
per_round=$(( (runs + rounds - 1) / rounds ))
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"

# The demos: one minimum-jerk movement (90 degrees, 0.3 m), 10 samples over 2 s and 1000 samples
# at 2 ms (make-synthetic of the first build).
synth() { "${builds[0]}/make-synthetic" slerp --count 1 --angle-min 90 --angle-max 90 \
  --translation 0.1,0.2,-0.2 --start-position 0.4,-0.1,0.3 --no-provenance "$@"; }
synth --rate 4.5 -o d10.csv
synth --rate 500 --duration 1.998 -o d1000.csv
dt=0.002
basis=$("${builds[0]}/cdmp-fit" d1000.csv | jq '.dmps[0].N')

# The commands: label TAB command line. Simple ones run without a shell, the pipelines through sh.
simple=$'jq --version\tjq --version\n/bin/true\t/bin/true'
piped=$'python3 bench/peer_dmp.py (process)\t'"$python $here/peer_dmp.py d1000.csv -N $basis"
# The floor of any two-process pipeline on this machine: two processes that only start, in a pipe.
piped+=$'\n''floor: jq --version | jq --version'$'\t''jq --version | jq --version'
for k in "${!builds[@]}"; do
  b=${builds[$k]}
  simple+=$'\n'"[$k] cdmp-fit --version"$'\t'"$b/cdmp-fit --version"
  simple+=$'\n'"[$k] cdmp-fit d10.csv"$'\t'"$b/cdmp-fit d10.csv"
  piped+=$'\n'"[$k] cdmp-fit d1000.csv | cdmp-run -"$'\t'"$b/cdmp-fit d1000.csv | $b/cdmp-run - --dt $dt"
  piped+=$'\n'"floor: [$k] cdmp-fit --version | cdmp-run --version"$'\t'"$b/cdmp-fit --version | $b/cdmp-run --version"
done
printf '%s\n' "$simple" >simple.tsv
printf '%s\n' "$piped" >piped.tsv

# hyperfine_round SET R: one round of every command of SET.tsv, JSON to SET-R.json.
hyperfine_round() {
  local set=$1 round=$2 shell=()
  [ "$set" = simple ] && shell=(-N)
  local cmds=()
  while IFS=$'\t' read -r label cmd; do cmds+=(-n "$label" "$cmd"); done <"$set.tsv"
  hyperfine "${shell[@]}" --style none --warmup 3 --runs "$per_round" \
    --export-json "$set-$round.json" "${cmds[@]}" >/dev/null 2>hyperfine.err ||
    { cat hyperfine.err >&2; exit 1; }  # (its warnings about outliers are expected here)
}
for round in $(seq "$rounds"); do
  hyperfine_round simple "$round"
  hyperfine_round piped "$round"
done
"$python" "$here/peer_dmp.py" d1000.csv -N "$basis" --repeat 21 --report 2>peer-ms.txt >/dev/null

# faults CMD...: "minor-faults max-RSS-kB", the median of 11 runs under /usr/bin/time -v.
faults() {
  local k
  for k in $(seq 11); do
    /usr/bin/time -v "$@" >/dev/null 2>time.txt || { cat time.txt >&2; exit 1; }
    awk -F': ' '/Minor .*page faults/ { f = $2 } /Maximum resident/ { r = $2 } END { print f, r }' time.txt
  done | sort -n | sed -n 6p
}
# instructions CMD...: the instructions the process ran (valgrind --tool=callgrind, with the dynamic
# loader's; the same from run to run, unlike the times), or - without valgrind.
instructions() {
  command -v valgrind >/dev/null || { echo -; return; }
  valgrind --tool=callgrind --callgrind-out-file=/dev/null "$@" 2>&1 >/dev/null |
    awk '/Collected :/ { print $NF }'
}
while IFS=$'\t' read -r label cmd; do
  # shellcheck disable=SC2086  # the command line is split into its words on purpose
  printf '%s\t%s %s\n' "$label" "$(faults $cmd)" "$(instructions $cmd)"
done <simple.tsv >faults.tsv
for b in "${builds[@]}"; do
  printf '%s\t%s\t%s\n' "$b" "$(stat -c %s "$b/cdmp-fit")" "$(stat -c %s "$b/cdmp-run")"
done >sizes.tsv

"$python" - "$per_round" "$rounds" "$(cat peer-ms.txt)" "${builds[@]}" <<'EOF'
import glob, json, statistics, sys
per_round, rounds = int(sys.argv[1]), int(sys.argv[2])
peer_ms, peer_cpu = map(float, sys.argv[3].split())
builds = sys.argv[4:]
times, cpu = {}, {}
for path in sorted(glob.glob("simple-*.json")) + sorted(glob.glob("piped-*.json")):
    for r in json.load(open(path))["results"]:
        times.setdefault(r["command"], []).extend(r["times"])
        cpu.setdefault(r["command"], []).append(r["user"] + r["system"])  # a round's mean
med = {k: 1e3 * statistics.median(v) for k, v in times.items()}
cpu = {k: 1e3 * statistics.mean(v) for k, v in cpu.items()}
faults = dict(line.rstrip("\n").split("\t") for line in open("faults.tsv"))
print(f"Start-up, {rounds} rounds x {per_round} runs per command, median wall time:\n")
for k, b in enumerate(builds):
    print(f"[{k}] {b}")
print("\n| command | median (ms) | / jq --version | CPU, user + sys (ms) | / jq's | minor page faults | max RSS (kB) | instructions |")
print("|---|---|---|---|---|---|---|---|")
jq, jq_cpu = med["jq --version"], cpu["jq --version"]
for label, ms in med.items():
    if label in faults:
        f, rss, ir = faults[label].split()
        c = cpu[label]
        print(f"| `{label}` | {ms:.2f} | {ms / jq:.2f}x | {c:.2f} | {c / jq_cpu:.2f}x | {f} | {rss} | {ir} |")
print("\n| pipeline (1000-sample demo, through sh) | median (ms) | CPU, user + sys (ms) |")
print("|---|---|---|")
for label, ms in med.items():
    if label not in faults:
        print(f"| `{label}` | {ms:.2f} | {cpu[label]:.2f} |")
print(f"| peer in-process (fit + rollout, warm, median of 21) | {peer_ms:.2f} | {peer_cpu:.2f} |")
# The issue measured its Python DMP library at 405 ms in-process beside jq --version at 4.6 ms on
# its own machine: the last column scales that figure by this run's jq (a stated assumption: the
# two machines differ in speed as their process start-ups do).
print("\n| pipeline | peer in-process / pipeline | the same, CPU | peer process / pipeline | issue's 405 ms / pipeline | 405 ms x (jq / 4.6 ms) / pipeline |")
print("|---|---|---|---|---|---|")
peer_process = med["python3 bench/peer_dmp.py (process)"]
for label, ms in med.items():
    if "|" in label:
        print(f"| `{label}` | {peer_ms / ms:.1f}x | {peer_cpu / cpu[label]:.1f}x | "
              f"{peer_process / ms:.1f}x | {405 / ms:.1f}x | {405 * jq / 4.6 / ms:.1f}x |")
print("\n| build | cdmp-fit (bytes) | cdmp-run (bytes) |")
print("|---|---|---|")
for line in open("sizes.tsv"):
    b, fit, run = line.split()
    print(f"| [{builds.index(b)}] | {fit} | {run} |")
EOF
