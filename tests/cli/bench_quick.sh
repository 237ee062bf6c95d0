# scripts/bench.sh --quick against the build in $CDMP_BIN: every benchmark program runs each of
# its benchmarks once (minimal time, figures meaningless) and the tool pipelines run on tiny
# inputs; fails if any benchmark or tool fails or the table is incomplete. A build without the
# benchmarks (CDMP_BUILD_BENCH=OFF, as in the asan preset) has nothing to prove: it passes, saying so.
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

if ! ls "$CDMP_BIN"/bench/cdmp_bench_* >/dev/null 2>&1; then
  echo "bench_quick: no benchmark programs in this build (CDMP_BUILD_BENCH=OFF); nothing to run"
  exit 0
fi

status=0
bash "$CDMP_SOURCE_DIR/scripts/bench.sh" --quick --build "$CDMP_BIN" --out "$CDMP_TMP/results" \
  >bench.out 2>bench.err || status=$?
[ "$status" -eq 0 ] || { cat bench.err >&2; fail "bench.sh --quick exited $status"; }

md=$CDMP_TMP/results/bench.md
csv=$CDMP_TMP/results/bench.csv
[ -s "$md" ] && [ -s "$csv" ] || fail "bench.sh did not write bench.md and bench.csv"
for key in 'machine: [0-9]+ cores' 'commit: ' 'date: [0-9]{4}-'; do
  grep -Eq -- "$key" "$md" || fail "bench.md lacks '$key'"
done
# Every program and every benchmark family appears in the table.
for p in "$CDMP_BIN"/bench/cdmp_bench_*; do
  name=$(basename "$p")
  grep -q "^benchmark,$name," "$csv" || fail "no rows of $name in bench.csv"
  while read -r family; do
    grep -q ",$name,$family" "$csv" || fail "benchmark $family of $name missing in bench.csv"
  done < <("$p" --quick --benchmark_list_tests=true | sed 's|/.*||' | sort -u)
done
grep -q '^process,,pipeline,' "$csv" || fail "the tool pipeline is missing in bench.csv"
