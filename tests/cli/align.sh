# Time alignment by dynamic time warping in the tools: quat-diff --align dtw compares shape only
# (a re-timed copy of a movement matches it, the plain comparison does not), lwr-generalize
# --loo-shape adds the shape-only columns of leave-one-out, and the options' usage errors.
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

json_check() {
  python3 -c 'import json, math, sys; j = json.load(open(sys.argv[1])); sys.exit(0 if eval(sys.argv[2]) else 1)' \
    "$1" "$2" || { cat "$1" >&2; fail "JSON check failed: $2"; }
}

# A minimum-jerk rotation by 27 degrees with a 10 cm translation, 2 s at 100 Hz, and the same
# poses re-stamped at w(t) = t + 0.15 sin(pi t) (a monotone warp, w(0) = 0, w(2) = 2).
make-synthetic slerp --rate 100 --truth 27 --translation 0,0,0.1 -o a.csv
awk -F, -v OFS=, '/^#/ { next } $1 == "demo" { print "demo,t,px,py,pz,qw,qx,qy,qz"; next }
  { t = $2 + 0.15 * sin(3.141592653589793 * $2); print $1, t, $3, $4, $5, $6, $7, $8, $9 }' a.csv >b.csv

expect_status 0 quat-diff --json a.csv b.csv
cp last.out timed.json
json_check timed.json 'j["orientation_rad"]["max"] > 0.03 and "aligned" not in j'
expect_status 0 quat-diff --json --align dtw a.csv b.csv
cp last.out shape.json
json_check shape.json 'j["aligned"] == "dtw" and j["samples"] == 201'
# Aligned, only the interpolation between neighbouring samples is left: far below the timed error.
python3 -c 'import json, sys; t = json.load(open("timed.json")); s = json.load(open("shape.json"))
sys.exit(0 if s["orientation_rad"]["max"] < 0.05 * t["orientation_rad"]["max"] and
         s["position_m"]["max"] < 0.05 * t["position_m"]["max"] else 1)' ||
  fail "aligned errors not far below the timed ones"
expect_status 0 quat-diff --align dtw a.csv b.csv
grep -q 'B aligned to A by DTW: shape only' last.out || { cat last.out >&2; fail "text summary"; }
# --align-scale changes the distance, not the exact match of a copy with itself.
expect_status 0 quat-diff --align dtw --align-scale 0.01 --tolerance-rad 1e-7 --tolerance-m 1e-12 a.csv a.csv

# --- usage errors -------------------------------------------------------------------------------
for bad in 0 -1 abc; do
  expect_status 2 quat-diff --align dtw --align-scale "$bad" a.csv b.csv
  expect_err_match 'align-scale'
done
expect_status 2 quat-diff --align-scale 0.2 a.csv b.csv
expect_err_match -- '--align-scale needs --align dtw'
expect_status 2 quat-diff --align warp a.csv b.csv
expect_err_match -- '--align'
expect_status 2 quat-diff --align dtw --overlap a.csv b.csv
expect_err_match -- '--overlap does not apply'

# --- lwr-generalize --loo-shape -----------------------------------------------------------------
make-synthetic slerp --count 7 --angle-max 54 --rate 100 -o db.csv
expect_status 0 lwr-generalize db.csv --leave-one-out --loo-timed --loo-shape -q -o loo.csv
head -1 loo.csv | grep -q ',mean_timed_max_position_m,own_path_timed_rms_orientation_rad,.*,own_path_timed_max_position_m,shape_rms_orientation_rad,shape_rms_position_m,' ||
  { head -1 loo.csv >&2; fail "--loo-shape columns"; }
head -1 loo.csv | grep -q ',mean_shape_max_position_m,own_path_shape_rms_orientation_rad,.*,own_path_shape_max_position_m,error$' || fail "--loo-shape last columns"
# Every inner demo: a finite shape error no larger than its timed one (one shared timing here).
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
  $1 != "demo_00" && $1 != "demo_06" && !($c["shape_rms_orientation_rad"] + 0 <= $c["timed_rms_orientation_rad"] + 1e-4 &&
    $c["shape_rms_orientation_rad"] ~ /^[0-9.e-]+$/) { print; bad = 1 } END { exit bad }' loo.csv ||
  fail "a shape error that is not finite or exceeds the timed one"
expect_status 0 lwr-generalize db.csv --leave-one-out --loo-shape --align-scale 0.05 -q -o loo2.csv
expect_status 2 lwr-generalize db.csv --query 20 --loo-shape
expect_err_match -- '--loo-shape need --leave-one-out'
expect_status 2 lwr-generalize db.csv --leave-one-out --align-scale 0.05
expect_err_match -- '--align-scale needs'
expect_status 2 lwr-generalize db.csv --leave-one-out --loo-shape --align-scale 0
expect_err_match 'align-scale'

# --- lwr-generalize --align dtw -----------------------------------------------------------------
expect_status 0 lwr-generalize db.csv --query 20 --align dtw --align-scale 0.2 -q -o g.json
grep -q '"align": "dtw"' g.json || fail "--align dtw not in the provenance"
grep -q '"align_scale_m": 0.2' g.json || fail "--align-scale not in the provenance"
expect_status 0 cdmp-run g.json -o g.csv
expect_status 0 lwr-generalize db.csv --query 20 -q -o plain.json
grep -q '"align"' plain.json && fail "--align none written to the provenance"
expect_status 0 lwr-generalize db.csv --leave-one-out --align dtw --loo-timed -q -o loo3.csv
awk -F, 'NR > 1 && $3 != 1 { bad = 1 } END { exit bad }' loo3.csv || fail "--align dtw leave-one-out"
expect_status 2 lwr-generalize db.csv --query 20 --align dtw --align-scale -1
expect_err_match 'align-scale'
expect_status 2 lwr-generalize db.csv --query 20 --align sometimes
expect_err_match -- '--align'
expect_status 2 lwr-generalize db.csv --query 20 --align-scale 0.2
expect_err_match -- '--align-scale needs --align dtw or --loo-shape'
echo "align: ok"
