#!/usr/bin/env bash
# Hashes of what the tools write for a fixed set of inputs and options: run it on two builds and
# compare the lists to show that a change kept every output byte-identical (a restructure, a
# refactoring). The commands cover every tool, every output option and the experiments' tables.
# Usage: scripts/output-hashes.sh BIN_FOLDER [OUT_FILE]   (default OUT_FILE: stdout)
#   BIN_FOLDER holds cdmp-fit, cdmp-run, lwr-generalize, quat-diff and make-synthetic.
# Each line is "<sha256>  <name>"; a command that fails is listed with its exit status instead,
# so a change of an error is seen as well.
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
top=$(dirname "$here")
bin=$(cd "${1:?usage: output-hashes.sh BIN_FOLDER [OUT_FILE]}" && pwd)
out=${2:-/dev/stdout}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
export PATH="$bin:$PATH"
robot="$top/data/robotasks"

declare -a names=()
run() {  # run NAME COMMAND...: the command's stdout is the output named NAME
  local name=$1
  shift
  "$@" >"$work/$name.out" 2>"$work/$name.err"
  local rc=$?
  echo "$rc" >"$work/$name.rc"
  names+=("$name")
}

# Databases and truths.
run synth-slerp.h5 make-synthetic slerp --count 11 -o -
run synth-slerp.csv make-synthetic slerp --count 11 --rate 200
run synth-valve.h5 make-synthetic valve --seed 7 -o -
run synth-valve-novar.csv make-synthetic valve --seed 7 --no-variation --rate 100
run truth-40.5.csv make-synthetic slerp --truth 40.5
run truth-valve.csv make-synthetic valve --seed 7 --truth 10
cp synth-slerp.h5.out db.h5
cp synth-slerp.csv.out db.csv
cp synth-valve.h5.out valve.h5
cp truth-40.5.csv.out truth.csv

# Fitting.
run fit-db.json cdmp-fit db.h5
run fit-db-csv.json cdmp-fit db.csv --basis 30
run fit-valve.json cdmp-fit valve.h5 --no-smooth --ridge 1e-6
run fit-truth-nosmooth.json cdmp-fit truth.csv --no-smooth --basis 80
run fit-residuals.json cdmp-fit db.h5 --residuals --residuals-file residuals.csv --no-provenance
run fit-residuals.csv cat residuals.csv
run fit-jobs2.json cdmp-fit db.h5 --jobs 2 --no-provenance
for f in "$robot"/*.csv; do
  base=$(basename "$f" .csv)
  [ "$base" = endpoints ] && continue
  run "fit-robot-$base.json" cdmp-fit "$f" --position-scale 0.001 --no-provenance
done

# Running.
cp fit-truth-nosmooth.json.out one.json
run run-one.csv cdmp-run one.json --dt 0.001
run run-one-rk4.csv cdmp-run one.json --dt 0.002 --integrator rk4
run run-one-goal.csv cdmp-run one.json --goal-position 0.1,0.2,0.3 --goal-orientation 0.9238795325112867,0,0.3826834323650898,0 --tau 3
run run-db.h5 cdmp-run fit-db.json.out -o -
cp run-one.csv.out rollout.csv

# Comparing.
run diff-truth.txt quat-diff rollout.csv truth.csv
run diff-per-sample.csv quat-diff rollout.csv truth.csv --per-sample -
run diff-db.txt quat-diff db.h5 db.h5

# Generalizing.
run gen-40.5.json lwr-generalize db.h5 --query 40.5
run gen-linear.json lwr-generalize db.h5 --query 4.5 --local-model linear
run gen-naive.json lwr-generalize db.h5 --query 40.5 --method naive
run gen-bw.json lwr-generalize db.h5 --query 13.5 --bandwidth 30
run gen-traj.csv lwr-generalize db.h5 --query 40.5 -o gen.json --trajectory -
run gen-traj.json cat gen.json
run gen-diffvec.csv lwr-generalize db.h5 --query 40.5 -o /dev/null --difference-vectors -
run gen-loo.csv lwr-generalize db.h5 --leave-one-out
run gen-bw-auto.json lwr-generalize db.h5 --query 22.5 --bandwidth auto
run gen-valve.json lwr-generalize valve.h5 --query 10
run gen-valve-linear.json lwr-generalize valve.h5 --query -30 --local-model linear

# The experiments' tables.
mkdir -p sim valve-exp
make -s -C "$top/experiments/simulation" BIN="$bin" OUT="$work/sim" table >/dev/null 2>&1
echo $? >"$work/sim.rc"
run exp-simulation-results.csv cat sim/results.csv
make -s -C "$top/experiments/valve" BIN="$bin" OUT="$work/valve-exp" table >/dev/null 2>&1
run exp-valve-results.csv cat valve-exp/results.csv

{
  for name in "${names[@]}"; do
    rc=$(cat "$work/$name.rc")
    if [ "$rc" = 0 ]; then
      printf '%s  %s\n' "$(sha256sum <"$work/$name.out" | cut -d' ' -f1)" "$name"
    else
      printf 'exit %s: %s  %s\n' "$rc" "$(head -c 200 "$work/$name.err" | tr '\n' ' ')" "$name"
    fi
  done
} >"$out"
