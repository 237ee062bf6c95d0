# Many files, names and queries (issue 13, item 7): cdmp-fit and lwr-generalize read several
# files as one database, quat-diff several on each side (--also-a, --also-b); among several, a
# file of one unnamed demo is named by its stem; names are unique (an error names both files);
# --name names the demo of one file; a manifest (file,name,s0,...; paths relative to its folder)
# builds a database with queries from separate recordings; no output may be any of the inputs,
# the manifest's files included.
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

make-synthetic slerp --count 3 --no-provenance -o db.csv --query-table queries.csv
make-synthetic slerp --count 3 --no-provenance -o db.h5
# One recording per demo, without demo or query columns, in rec/; the manifest in rec/ too.
mkdir rec
awk -F, 'NR == 1 { for (k = 2; k <= NF; k++) if ($k !~ /^s[0-9]+$/) keep[k] = 1
                   for (k = 2; k <= NF; k++) if (keep[k]) head = head (head ? "," : "") $k
                   next }
  { line = ""; for (k = 2; k <= NF; k++) if (keep[k]) line = line (line ? "," : "") $k
    if (!($1 in seen)) { seen[$1] = 1; print head >"rec/" $1 ".csv" }
    print line >>"rec/" $1 ".csv" }' db.csv
[ -s rec/demo_00.csv ] && [ -s rec/demo_02.csv ] || fail "splitting db.csv"
grep -q '^demo' rec/demo_01.csv && fail "a recording kept its demo column"
{ echo "file,name,s0"; tail -n +2 queries.csv | sed 's/^\([^,]*\),/\1.csv,\1,/'; } >rec/manifest.csv

# A manifest gives the same database as the file with its queries: the same DMPs, byte for byte.
cdmp-fit --no-provenance db.h5 -o ref.json
expect_status 0 cdmp-fit --no-provenance --manifest rec/manifest.csv -o manifest.json
cmp ref.json manifest.json || fail "cdmp-fit --manifest fits another database"
lwr-generalize --no-provenance db.h5 --query 30 -o ref-gen.json -q
expect_status 0 lwr-generalize --no-provenance --manifest rec/manifest.csv --query 30 \
  -o manifest-gen.json -q
cmp ref-gen.json manifest-gen.json || fail "lwr-generalize --manifest generalizes another database"
# From another folder, paths stay relative to the manifest's.
mkdir elsewhere
(cd elsewhere && cdmp-fit --no-provenance --manifest ../rec/manifest.csv -o ../manifest2.json) ||
  fail "a manifest read from another folder"
cmp ref.json manifest2.json || fail "manifest paths are not relative to its folder"

# Several files on the command line: each one-demo file named by its stem, in the order given.
expect_status 0 cdmp-fit --no-provenance rec/demo_02.csv rec/demo_00.csv -o two.json
[ "$(jq -r '[.dmps[].name] | join(" ")' two.json)" = "demo_02 demo_00" ] ||
  fail "files of one unnamed demo are not named by their stems"
jq -e --slurpfile ref ref.json '.dmps[0].weights_p == $ref[0].dmps[2].weights_p' two.json \
  >/dev/null || fail "demo_02.csv fits other weights than the database's demo_02"
# A single file of one unnamed demo is named by its stem too; stdin has none and stays unnamed;
# --name names it. Recordings fitted one by one then merge (the issue's merge-dmps.jq refusal).
cdmp-fit --no-provenance rec/demo_00.csv -o one.json
[ "$(jq -r '.dmps[0].name' one.json)" = "demo_00" ] || fail "a single file's demo was not named"
cdmp-fit --no-provenance - <rec/demo_00.csv -o stdin.json
[ "$(jq -r '.dmps[0].name' stdin.json)" = "" ] || fail "a demo read from stdin was named"
cdmp-fit --no-provenance rec/demo_01.csv -o one1.json
jq -s -f "$CDMP_SOURCE_DIR/experiments/sharding/merge-dmps.jq" one.json one1.json >merged.json ||
  fail "DMP files fitted one recording at a time do not merge"
[ "$(jq -r '[.dmps[].name] | join(" ")' merged.json)" = "demo_00 demo_01" ] ||
  fail "the merged DMP file lost the recordings' names"
cdmp-fit --no-provenance --name left rec/demo_00.csv -o left.json
[ "$(jq -r '.dmps[0].name' left.json)" = "left" ] || fail "--name did not name the demo"
expect_status 2 cdmp-fit --name left rec/demo_00.csv rec/demo_01.csv -o /dev/null
expect_err_match "^cdmp-fit: error: --name names the demo of one file; 2 files are given"
expect_status 1 cdmp-fit --name left db.csv -o /dev/null
expect_err_match "^cdmp-fit: error: db\.csv: holds 3 demos; --name is for a file of one demo"

# Names are unique over the files: the error names both.
mkdir other && cp rec/demo_00.csv other/
expect_status 1 cdmp-fit rec/demo_00.csv other/demo_00.csv -o /dev/null
expect_err_match "^cdmp-fit: error: other/demo_00\.csv: demo 'demo_00' is also in rec/demo_00\.csv; names must be unique"
expect_status 1 cdmp-fit db.csv db.h5 -o /dev/null
expect_err_match "^cdmp-fit: error: db\.h5: demo 'demo_00' is also in db\.csv"

# quat-diff: A and B stay two files; more on each side with --also-a and --also-b, compared by
# name (a recording and its copy in another folder share the stem).
mkdir copy && cp rec/demo_0[01].csv copy/
expect_status 0 quat-diff rec/demo_00.csv copy/demo_01.csv
expect_status 0 quat-diff rec/demo_00.csv copy/demo_00.csv --also-a rec/demo_01.csv \
  --also-b copy/demo_01.csv --json --tolerance-rad 0 --tolerance-m 0
jq -e '.samples > 0 and (.demos | length) == 2 and .a == "rec/demo_00.csv, rec/demo_01.csv"' \
  last.out >/dev/null || fail "quat-diff --also-a/--also-b did not compare both demos"
expect_status 2 quat-diff rec/demo_00.csv copy/demo_00.csv --also-a rec/demo_01.csv
expect_err_match "^quat-diff: error: .*demo_01"
expect_status 2 quat-diff - rec/demo_00.csv --also-b - </dev/null
expect_err_match "^quat-diff: error: - \(stdin\) is given more than once"

# Every input is protected, the manifest and the files it lists included.
cp rec/demo_01.csv keep.csv
expect_status 2 cdmp-fit --manifest rec/manifest.csv -o rec/demo_01.csv
expect_err_match "^cdmp-fit: error: .*rec/demo_01\.csv"
cmp keep.csv rec/demo_01.csv || fail "an input listed in the manifest was overwritten"
expect_status 2 cdmp-fit --manifest rec/manifest.csv -o rec/manifest.csv
expect_err_match "^cdmp-fit: error: .*rec/manifest\.csv.*--manifest"
expect_status 2 lwr-generalize --manifest rec/manifest.csv --query 30 --trajectory rec/demo_02.csv -o /dev/null
expect_err_match "^lwr-generalize: error: .*rec/demo_02\.csv"
expect_status 2 cdmp-fit rec/demo_00.csv rec/demo_01.csv -o rec/demo_01.csv
expect_err_match "^cdmp-fit: error: .*rec/demo_01\.csv"
expect_status 2 quat-diff rec/demo_00.csv copy/demo_00.csv --also-a rec/demo_01.csv --per-sample rec/demo_01.csv
expect_err_match "^quat-diff: error: .*rec/demo_01\.csv"

# Manifest errors name the manifest and the line.
printf 'name,s0\nx,1\n' >bad1.csv
expect_status 1 cdmp-fit --manifest bad1.csv -o /dev/null
expect_err_match "^cdmp-fit: error: bad1\.csv:1: missing column 'file'"
printf 'file,name,s0,colour\ndemo_00.csv,a,1,red\n' >rec/bad2.csv
expect_status 1 cdmp-fit --manifest rec/bad2.csv -o /dev/null
expect_err_match "^cdmp-fit: error: rec/bad2\.csv:1: unknown column 'colour'"
printf 'file,s0\ndemo_00.csv,1\ndemo_01.csv,zero\n' >rec/bad3.csv
expect_status 1 cdmp-fit --manifest rec/bad3.csv -o /dev/null
expect_err_match "^cdmp-fit: error: rec/bad3\.csv:3: column s0: 'zero' is not a number"
printf 'file,s0\nno-such.csv,1\n' >rec/bad4.csv
expect_status 1 cdmp-fit --manifest rec/bad4.csv -o /dev/null
expect_err_match "^cdmp-fit: error: .*rec/no-such\.csv"
printf 'file,s0\n%s,1\n' "$PWD/db.h5" >abs.csv
expect_status 1 cdmp-fit --manifest abs.csv -o /dev/null
expect_err_match "^cdmp-fit: error: abs\.csv:2: .*db\.h5 holds 3 demos; a query is for a file of one demo"
expect_status 2 lwr-generalize --manifest rec/manifest.csv --query-table queries.csv --query 30 -o /dev/null
expect_err_match "^lwr-generalize: error: .*--query-table.*--manifest|--manifest.*--query-table"
echo "many_files: ok"
