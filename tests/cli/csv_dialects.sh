# CSV as spreadsheets export it in locales whose decimal mark is a comma: a header without a
# comma but with ';' (or tabs) separates every line's fields by them, and a number's one comma
# is its decimal point. Trajectories, query tables and manifests read so give what the same
# file with commas and decimal points gives; a file with commas is read as before.
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

make-synthetic slerp --count 3 --rate 50 --no-derivatives --no-provenance -o good.csv
# localized SEPARATOR IN OUT: IN with SEPARATOR between fields and a decimal comma in numbers.
localized() {
  python3 - "$@" <<'PY'
import sys
sep, src, dst = sys.argv[1:4]
sep = "\t" if sep == "tab" else sep
with open(src) as f, open(dst, "w") as out:
    for line in f:
        fields = line.rstrip("\n").split(",")
        out.write(sep.join(x.replace(".", ",") for x in fields) + "\n")
PY
}
localized ';' good.csv semicolons.csv
localized tab good.csv tabs.csv
grep -q '^demo_00;0,02;' semicolons.csv || fail "the semicolon file has no decimal commas"
cdmp-fit good.csv --no-provenance -o good.json
for f in semicolons tabs; do
  cdmp-fit "$f.csv" --no-provenance -o "$f.json"
  cmp good.json "$f.json" || fail "$f.csv fits otherwise than good.csv"
  quat-diff good.csv "$f.csv" >diff.txt || fail "quat-diff good.csv $f.csv failed"
  grep -q '^orientation (Eq. 9): max 0 rad' diff.txt && grep -q '^position: max 0 m' diff.txt ||
    fail "quat-diff finds good.csv and $f.csv different: $(cat diff.txt)"
done
# Decimal points in a semicolon file are numbers too.
tr ',' ';' <good.csv >points.csv
cdmp-fit points.csv --no-provenance -o points.json
cmp good.json points.json || fail "a semicolon file with decimal points fits otherwise"

# A number with two commas is no number: the line and column are named, as written.
awk -F';' -v OFS=';' 'NR == 3 { $4 = "0,1,2" } { print }' semicolons.csv >two-commas.csv
expect_status 1 cdmp-fit two-commas.csv -o out.json
expect_err_match "^cdmp-fit: error: two-commas\.csv:3: column py: '0,1,2' is not a number"
[ ! -e out.json ] || fail "an output was left for two-commas.csv"
# A comma-separated header with semicolon rows: the rows have one field each.
{ head -1 good.csv; tail -n +2 semicolons.csv; } >mixed.csv
expect_status 1 cdmp-fit mixed.csv -o out.json
expect_err_match "^cdmp-fit: error: mixed\.csv:2: [0-9]+ fields, the header \(line 1\) has"
# Names separated by ';' in a header that also has a comma: still the error that says so.
printf 'demo,t;px\n' >both.csv
expect_status 1 cdmp-fit both.csv -o out.json
expect_err_match "unknown column 't;px': its names are separated by ';'"

# A query table and a manifest with semicolons and decimal commas.
lwr-generalize good.csv --query 45.5 -N 30 --no-provenance -o query-good.json
printf 'demo;s0\ndemo_00;10,5\ndemo_01;45,25\ndemo_02;80\n' >table.csv
printf 'demo,s0\ndemo_00,10.5\ndemo_01,45.25\ndemo_02,80\n' >table-points.csv
lwr-generalize good.csv --query-table table.csv --query 45,5 -N 30 --no-provenance \
  -o table.json 2>/dev/null && fail "--query 45,5 (a comma on the command line) was taken"
lwr-generalize good.csv --query-table table.csv --query 45.5 -N 30 --no-provenance -o table.json
lwr-generalize good.csv --query-table table-points.csv --query 45.5 -N 30 --no-provenance \
  -o table-points.json
cmp table.json table-points.json || fail "a semicolon query table reads otherwise"
python3 - <<'PY'
import csv
rows = list(csv.reader(open("good.csv")))
head, body = rows[0], rows[1:]
for name in ("demo_00", "demo_01"):
    with open(name + ".csv", "w") as f:
        f.write(",".join(head[1:-1]) + "\n")  # no demo column, no query column s0
        for r in body:
            if r[0] == name:
                f.write(",".join(r[1:-1]) + "\n")
PY
printf 'file;name;s0\ndemo_00.csv;a;10,5\ndemo_01.csv;b;45,25\n' >manifest.csv
printf 'file,name,s0\ndemo_00.csv,a,10.5\ndemo_01.csv,b,45.25\n' >manifest-points.csv
cdmp-fit --manifest manifest.csv --no-provenance -o manifest.json
cdmp-fit --manifest manifest-points.csv --no-provenance -o manifest-points.json
cmp manifest.json manifest-points.json || fail "a semicolon manifest reads otherwise"
grep -q '10.5' manifest.json || fail "the manifest's decimal comma was not read as 10.5"

echo "csv_dialects: all checks passed"
