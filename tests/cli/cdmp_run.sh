# cdmp-run: by path and by pipe, the round trip "fit, write, read, run gives identical numbers",
# formats, many DMPs, overrides, and bad DMP files (one-line error with the JSON pointer, exit 1,
# no output file, an existing one untouched).
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

# check EXPR MESSAGE queues a numeric check; numeric_checks.py runs them all at the end.
check() { printf '%s\t%s\n' "$1" "$2" >>checks.txt; }

make-synthetic slerp --count 1 --angle-min 90 --angle-max 90 --rate 1000 \
  --translation 0.3,0,0 -o demo.csv
cdmp-fit demo.csv -o dmp.json

# Round trip: the DMP fitted in memory and piped on, and the one written to a file and read
# back, run to the same bytes; two runs of the same file too.
cdmp-fit demo.csv | cdmp-run - --no-provenance >piped.csv
expect_status 0 cdmp-run dmp.json --no-provenance -o run1.csv
[ ! -s last.out ] || fail "cdmp-run -o wrote to stdout"
cdmp-run dmp.json --no-provenance -o run2.csv
cdmp-run - --no-provenance <dmp.json >stdin.csv
cmp run1.csv run2.csv || fail "two runs of one DMP file differ"
cmp run1.csv piped.csv || fail "fit-write-read-run differs from fit-run through a pipe"
cmp run1.csv stdin.csv || fail "run by path and from stdin differ"
cdmp-run dmp.json --integrator rk4 --no-provenance -o rk4a.csv
cdmp-run dmp.json --integrator rk4 --no-provenance -o rk4b.csv
cmp rk4a.csv rk4b.csv || fail "two rk4 runs differ"
cmp -s rk4a.csv run1.csv && fail "--integrator rk4 changed nothing"

# The output: samples at 0, dt, ..., tau; provenance comments; unit quaternions (1e-12).
cdmp-run dmp.json --dt 0.002 -o dt2.csv
head -2 dt2.csv | grep -q '^# cdmp-run ' || fail "no provenance comment"
grep -q '^# command: cdmp-run dmp.json --dt 0.002' dt2.csv || fail "no command line comment"
check 'len(rows("dt2.csv")) == 1001 and rows("dt2.csv")[-1]["t"] == 2.0' \
  "dt 0.002 over tau = 2 s is not 1001 samples ending at 2"
check 'max(abs(math.sqrt(sum(x * x for x in quat(r))) - 1) for r in rows("run1.csv")) <= 1e-12' \
  "an output quaternion is not unit to 1e-12"
cdmp-run dmp.json --no-derivatives -o poses.csv
sed -n '/^[^#]/{p;q}' poses.csv | grep -Eq '^(demo,)?t,px,py,pz,qw,qx,qy,qz(,s0)?$' ||
  fail "--no-derivatives still writes derivatives"

# HDF5 by name or --format; the same numbers as CSV.
cdmp-run dmp.json -o run.h5
cdmp-run dmp.json --format hdf5 -o run_h5_named.dat
head -c 8 run.h5 | od -c | grep -q 'H   D   F' || fail "-o run.h5 is not HDF5"
head -c 8 run_h5_named.dat | od -c | grep -q 'H   D   F' || fail "--format hdf5 is not HDF5"
quat-diff run1.csv run.h5 --tolerance-rad 0 --tolerance-m 0 >/dev/null ||
  fail "HDF5 and CSV outputs differ"

# Many DMPs: all by default (names and queries kept), or those named by --demo.
make-synthetic slerp --count 3 --angle-min 30 --angle-max 90 --duration 1 --rate 200 -o db.csv
cdmp-fit db.csv -o db.json
cdmp-run db.json --dt 0.005 -o all.csv
check 'sorted(set(r["demo"] for r in rows("all.csv"))) == ["demo_00", "demo_01", "demo_02"]' \
  "not every DMP was run"
check 'sorted(set((r["demo"], r["s0"]) for r in rows("all.csv"))) == [("demo_00", 30.0), ("demo_01", 60.0), ("demo_02", 90.0)]' \
  "queries lost"
cdmp-run db.json --dt 0.005 --demo demo_01 -o one.csv
check 'set(r["demo"] for r in rows("one.csv")) == {"demo_01"}' "--demo demo_01"
cdmp-run db.json --dt 0.005 -o all.h5
quat-diff all.csv all.h5 --tolerance-rad 0 --tolerance-m 0 >/dev/null || fail "HDF5 database"
# Each DMP reproduces its demo (the database rollout is no mix-up of names).
quat-diff db.csv all.csv --tolerance-rad 2e-3 --tolerance-m 1e-3 >/dev/null ||
  fail "a DMP of the database misses its demo"

# Overrides. A new goal 30 degrees from the demonstrated one (rotated about the world z axis):
# the rollout converges to it (<= 1e-6 rad, <= 1e-6 m) without flipping hemisphere.
# goal = (cos 15 deg, 0, 0, sin 15 deg) * (last sample), the Hamilton product written out.
goal=$(awk -F, '/^demo,/ { for (i = 1; i <= NF; i++) col[$i] = i; next }
  !/^#/ { w = $col["qw"]; x = $col["qx"]; y = $col["qy"]; z = $col["qz"] }
  END { c = cos(atan2(0, -1) / 12); s = sin(atan2(0, -1) / 12)
        printf "%.17g,%.17g,%.17g,%.17g", c*w - s*z, c*x - s*y, c*y + s*x, c*z + s*w }' demo.csv)
cdmp-run dmp.json --goal-orientation "$goal" --goal-position 0.1,0.2,0.3 --until-converged \
  --no-derivatives -o goal.csv
check "abs(dist(quat(rows('demo.csv')[-1]), ($goal)) - math.pi / 6) < 1e-12" \
  "the new goal is not 30 degrees from the demonstrated one"
check "dist(quat(rows('goal.csv')[-1]), ($goal)) <= 1e-6" \
  "the rollout does not converge to the new goal orientation"
check 'max(abs(rows("goal.csv")[-1][k] - v) for k, v in (("px", 0.1), ("py", 0.2), ("pz", 0.3))) <= 1e-6' \
  "the rollout does not converge to the new goal position"
check 'rows("goal.csv")[-1]["t"] > 2.0' "--until-converged stopped at tau"
check 'min(sum(a * b for a, b in zip(quat(r), quat(s))) for r, s in zip(rows("goal.csv"), rows("goal.csv")[1:])) > 0' \
  "the rollout flips hemisphere"
# A new start is the first sample.
cdmp-run dmp.json --start-position 1,2,3 --start-orientation 0,1,0,0 -o start.csv
check '[rows("start.csv")[0][k] for k in ("px", "py", "pz", "qw", "qx", "qy", "qz")] == [1, 2, 3, 0, 1, 0, 0]' \
  "--start-position/--start-orientation are not the first sample"
# A new tau stretches the motion: at 2 tau, every other sample matches the run at tau (1e-3 rad).
cdmp-run dmp.json --tau 4 --dt 0.001 --no-derivatives -o slow.csv
check 'max(dist(quat(a), quat(b)) for a, b in zip(rows("run1.csv"), rows("slow.csv")[::2])) <= 1e-3' \
  "--tau 4 is not the motion stretched in time"
check 'len(rows("slow.csv")) == 4001 and rows("slow.csv")[-1]["t"] == 4.0' "--tau 4 does not end at 4 s"
cdmp-run dmp.json --duration 3 --dt 0.01 -o long.csv
check 'rows("long.csv")[-1]["t"] == 3.0' "--duration 3 does not end at 3 s"

# Bad DMP files: one line with the file and JSON pointer, exit 1, no output, existing kept.
cdmp-run dmp.json --dt 0.01 -o good.csv
python3 - <<'EOF'
import copy, json
good = json.load(open("dmp.json"))
def edited(name, edit):
    d = copy.deepcopy(good)
    edit(d)
    json.dump(d, open(name + ".json", "w"))
edited("missing", lambda d: d["dmps"][0].pop("tau"))
edited("extra", lambda d: d["dmps"][0].update(colour="red"))
edited("shape", lambda d: d["dmps"][0]["weights_o"].__setitem__(3, [1.0, 2.0]))
edited("newer", lambda d: d.update(version=2))
EOF
printf '{"format": "cdmp-dmp", "version": 1, "dmps": [' >truncated.json
check_bad() {  # check_bad NAME REGEX
  rm -f out.csv
  expect_status 1 cdmp-run "$1.json" -o out.csv
  expect_err_match "^cdmp-run: error: $1\\.json:$2"
  [ ! -e out.csv ] || fail "$1.json: an output file was left behind"
  ls | grep -q '^out\.csv.' && fail "$1.json: a temporary file was left behind"
  cp good.csv kept.csv
  expect_status 1 cdmp-run "$1.json" -o kept.csv
  cmp kept.csv good.csv || fail "$1.json: the existing output file was changed"
}
check_bad missing '/dmps/0: missing key "tau"'
check_bad extra '/dmps/0/colour: unknown key'
check_bad shape '/dmps/0/weights_o/3: expected an array of 3 numbers'
check_bad newer '/version: version 2 is newer'
check_bad truncated '1: invalid JSON'
expect_status 1 cdmp-run - <missing.json
expect_err_match '^cdmp-run: error: <stdin>:/dmps/0: missing key "tau"'

# Usage errors: exit 2, one line, no output.
for bad in "--goal-position 1,2" "--goal-position 1,2,x" "--goal-orientation 0,0,0,0" \
  "--start-orientation 1,0,0" "--tau 0" "--dt -1" "--integrator midpoint" "--demo nope" \
  "--format xml" "--bogus"; do
  # shellcheck disable=SC2086
  expect_status 2 cdmp-run dmp.json $bad -o usage.csv
  [ "$(wc -l <last.err)" -eq 1 ] || fail "$bad: more than one line on stderr"
  [ ! -e usage.csv ] || fail "$bad: usage error left an output file"
done
expect_status 2 cdmp-run db.json --demo nope
expect_err_match "nope.*demo_00"
expect_status 0 cdmp-run --help
grep -q -- '--until-converged' last.out || fail "--help lacks --until-converged"
python3 "$CDMP_SOURCE_DIR/tests/cli/numeric_checks.py" checks.txt || fail "numeric checks"
echo "cdmp-run: all checks passed"
