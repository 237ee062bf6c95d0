# Scale beyond one process (issue 7): experiments/sharding fits a database kept as shard files and
# generalizes queries split in chunks with make -j2, merges with jq, and its `check` target
# compares with one process over everything. Here also: GNU parallel instead of make gives the
# same merged file, the merged file runs, and the merge refuses a shard given twice.
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

command -v jq >/dev/null 2>&1 || fail "jq is not installed (Debian: apt-get install jq)"
command -v parallel >/dev/null 2>&1 || fail "GNU parallel is not installed (Debian: apt-get install parallel)"
exp=$CDMP_SOURCE_DIR/experiments/sharding
out=$CDMP_TMP/make

make -s -C "$exp" -j2 BIN="$CDMP_BIN" OUT="$out" SHARDS=3 PER_SHARD=4 CHUNKS=3 QUERIES=7 check \
  >make.log 2>&1 || { cat make.log >&2; fail "make check of experiments/sharding"; }
grep -q "merged fits and generalizations equal one process's" make.log || fail "make check said nothing"

# The parts are real: 3 shard fits of 4 DMPs, chunks that split the 7 queries between them.
for k in 0 1 2; do
  [ "$(jq '.dmps | length' "$out/fit/shard-$k.json")" -eq 4 ] || fail "fit/shard-$k.json does not hold 4 DMPs"
done
[ "$(jq '.dmps | length' "$out/dmps.json")" -eq 12 ] || fail "dmps.json does not hold the 12 DMPs"
total=0
for k in 0 1 2; do
  n=$(jq '.dmps | length' "$out/gen/chunk-$k.json")
  [ "$n" -ge 1 ] && [ "$n" -lt 7 ] || fail "gen/chunk-$k.json holds $n DMPs: the queries were not split"
  total=$((total + n))
done
[ "$total" -eq 7 ] || fail "the chunks hold $total generalized DMPs, expected 7"
[ "$(jq -r '[.dmps[].name] | join(",")' "$out/generalized.json")" = \
  "$(awk -F, 'NR > 1 { printf "%s%s", sep, $1; sep = "," }' "$out/queries.csv")" ] ||
  fail "generalized.json is not in the order of queries.csv"

# The merged files are DMP files the tools read: they run, and to the same trajectories as one
# process's files.
cdmp-run "$out/dmps.json" --no-provenance -o merged-run.csv
cdmp-run "$out/single/dmps.json" --no-provenance -o single-run.csv
cmp merged-run.csv single-run.csv || fail "the merged DMP file runs to other trajectories than one process's"
cdmp-run "$out/generalized.json" --no-provenance -o gen-merged.csv
cdmp-run "$out/single/generalized.json" --no-provenance -o gen-single.csv
cmp gen-merged.csv gen-single.csv || fail "the merged generalized DMPs run differently"

# GNU parallel instead of make: the same merged file (shards in the order of the list).
mkdir -p par
parallel --will-cite -j2 cdmp-fit {} -N 20 --no-provenance -o par/{/.}.json ::: "$out"/shards/shard-?.csv
jq -s -f "$exp/merge-dmps.jq" par/shard-0.json par/shard-1.json par/shard-2.json >par.json
cmp par.json "$out/dmps.json" || fail "GNU parallel and make -j2 merged different files"

# A shard given twice is refused, not merged into duplicate names.
if jq -s -f "$exp/merge-dmps.jq" par/shard-0.json par/shard-0.json >dup.json 2>dup.err; then
  fail "the merge accepted a shard given twice"
fi
grep -q "more than once" dup.err || fail "the merge's error does not say what is wrong: $(cat dup.err)"
echo "sharding: ok"
