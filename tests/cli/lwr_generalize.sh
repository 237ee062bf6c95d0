# lwr-generalize: the design's session by path and by pipe, many queries in one call, the
# trajectory output, leave-one-out, and the errors a user can make (one line, exit status, no
# output file).
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

make-synthetic slerp --count 11 -o db.h5
make-synthetic slerp --count 11 -o db.csv --query-table table.csv
# The same CSV without its query column s0 (the last one): queries then come from the table.
awk -F, -v OFS=, '/^#/ { print; next } { NF = NF - 1; print }' db.csv >db_noq.csv
make-synthetic slerp --count 11 --truth 40.5 --rate 1000 -o truth.csv

# The session of the design: generalize, run, compare with the exact answer (Eq. 9, rad).
expect_status 0 lwr-generalize db.h5 --query 40.5 -o new.json
expect_err_match '^lwr-generalize: bandwidth 18 \(default: 2 x median query spacing 9\)$'
[ ! -s last.out ] || fail "-o wrote to stdout"
expect_status 0 cdmp-run new.json --dt 0.001 -o new.csv
expect_status 0 quat-diff new.csv truth.csv --tolerance-rad 1e-3

# By pipe: database on stdin, DMP file on stdout, straight into cdmp-run and quat-diff.
lwr-generalize - --query 40.5 --quiet --no-provenance <db.h5 | cdmp-run - --dt 0.001 |
  quat-diff - truth.csv --tolerance-rad 1e-3 >pipe.out || fail "pipeline failed"

# The same from a CSV database with a separate query table.
expect_status 0 lwr-generalize db_noq.csv --query-table table.csv --query 40.5 --quiet \
  --no-provenance -o from_csv.json
lwr-generalize db.h5 --query 40.5 --quiet --no-provenance -o from_h5.json
cmp -s from_csv.json from_h5.json || fail "CSV + query table and HDF5 databases differ"

# Many queries in one call, with names; the trajectory file holds every rollout.
printf 'name,angle\nlow,13.5\nhigh,76.5\n' >queries.csv
expect_status 0 lwr-generalize db.h5 --queries queries.csv --local-model linear \
  --trajectory rollouts.csv -o many.json --quiet
grep -q '"name": "low"' many.json || fail "query name 'low' missing"
grep -q '"name": "high"' many.json || fail "query name 'high' missing"
grep -q '^low,' rollouts.csv && grep -q '^high,' rollouts.csv ||
  fail "rollouts.csv lacks the named rollouts"
make-synthetic slerp --count 11 --truth 76.5 --rate 1000 -o truth_high.csv
expect_status 0 cdmp-run many.json --demo high --dt 0.001 -o high.csv
expect_status 0 quat-diff high.csv truth_high.csv --tolerance-rad 1e-3

# --difference-vectors: per query the r_ij of Eq. 19 of every demo in the kernel to the nearest
# demo's DMP and r(x) of Eq. 21 at the servo samples (half-angle logs). "low" (13.5 deg, bandwidth
# 18) sees the demos at 0, 9, 18 and 27 deg; the nearest is the one at 9 (first on the tie).
expect_status 0 lwr-generalize db.h5 --queries queries.csv --difference-vectors dv.csv \
  --no-provenance -o dv.json --quiet
lwr-generalize db.h5 --queries queries.csv --no-provenance -o plain.json --quiet
cmp -s dv.json plain.json || fail "--difference-vectors changed the DMP file"
[ "$(sed -n 1p dv.csv)" = "query,nearest,kind,name,t,phase,qlog_x,qlog_y,qlog_z" ] ||
  fail "dv.csv: unexpected header '$(sed -n 1p dv.csv)'"
[ "$(awk -F, '$1 == "low" && $3 == "demo" { print $4 }' dv.csv | sort -u | tr '\n' ' ')" = \
  "demo_00 demo_01 demo_02 demo_03 " ] || fail "dv.csv: not the demos in the kernel of 'low'"
[ "$(awk -F, '$1 == "low" { print $2 }' dv.csv | sort -u)" = demo_01 ] ||
  fail "dv.csv: the nearest demo of 'low' is not demo_01"
[ "$(awk -F, '$1 == "low" && $3 == "model"' dv.csv | wc -l)" -eq 2001 ] ||
  fail "dv.csv: r(x) of 'low' is not at the 2001 servo samples of 2 s"
# At the end each demo is half its angle from the nearest demo (to the fit error): 9 deg apart
# per demo, 0.0785 rad of half-angle.
awk -F, '$1 == "low" && $3 == "demo" { last[$4] = sqrt($7 * $7 + $8 * $8 + $9 * $9) }
  END { want["demo_00"] = 1; want["demo_01"] = 0; want["demo_02"] = 1; want["demo_03"] = 2
        for (d in want) { e = last[d] - want[d] * 9 * 3.14159265358979 / 360
          if (e < 0) e = -e; if (e > 1e-3) { print d, last[d]; bad = 1 } }
        exit bad }' dv.csv || fail "dv.csv: difference vectors at the end are not half the angles"
for both in --difference-vectors --trajectory; do
  expect_status 2 lwr-generalize db.h5 --query 40.5 $both -
  expect_err_match "^lwr-generalize: error: $both - and the DMP file cannot both go to stdout"
done
for bad in "--method naive" "--leave-one-out"; do
  # shellcheck disable=SC2086 # two words on purpose
  expect_status 2 lwr-generalize db.h5 --query 40.5 $bad --difference-vectors none.csv -o none.json
  expect_err_match '^lwr-generalize: error: .*--difference-vectors'
  [ ! -e none.csv ] && [ ! -e none.json ] || fail "$bad --difference-vectors left a file"
done

# The naive method, the literal median, a given and an automatic bandwidth all run.
expect_status 0 lwr-generalize db.h5 --query 40.5 --method naive --mean median -o naive.json
expect_status 0 lwr-generalize db.h5 --query 40.5 --bandwidth 13.5 -o given.json
expect_err_match 'bandwidth 13.5 \(given\)'
expect_status 0 lwr-generalize db.h5 --query 40.5 --bandwidth auto --local-model linear -o auto.json
expect_err_match 'bandwidth [0-9.]+ \(auto: leave-one-out'

# Leave-one-out: a CSV row per demo, the interior ones generalized.
expect_status 0 lwr-generalize db.h5 --leave-one-out --bandwidth 27 --local-model linear -o loo.csv
[ "$(head -1 loo.csv)" = "demo,s0,ok,max_orientation_rad,max_position_m,nearest,nearest_max_orientation_rad,nearest_max_position_m,error" ] ||
  fail "leave-one-out header: $(head -1 loo.csv)"
[ "$(grep -c '^demo_' loo.csv)" -eq 11 ] || fail "leave-one-out has not 11 rows"
awk -F, 'NR > 2 && NR < 12 && ($3 != 1 || $4 > 2e-3) { bad = 1 } END { exit bad }' loo.csv ||
  fail "interior leave-one-out errors too large: $(cat loo.csv)"

# Errors: one line saying what to change, exit 1 (work failed) or 2 (usage), no output file.
expect_status 1 lwr-generalize db.h5 --query 500 -o bad.json
expect_err_match 'no demo lies within the bandwidth 18 of query 500: use a larger --bandwidth'
[ ! -e bad.json ] || fail "an output file was left after an error"
expect_status 1 lwr-generalize db.h5 --query 35,10 -o bad.json
expect_err_match 'query 35,10 has 2 dimensions but the database.s queries have 1'
expect_status 1 lwr-generalize db.h5 --query 38 --local-model linear --bandwidth 3 -o bad.json
expect_err_match 'needs at least 2 demos inside the kernel, found 1'
expect_status 2 lwr-generalize db.h5 --query abc -o bad.json
expect_err_match "'abc' is not a finite number"
expect_status 2 lwr-generalize db.h5 -o bad.json
expect_err_match 'give --query, --queries FILE or --leave-one-out'
expect_status 2 lwr-generalize db.h5 --query 40.5 --method other -o bad.json
[ ! -e bad.json ] || fail "an output file was left after an error"
printf 'angle\n40.5\n1e999\n' >badq.csv
expect_status 1 lwr-generalize db.h5 --queries badq.csv -o bad.json
expect_err_match 'badq.csv:3: column angle: 1e999 is out of the range of a double'
# A CSV database without queries.
expect_status 1 lwr-generalize db_noq.csv --query 40.5 -o bad.json
expect_err_match 'has no query'
[ ! -e bad.json ] || fail "an output file was left after an error"

# The man page is checked with all others in tests/cli/man.sh.
echo "lwr-generalize: all checks passed"
