#!/usr/bin/env bash
# The default fit of a recording whose clock jitters, against the same samples on an even grid,
# for each build in one run:
#   bash bench/uneven.sh [--runs N] BUILD [BUILD...]
# The recording: make-synthetic of the first build, one minimum-jerk movement (80 degrees, the
# default translation) of 10 s at 500 Hz with 0.3 mm and 0.003 rad of white noise per axis; the
# jittered copy moves every inner time stamp by a normal deviate of 2 % of the step (awk, fixed
# seed), as a real clock does. hyperfine times `cdmp-fit FILE -o /dev/null` of both (N runs each,
# default 3); the table gives the mean wall times, their ratio, and the sigmas each fit chose
# (cdmp-fit --verbose). Accuracy: cdmp-run --integrator rk4 --dt 0.001 of each fit against the
# exact movement (make-synthetic --truth), RMS by quat-diff. Needs hyperfine and python3.
set -euo pipefail
runs=3
usage() { sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
while [ $# -gt 0 ]; do
  case $1 in
    --runs) [ $# -ge 2 ] || usage; runs=$2; shift ;;
    -h|--help) usage ;;
    -*) echo "uneven.sh: error: unknown option '$1'" >&2; usage ;;
    *) break ;;
  esac
  shift
done
[ $# -ge 1 ] || usage
command -v hyperfine >/dev/null || { echo "uneven.sh: error: hyperfine is not installed" >&2; exit 1; }
builds=()
for b in "$@"; do
  [ -x "$b/cdmp-fit" ] || { echo "uneven.sh: error: $b/cdmp-fit is not an executable" >&2; exit 2; }
  builds+=("$(cd "$b" && pwd)")
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
synth() { "${builds[0]}/make-synthetic" slerp --angle-min 80 --angle-max 80 --rate 500 \
  --duration 10 --no-provenance "$@"; }
synth --count 1 --noise-rad 0.003 --noise-m 0.0003 -o even.csv
synth --truth 80 -o truth.csv
awk -F, -v OFS=, 'BEGIN { srand(20161115); pi = atan2(0, -1) }
  NR == 1 { for (i = 1; i <= NF; i++) if ($i == "t") c = i; print; next }
  { rows[NR] = $0 }
  END {
    for (r = 2; r <= NR; r++) {
      $0 = rows[r]
      if (r > 2 && r < NR) $c = sprintf("%.17g", $c + 0.02 * 0.002 * sqrt(-2 * log(1 - rand())) * cos(2 * pi * rand()))
      print
    }
  }' even.csv >jittered.csv

printf '| build | even grid (s) | jittered (s) | jittered / even | sigma even (pos, ori) | sigma jittered | RMS even (deg, mm) | RMS jittered |\n|---|---|---|---|---|---|---|---|\n'
for k in "${!builds[@]}"; do
  b=${builds[$k]}
  hyperfine -N --style none --runs "$runs" --export-json times.json \
    "$b/cdmp-fit even.csv -o /dev/null" "$b/cdmp-fit jittered.csv -o /dev/null" >/dev/null 2>&1
  row=("[$k]")
  for f in even jittered; do
    "$b/cdmp-fit" "$f.csv" -v -o "$f.json" 2>"$f.log"
    "$b/cdmp-run" "$f.json" --dt 0.001 --integrator rk4 -o "$f.run.csv"
    "$b/quat-diff" --json truth.csv "$f.run.csv" >"$f.diff.json"
  done
  python3 - "$k" <<'PY'
import json, math, re, sys
t = [r["mean"] for r in json.load(open("times.json"))["results"]]
def sigmas(f):
    m = re.findall(r"smoothing ([0-9.e+-]+) s", open(f + ".log").read())
    return ", ".join(m)
def rms(f):
    d = json.load(open(f + ".diff.json"))
    return "%.4f, %.4f" % (math.degrees(d["orientation_rad"]["rms"]), 1e3 * d["position_m"]["rms"])
print(f"| [{sys.argv[1]}] | {t[0]:.3f} | {t[1]:.3f} | {t[1] / t[0]:.1f}x | {sigmas('even')} | "
      f"{sigmas('jittered')} | {rms('even')} | {rms('jittered')} |")
PY
done
echo
for k in "${!builds[@]}"; do echo "[$k] ${builds[$k]}"; done
