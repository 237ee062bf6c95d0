# Time (issue 13, item 4): --time-unit s|ms|us|ns divides the time stamps on reading; stamps
# that do not look like seconds (over an hour, a median step under 10 us or over 10 s) are an
# error suggesting the unit unless --time-unit is given; time need not start at 0 (quat-diff
# compares on time from each file's first sample); --rate HZ for a CSV without a t column.
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

make-synthetic slerp --count 1 --angle-min 90 --angle-max 90 --rate 100 \
  --translation 0.3,0,0 --no-derivatives --no-provenance -o demo.csv

# retimed IN OUT EXPR: IN with its t column replaced by the Python expression EXPR of t (a
# float in seconds) and j (the sample's index); EXPR may give an int or a str, written as is.
# An EXPR of None drops the column.
retimed() {
  python3 - "$@" <<'PY'
import csv, sys
from fractions import Fraction
src, dst, expr = sys.argv[1:4]
rows = list(csv.reader(open(src)))
k = rows[0].index("t")
out = []
for j, row in enumerate(rows):
    if j == 0:
        value = None if expr == "None" else "t"
    else:
        value = eval(expr, {"Fraction": Fraction}, {"t": row[k], "j": j - 1})
    if value is None:
        row = row[:k] + row[k + 1:]
    else:
        row[k] = str(value)
    out.append(row)
csv.writer(open(dst, "w", newline=""), lineterminator="\n").writerows(out)
PY
}

cdmp-fit --no-provenance demo.csv -o demo.json

# Nanoseconds as ROS writes them (1702000000123456789), and the same stamps in seconds.
retimed demo.csv ns.csv '1702000000123456789 + round(Fraction(t) * 10**9)'
retimed demo.csv s.csv '"%d.%09d" % divmod(1702000000123456789 + round(Fraction(t) * 10**9), 10**9)'
expect_status 1 cdmp-fit ns.csv -o /dev/null
expect_err_match "^cdmp-fit: error: ns\.csv(:2: demo '[^']*')?: the time stamps span 2e\+09 s, more than an hour; .*--time-unit ns"
expect_status 2 quat-diff ns.csv demo.csv
expect_err_match "^quat-diff: error: ns\.csv:2: demo 'demo_00': .*--time-unit ns"
expect_status 0 cdmp-fit --no-provenance --time-unit ns ns.csv -o ns.json
expect_status 0 cdmp-fit --no-provenance s.csv -o s.json
cdmp-run --no-provenance ns.json --dt 0.001 -o ns.rollout.csv
cdmp-run --no-provenance s.json --dt 0.001 -o s.rollout.csv
# Stamps near 1.7e9 s are held to a double's step there, 0.24 us (256 ns for the integer
# nanoseconds): 2e-5 of the 10 ms step, which the derivatives and the fit feel as some 1e-5 rad.
# The two files round differently, so the DMPs agree to that, not bit for bit.
expect_status 0 quat-diff ns.rollout.csv s.rollout.csv --tolerance-rad 5e-5 --tolerance-m 1e-5
cdmp-run --no-provenance demo.json --dt 0.001 -o demo.rollout.csv
expect_status 0 quat-diff ns.rollout.csv demo.rollout.csv --tolerance-rad 5e-5 --tolerance-m 1e-5
expect_status 0 quat-diff --time-unit ns ns.csv ns.csv --tolerance-rad 0 --tolerance-m 0

# Microseconds: of the units under which the stamps look like seconds (ms: a 2000 s movement
# sampled every 10 s; us: 2 s every 10 ms), the message names the one nearer a 10 ms step.
retimed demo.csv us.csv 'round(Fraction(t) * 10**6)'
expect_status 1 cdmp-fit us.csv -o /dev/null
expect_err_match "^cdmp-fit: error: us\.csv(:2: demo '[^']*')?: the time stamps span 2e\+06 s, more than an hour; .*--time-unit us "
expect_status 0 cdmp-fit --no-provenance --time-unit us us.csv -o us.json
# Integer microseconds divided by 1e6 are the correctly rounded seconds, as the CSV's own.
cmp -s us.json demo.json || fail "--time-unit us: another DMP than the file in seconds"
# --time-unit s takes the stamps as seconds, unchecked.
expect_status 0 cdmp-fit --no-provenance --time-unit s us.csv -o /dev/null
# A median step under 10 us.
retimed demo.csv fast.csv 'repr(float(Fraction(t) / 10**5))'
expect_status 1 cdmp-fit fast.csv -o /dev/null
expect_err_match "^cdmp-fit: error: fast\.csv(:2: demo '[^']*')?: the median time step is 1e-07 s, under 10 us; .*--rate HZ"

# A recording that starts at t0 = 1000 s through the README's pipeline.
retimed demo.csv late.csv 'repr(1000 + float(t))'
cdmp-fit late.csv | cdmp-run - --dt 0.001 |
  quat-diff - late.csv --tolerance-rad 1e-3 --tolerance-m 5e-4 >pipe.txt ||
  { cat pipe.txt >&2; fail "the pipeline on a recording starting at 1000 s failed"; }
cdmp-fit --no-provenance late.csv -o late.json
cdmp-run --no-provenance late.json --dt 0.001 -o late.rollout.csv
expect_status 0 quat-diff demo.rollout.csv late.rollout.csv --tolerance-rad 1e-7 --tolerance-m 1e-7
# --absolute-time compares the stamps as they are: the rollout (from 0) does not cover late.csv.
expect_status 2 quat-diff --absolute-time late.csv late.rollout.csv
expect_status 0 quat-diff --absolute-time late.csv late.csv --tolerance-rad 0 --tolerance-m 0

# --rate for a file without time stamps: the same DMP as the file's own stamps j / 100 s.
retimed demo.csv notime.csv 'None'
head -n 1 notime.csv | grep -qv '\bt\b' || fail "the t column was not dropped"
retimed demo.csv grid.csv 'repr(j / 100)'
expect_status 1 cdmp-fit notime.csv -o /dev/null
expect_err_match "missing column t"
expect_status 0 cdmp-fit --no-provenance --rate 100 notime.csv -o rate.json
expect_status 0 cdmp-fit --no-provenance grid.csv -o grid.json
cmp -s rate.json grid.json || fail "--rate 100 differs from time stamps j / 100"
expect_status 0 quat-diff --rate 100 notime.csv notime.csv --tolerance-rad 0 --tolerance-m 0
# A time column and --rate, or --rate and --time-unit: usage errors.
expect_status 2 cdmp-fit --rate 100 demo.csv -o /dev/null
expect_err_match "^cdmp-fit: error: --rate is for files without time stamps; demo\.csv:1 has a time column 't'"
expect_status 2 cdmp-fit --rate 100 --time-unit ms notime.csv -o /dev/null
expect_status 2 cdmp-fit --rate 0 notime.csv -o /dev/null
make-synthetic slerp --count 2 -o db.h5
expect_status 2 lwr-generalize --rate 100 db.h5 --query 10 -o /dev/null
expect_err_match "--rate is for files without time stamps; the demos of db\.h5 have them"
# A file written by cdmp's tools (its first line "# cdmp-run VERSION") is in seconds: --time-unit
# is for the other inputs, as when a rollout is compared with a recording in nanoseconds.
cdmp-run ns.json --dt 0.001 -o ns.prov.csv
expect_status 0 quat-diff --time-unit ns ns.prov.csv ns.csv --tolerance-rad 1e-3 --tolerance-m 5e-4
cdmp-run ns.json --dt 0.001 | quat-diff --time-unit ns - ns.csv --tolerance-rad 1e-3 --tolerance-m 5e-4 >prov.txt ||
  { cat prov.txt >&2; fail "a cdmp-run rollout on stdin against a recording in ns"; }
# Without that line the file is not known as cdmp's: its seconds divided by 1e9 step by 1e-12 s,
# an error naming the file, not a movement a billion times too fast.
expect_status 2 quat-diff --time-unit ns ns.rollout.csv ns.csv
expect_err_match "^quat-diff: error: ns\.rollout\.csv.*: with --time-unit ns the median time step is 1e-12 s, under 10 us: these time stamps are not in ns"
expect_status 1 cdmp-fit --time-unit us demo.csv -o bad.json
expect_err_match "with --time-unit us the median time step is 1e-08 s"
[ ! -e bad.json ] || fail "an output was left after the time unit error"
echo "time_units: ok"
