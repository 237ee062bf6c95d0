# quat-diff by path and by pipe: summaries, --json, --per-sample, exit status like diff(1).
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

# json_check FILE PYTHON-EXPRESSION: the expression over the parsed JSON `j` is true.
json_check() {
  python3 -c 'import json, math, sys; j = json.load(open(sys.argv[1])); sys.exit(0 if eval(sys.argv[2]) else 1)' \
    "$1" "$2" || { cat "$1" >&2; fail "JSON check failed: $2"; }
}

# Goals 9 degrees apart (0, 9, ..., 36); 2 s at 100 Hz.
make-synthetic slerp --count 5 --angle-max 36 --rate 100 -o db.csv
make-synthetic slerp --rate 100 --truth 27 -o t27.csv
make-synthetic slerp --rate 100 --truth 36 -o t36.csv

# --- identical, by path and by pipe -----------------------------------------------------------
expect_status 0 quat-diff db.csv db.csv
grep -q '^orientation (Eq. 9): max 0 rad' last.out || { cat last.out >&2; fail "identical: max not 0"; }
grep -q '5 demos, 1005 samples' last.out || { cat last.out >&2; fail "identical: sample count"; }
expect_status 0 quat-diff --tolerance-rad 0 --tolerance-m 0 db.csv db.csv
grep -q '^within tolerance' last.out || fail "within tolerance not reported"
quat-diff --tolerance-rad 0 - db.csv <db.csv >pipe.out || fail "A from stdin"
cat db.csv | quat-diff --tolerance-rad 0 db.csv - >pipe.out || fail "B from a pipe"
make-synthetic slerp --count 5 --angle-max 36 --rate 100 | quat-diff --tolerance-rad 0 - db.csv \
  >pipe.out || fail "make-synthetic | quat-diff"

# --- a known difference: neighbouring goals are 9 degrees = pi/20 apart at the end ------------
expect_status 0 quat-diff --json t27.csv t36.csv
cp last.out nine.json
json_check nine.json 'abs(j["orientation_rad"]["final"] - math.pi / 20) < 1e-12'
json_check nine.json 'abs(j["orientation_rad"]["max"] - math.pi / 20) < 1e-12'
json_check nine.json 'abs(j["orientation_deg"]["max"] - 9) < 1e-10'
json_check nine.json 'j["orientation_rad"]["t_at_max"] == 2.0 and j["samples"] == 201'
json_check nine.json 'j["position_m"]["max"] == 0 and j["within_tolerance"] is None'
# Exit status against tolerances: 0 within, 1 beyond (both limits count).
expect_status 1 quat-diff --tolerance-rad 0.15 t27.csv t36.csv
grep -q '^BEYOND tolerance' last.out || fail "beyond tolerance not reported"
expect_status 0 quat-diff --tolerance-rad 0.16 t27.csv t36.csv
expect_status 0 quat-diff --tolerance-m 0 t27.csv t36.csv
make-synthetic slerp --rate 100 --truth 36 --translation 0,0,0.01 -o p36.csv
expect_status 1 quat-diff --tolerance-rad 1 --tolerance-m 0.005 p36.csv t36.csv
expect_status 0 quat-diff --tolerance-rad 1 --tolerance-m 0.02 p36.csv t36.csv

# --- per demo, and --demo ----------------------------------------------------------------------
expect_status 0 quat-diff --demo demo_03 --tolerance-rad 1e-12 t27.csv db.csv
expect_status 1 quat-diff --demo demo_02 --tolerance-rad 1e-12 t27.csv db.csv
expect_status 2 quat-diff t27.csv db.csv
expect_err_match '^quat-diff: error: db.csv: holds 5 demos and t27.csv one: .*--demo'
expect_status 2 quat-diff --demo demo_99 t27.csv db.csv
expect_err_match "^quat-diff: error: db.csv: no demo 'demo_99'"

# --- other time stamps: B interpolated onto A's ------------------------------------------------
make-synthetic slerp --rate 1000 --truth 27 -o t27fine.csv
expect_status 0 quat-diff --json t27.csv t27fine.csv
json_check last.out 'j["interpolated"] is True and j["samples"] == 201'
json_check last.out 'j["orientation_rad"]["max"] < 1e-5'
# Coverage: a 1 s movement does not cover 2 s, unless asked for the overlap.
make-synthetic slerp --rate 100 --duration 1 --truth 27 -o short.csv
expect_status 2 quat-diff t27.csv short.csv
expect_err_match '^quat-diff: error: short.csv: .*does not cover .*--overlap'
expect_status 0 quat-diff --overlap --json t27.csv short.csv
json_check last.out 'j["samples"] == 101'

# --- --per-sample ------------------------------------------------------------------------------
expect_status 0 quat-diff --per-sample ps.csv t27.csv t36.csv
[ "$(awk '!/^#/ {print; exit}' ps.csv)" = t,d_rad,d_m ] || fail "--per-sample header"
[ "$(grep -vc '^#' ps.csv)" -eq 202 ] || fail "--per-sample: expected 201 rows and a header"
python3 - ps.csv <<'EOF' || fail "--per-sample values"
import csv, math, sys
rows = [r for r in csv.DictReader(l for l in open(sys.argv[1]) if not l.startswith("#"))]
assert float(rows[0]["d_rad"]) < 1e-15 and abs(float(rows[-1]["d_rad"]) - math.pi / 20) < 1e-12
assert all(float(r["d_m"]) == 0 for r in rows)
EOF
expect_status 0 quat-diff --per-sample ps5.csv db.csv db.csv
[ "$(awk '!/^#/ {print; exit}' ps5.csv)" = demo,t,d_rad,d_m ] || fail "--per-sample demo column"
expect_status 0 quat-diff --per-sample - t27.csv t36.csv
! grep -q '^orientation' last.out || fail "--per-sample - mixed the summary into the series"
[ "$(grep -vc '^#' last.out)" -eq 202 ] || fail "--per-sample - rows"

# --- trouble: exit 2, one line naming the file, no output file left ----------------------------
expect_status 2 quat-diff --per-sample err.csv t27.csv missing.csv
expect_err_match '^quat-diff: error: .*missing.csv'
[ ! -e err.csv ] || fail "--per-sample file written on an error"
printf 't,px\n0,1\n' >broken.csv
printf 't,qw\n0,1\n' >missing_columns.csv
expect_status 2 quat-diff t27.csv broken.csv
expect_err_match '^quat-diff: error: broken.csv'
expect_status 2 quat-diff t27.csv
expect_err_match '^quat-diff: error: '
# With A on stdin the file B is read first (it is parsed while the pipe's producer works), so its
# error is the one reported when both are bad; with B on stdin, A comes first as given.
expect_status 2 quat-diff - broken.csv <missing_columns.csv
expect_err_match '^quat-diff: error: broken.csv'
expect_status 2 quat-diff broken.csv - <missing_columns.csv
expect_err_match '^quat-diff: error: broken.csv'
expect_status 2 quat-diff - - <t27.csv
expect_err_match '^quat-diff: error: A and B cannot both be stdin'
expect_status 2 quat-diff --tolerance-rad -1 t27.csv t36.csv
expect_err_match '^quat-diff: error: .*tolerance-rad'
expect_status 0 quat-diff --help
grep -q -- --per-sample last.out || fail "--help lacks --per-sample"
if ls -a | grep -q '\.tmp\.'; then fail "temporary files left behind"; fi
echo "quat_diff: ok"

# --- --position-scale (both sides) and --position-scale-b (B's side instead) ------------------
# p36cm.csv: p36.csv with positions and linear derivatives in centimetres.
python3 - p36.csv p36cm.csv <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
head = [r for r in rows if not r[0].startswith("#")][0]
linear = {i for i, name in enumerate(head) if name[:1] in "pva" and name[1:] in ("x", "y", "z")}
with open(sys.argv[2], "w", newline="") as out:
    w = csv.writer(out)
    for r in rows:
        if r[0].startswith("#") or r == head:
            w.writerow(r)
        else:
            w.writerow([repr(float(v) * 100) if i in linear else v for i, v in enumerate(r)])
PY
expect_status 0 quat-diff --json p36.csv t36.csv
json_check last.out 'abs(j["position_m"]["max"] - 0.01) < 1e-12 and "position_scale" not in j'
# Both sides in centimetres: the distance in metres is the same as the files' in metres.
expect_status 0 quat-diff --json --position-scale 0.01 p36cm.csv p36cm.csv
json_check last.out 'j["position_m"]["max"] == 0'
expect_status 0 quat-diff --json --position-scale 0.01 p36cm.csv t36.csv --position-scale-b 1
cp last.out scaled.json
json_check scaled.json 'abs(j["position_m"]["max"] - 0.01) < 1e-12'
json_check scaled.json 'j["position_scale"] == {"a": 0.01, "b": 1}'
# Only B scaled: A in metres against B in centimetres.
expect_status 0 quat-diff --json p36.csv p36cm.csv --position-scale-b 0.01
json_check last.out 'j["position_m"]["max"] < 1e-12'
# Unscaled, the centimetre file is 100 times as far: 100 x 0.01 m - 0.01 m at the end.
expect_status 0 quat-diff --json p36.csv p36cm.csv
json_check last.out 'abs(j["position_m"]["max"] - 0.99) < 1e-9'
expect_status 2 quat-diff --position-scale 0 p36.csv t36.csv
expect_status 2 quat-diff --position-scale-b -1 p36.csv t36.csv
