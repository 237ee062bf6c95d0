# Encodings (issue 13, item 2): a UTF-8 byte-order mark at the start of a trajectory CSV, a query
# table, a queries file or a DMP file is skipped, so the tools write what they write for the same
# file without it; invisible and control characters in quoted file content are shown escaped.
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

# with_bom FILE: FILE with a byte-order mark before its first byte, as bom.FILE.
with_bom() { { printf '\357\273\277'; cat "$1"; } >"bom.$1"; }

make-synthetic slerp --count 4 --rate 100 --no-provenance -o db.csv --query-table q.csv
printf 'name,s0\nq1,40\nq2,55\n' >queries.csv
for f in db.csv q.csv queries.csv; do with_bom "$f"; done
[ "$(head -c 3 bom.db.csv | od -An -tx1 | tr -d ' ')" = efbbbf ] || fail "no BOM was written"

cdmp-fit --no-provenance db.csv -o plain.json
expect_status 0 cdmp-fit --no-provenance bom.db.csv -o bom.json
cmp -s plain.json bom.json || fail "cdmp-fit: a BOM changed the DMP file"
expect_status 0 cdmp-fit --no-provenance - -o stdin.json <bom.db.csv
cmp -s plain.json stdin.json || fail "cdmp-fit: a BOM on stdin changed the DMP file"

cdmp-run --no-provenance plain.json -o plain.csv
with_bom plain.json
expect_status 0 cdmp-run --no-provenance bom.plain.json -o bom.csv
cmp -s plain.csv bom.csv || fail "cdmp-run: a BOM before the DMP file changed the rollout"

lwr-generalize --no-provenance db.csv --query-table q.csv --queries queries.csv -q -o plain.g.json
expect_status 0 lwr-generalize --no-provenance bom.db.csv --query-table bom.q.csv \
  --queries bom.queries.csv -q -o bom.g.json
cmp -s plain.g.json bom.g.json || fail "lwr-generalize: a BOM changed the generalized DMPs"

expect_status 0 quat-diff bom.db.csv db.csv --tolerance-rad 0 --tolerance-m 0

# Elsewhere than at the start, the mark is content, and the message shows it escaped.
{ head -n 1 db.csv; printf '\357\273\277'; tail -n +2 db.csv; } >inner.csv
expect_status 1 cdmp-fit inner.csv -o /dev/null
expect_err_match "^cdmp-fit: error: inner\.csv:2: .*'\\\\xef\\\\xbb\\\\xbf"
# A zero-width space and a control character in a column name.
sed '1s/^demo,/demo,\xe2\x80\x8b/' db.csv >zw.csv
expect_status 1 cdmp-fit zw.csv -o /dev/null
expect_err_match "unknown column '\\\\xe2\\\\x80\\\\x8b"
printf 'name,\001s0\nq1,x\n' >ctl.csv
expect_status 1 lwr-generalize db.csv --query-table q.csv --queries ctl.csv -o /dev/null
expect_err_match "ctl\.csv:2: column \\\\x01s0: 'x' is not a number"

# A demo name of an HDF5 file is checked as a CSV demo column is (it was not, and went on into
# CSV files that no reader takes back): the message that refuses it quotes it escaped.
make-synthetic slerp --count 2 -o names.h5
py=$(python_with_h5py)
"$py" - <<'PY'
import h5py
with h5py.File("names.h5", "r+") as f:
    f.move("demo_00", "demo\x01\u200b")
PY
make-synthetic slerp --count 2 -o plain.h5
expect_status 2 quat-diff names.h5 plain.h5
expect_err_match "quat-diff: error: names\.h5:/demo\\\\x01\\\\xe2\\\\x80\\\\x8b: a demo group's name is not a demo name"

echo "encodings: all checks passed"
