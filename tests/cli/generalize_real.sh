# lwr-generalize on data like real recordings (issue 15): no refusal where the mean on S^3
# exists (start orientations 2.1 rad apart: a note on stderr; --max-spread restores a limit),
# leave-one-out and --bandwidth auto on such data; start adaptation (--start-position,
# --start-orientation, the queries file's start columns, --loo-start recorded); the Gaussian
# process (--local-model gpr) with its goal's predictive std on stderr and in the provenance;
# the usage errors of the new options.
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

# Three valve demos 60 degrees apart: neighbours' start orientations lie up to 2.1 rad apart.
make-synthetic valve --angles=-60,0,60 --rate 100 --no-variation -o valve.h5

expect_status 0 lwr-generalize valve.h5 --query 45 -o mid.json
grep -Eq "^lwr-generalize: note: query 'query': the start or goal orientations averaged lie up to 2\.[01][0-9]* rad apart" last.err ||
  { cat last.err >&2; fail "no note of the large spread"; }
expect_status 1 lwr-generalize valve.h5 --query 45 --max-spread 1.5 -o limited.json
expect_err_match "rad apart, more than the limit 1\.5 \(--max-spread\)"
[ ! -e limited.json ] || fail "a refused query left an output"
expect_status 2 lwr-generalize valve.h5 --query 30 --max-spread 4 -o /dev/null

# Leave-one-out and the automatic bandwidth work on it (no demo refused).
expect_status 0 lwr-generalize valve.h5 --leave-one-out --bandwidth 130 -o loo.csv
awk -F, 'NR > 1 && $3 != 1 { bad = 1 } END { exit bad }' loo.csv ||
  { cat loo.csv >&2; fail "a demo was refused in leave-one-out"; }
expect_status 0 lwr-generalize valve.h5 --leave-one-out --bandwidth auto -o loo_auto.csv

# Start adaptation: the generalized DMP starts where asked and ends at the generalized goal.
expect_status 0 lwr-generalize valve.h5 --query 30 --quiet --no-provenance -o plain.json
expect_status 0 lwr-generalize valve.h5 --query 30 --quiet --no-provenance \
  --start-position 0.61,0.02,0.31 --start-orientation 0.6,0.8,0,0 -o started.json
cdmp-run plain.json --dt 0.01 --no-derivatives -o plain.csv
cdmp-run started.json --dt 0.01 --no-derivatives -o started.csv
# first and last poses: t,px,py,pz,qw,qx,qy,qz by name
pose() {
  awk -F, -v which="$2" '/^#/ { next } $1 == "demo" || $1 == "t" { for (i = 1; i <= NF; i++) c[$i] = i; next }
    { line = $c["px"] " " $c["py"] " " $c["pz"] " " $c["qw"] " " $c["qx"] " " $c["qy"] " " $c["qz"]; if (!first) first = line }
    END { print (which == "first" ? first : line) }' "$1"
}
read -r px py pz qw qx qy qz <<<"$(pose started.csv first)"
awk -v a="$px $py $pz $qw $qx $qy $qz" 'BEGIN { split(a, v, " "); split("0.61 0.02 0.31 0.6 0.8 0 0", w, " ");
  for (i = 1; i <= 7; i++) { d = v[i] - w[i]; if (d < 0) d = -d; if (d > 1e-9) exit 1 } }' ||
  fail "the adapted DMP starts at $px $py $pz $qw $qx $qy $qz"
# The end: the same pose within the re-fits' errors (2e-3 rad by Eq. 9, sign-invariant; 0.1 mm).
awk -v a="$(pose started.csv last)" -v b="$(pose plain.csv last)" 'BEGIN { split(a, v, " "); split(b, w, " ");
  p = 0; for (i = 1; i <= 3; i++) p += (v[i] - w[i]) ^ 2
  d = 0; for (i = 4; i <= 7; i++) d += v[i] * w[i]; if (d < 0) d = -d; if (d > 1) d = 1
  angle = 2 * atan2(sqrt(1 - d * d), d); exit !(sqrt(p) < 1e-4 && angle < 2e-3) }' ||
  fail "the adapted DMP does not end where the plain one does"
# The same start from the queries file's columns gives the same DMP.
printf 'name,angle,start_px,start_py,start_pz,start_qw,start_qx,start_qy,start_qz\nquery,30,0.61,0.02,0.31,0.6,0.8,0,0\n' >starts.csv
expect_status 0 lwr-generalize valve.h5 --queries starts.csv --quiet --no-provenance -o from_file.json
cmp -s from_file.json started.json || fail "the queries file's start columns give another DMP"
printf 'angle,start_px\n30,0.61\n' >half.csv
expect_status 1 lwr-generalize valve.h5 --queries half.csv -o /dev/null
expect_err_match "half\.csv: a start pose needs all of the columns start_px,start_py,start_pz"
printf 'angle,start_qw,start_qx,start_qy,start_qz\n30,0.5,0,0,0\n' >norm.csv
expect_status 1 lwr-generalize valve.h5 --queries norm.csv -o /dev/null
expect_err_match "norm\.csv:2: the start orientation \(0\.5,0,0,0\) is not a unit quaternion"

# Leave-one-out for each demo's own recorded start, with the timed errors and baselines.
expect_status 0 lwr-generalize valve.h5 --leave-one-out --loo-start recorded --loo-timed \
  --bandwidth 130 -o loo_start.csv
head -1 loo_start.csv | grep -q ',timed_rms_orientation_rad,.*,kernel_mean_timed_rms_orientation_rad,.*,mean_timed_max_position_m,own_path_timed_rms_orientation_rad,.*,own_path_timed_max_position_m,error$' ||
  fail "the --loo-timed columns are missing: $(head -1 loo_start.csv)"
[ "$(awk -F, 'NR > 1' loo_start.csv | wc -l)" -eq 3 ] || fail "leave-one-out rows"
# The recorded start is the default; the paper's generalized start gives other errors.
expect_status 0 lwr-generalize valve.h5 --leave-one-out --loo-timed --bandwidth 130 -o loo_default.csv
cmp -s loo_default.csv loo_start.csv || fail "leave-one-out by default is not --loo-start recorded"
expect_status 0 lwr-generalize valve.h5 --leave-one-out --loo-start generalized --loo-timed \
  --bandwidth 130 -o loo_paper.csv
cmp -s loo_paper.csv loo_start.csv && fail "--loo-start generalized changes nothing"

# The Gaussian process: the goal's predictive std on stderr and in the provenance.
expect_status 0 lwr-generalize valve.h5 --query 30 --local-model gpr -o gpr.json
grep -Eq "^lwr-generalize: query 'query': goal predictive std [0-9.e-]+ m, [0-9.e-]+ rad$" last.err ||
  { cat last.err >&2; fail "no goal std line"; }
grep -q '"goal_std_orientation_rad.query"' gpr.json || fail "no goal std in the provenance"
grep -q '"local_model": "gpr"' gpr.json || fail "local_model gpr not in the provenance"

# Usage errors.
expect_status 2 lwr-generalize valve.h5 --query 30 --start-position 1,2 -o /dev/null
expect_err_match "--start-position: expected 3 numbers"
expect_status 2 lwr-generalize valve.h5 --query 30 --loo-start recorded -o /dev/null
expect_err_match "--loo-start, --loo-timed and --loo-shape need --leave-one-out"
expect_status 2 lwr-generalize valve.h5 --leave-one-out --start-position 1,2,3 -o /dev/null
expect_err_match "with --leave-one-out each demo starts from its own recorded pose"
expect_status 2 lwr-generalize valve.h5 --query 30 --loo-start generalized -o /dev/null
expect_err_match "--loo-start, --loo-timed and --loo-shape need --leave-one-out"
echo "generalize_real: ok"
