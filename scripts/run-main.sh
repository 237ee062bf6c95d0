#!/usr/bin/env bash
# The README's main command: install what is missing and build the release preset (scripts/setup.sh),
# then run the paper's simulation experiment (experiments/simulation) end to end with the tools of
# build/release, print its table and say where its figures are.
# Usage: scripts/run-main.sh [make variables, e.g. COUNT=21]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
top=$(dirname "$here")

bash "$here/setup.sh" release

bin="$top/build/release"
out="$top/build/experiments/simulation"
for t in make-synthetic cdmp-fit cdmp-run lwr-generalize quat-diff; do
  [ -x "$bin/$t" ] || { echo "run-main: $bin/$t was not built" >&2; exit 1; }
done
export PATH="$bin:$PATH"
rm -rf "$out" && mkdir -p "$out"   # a fresh run: the numbers come from the tools just built

echo "run-main: simulation experiment (Kramberger et al. 2016, Sec. V-A) into $out" >&2
start=$(date +%s)
make -C "$top/experiments/simulation" -j2 --no-print-directory OUT="$out" "$@" all >"$out.log" 2>&1 || {
  tail -n 20 "$out.log" >&2; echo "run-main: the experiment failed; the whole log is $out.log" >&2; exit 1; }
end=$(date +%s)

echo
cat "$out/table.txt"
echo
echo "Table as CSV: $out/results.csv"
echo "Figures (PNG and SVG):"
for f in fig2-quaternions fig3-difference-vectors fig4-errors fig-methods; do echo "  $out/$f.png"; done
echo "Log of every command: $out.log ($((end - start)) s)"
