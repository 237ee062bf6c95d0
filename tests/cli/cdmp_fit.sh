# cdmp-fit: by path and by pipe, the accuracy pipeline of the DMP issue, options, residuals, and
# bad input (one-line error with the place, exit 1, no output file, an existing one untouched).
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

# check EXPR MESSAGE queues a numeric check; numeric_checks.py runs them all at the end.
check() { printf '%s\t%s\n' "$1" "$2" >>checks.txt; }

# The issue's synthetic demo: minimum-jerk SLERP, 2 s, 90 degrees about a tilted axis, 0.3 m,
# 1 kHz, with analytic derivatives.
make-synthetic slerp --count 1 --angle-min 90 --angle-max 90 --rate 1000 \
  --translation 0.3,0,0 -o demo.csv
# The same movement without recorded derivatives, so that they are estimated.
make-synthetic slerp --count 1 --angle-min 90 --angle-max 90 --rate 1000 \
  --translation 0.3,0,0 --no-derivatives -o demo_poses.csv

# By path, by stdin and by pipe: the same DMP file (provenance aside, which names the input).
expect_status 0 cdmp-fit demo.csv --no-provenance -o by_path.json
[ ! -s last.out ] || fail "cdmp-fit -o wrote to stdout"
expect_status 0 cdmp-fit - --no-provenance <demo.csv
cp last.out by_stdin.json
cat demo.csv | cdmp-fit --no-provenance >by_pipe.json
cmp by_path.json by_stdin.json || fail "cdmp-fit by path and from stdin differ"
cmp by_path.json by_pipe.json || fail "cdmp-fit by path and by pipe differ"

# Provenance: tool, version, command line; none with --no-provenance.
cdmp-fit demo.csv -N 30 -o prov.json
check 'doc("prov.json")["provenance"]["tool"] == "cdmp-fit"' "provenance names the tool"
check '"-N 30" in doc("prov.json")["provenance"]["command_line"]' "provenance has the command line"
check '"provenance" not in doc("by_path.json")' "--no-provenance kept provenance"

# The constants and their defaults are in the file: N, alpha_z, beta_z = alpha_z / 4, alpha_x.
check '[dmp("by_path.json")[k] for k in ("N", "alpha_z", "beta_z", "alpha_x")] == [50, 48, 12, 2]' \
  "default constants"
cdmp-fit demo.csv -N 12 --alpha-z 20 --alpha-x 3 -o constants.json
check '[dmp("constants.json")[k] for k in ("N", "alpha_z", "beta_z", "alpha_x")] == [12, 20, 5, 3]' \
  "beta_z does not default to alpha_z / 4"
cdmp-fit demo.csv --alpha-z 20 --beta-z 7 -o beta.json
check 'dmp("beta.json")["beta_z"] == 7' "--beta-z ignored"

# The issue's accuracy target through the documented pipeline: N = 50, dt = 1 ms, max
# orientation error <= 1e-3 rad and max position error <= 0.5 mm over [0, tau].
cdmp-fit demo.csv -N 50 | cdmp-run - --dt 0.001 |
  quat-diff - demo.csv --tolerance-rad 1e-3 --tolerance-m 5e-4 >pipe.txt ||
  { cat pipe.txt >&2; fail "fitted DMP misses the synthetic demo"; }
# With estimated derivatives (default smoothing) the same target holds.
cdmp-fit demo_poses.csv -N 50 | cdmp-run - --dt 0.001 |
  quat-diff - demo.csv --tolerance-rad 1e-3 --tolerance-m 5e-4 >pipe.txt ||
  { cat pipe.txt >&2; fail "DMP fitted with estimated derivatives misses the demo"; }
# --no-recorded-derivatives changes the fit of a demo with derivatives, not of one without.
cdmp-fit demo.csv --no-recorded-derivatives --no-provenance -o estimated.json
cdmp-fit demo_poses.csv --no-provenance -o poses.json
cmp -s estimated.json by_path.json && fail "--no-recorded-derivatives changed nothing"
cmp estimated.json poses.json || fail "--no-recorded-derivatives is not the poses-only fit"
# Smoothing options reach the fit of estimated derivatives.
cdmp-fit demo_poses.csv --no-smooth --no-provenance -o nosmooth.json
cdmp-fit demo_poses.csv --smooth 0 --no-provenance -o smooth0.json
cdmp-fit demo_poses.csv --smooth 0.2 --no-provenance -o smooth02.json
cmp nosmooth.json smooth0.json || fail "--smooth 0 is not --no-smooth"
# The default, --smooth auto, finds no noise in the clean synthetic poses: no smoothing.
cmp nosmooth.json poses.json || fail "--smooth auto smoothed clean poses"
cdmp-fit demo_poses.csv --smooth 0.05 --no-provenance -o smooth005.json
cmp -s smooth005.json poses.json && fail "--smooth 0.05 changed nothing"
cmp -s smooth02.json poses.json && fail "--smooth 0.2 changed nothing"
# Ridge shrinks the weights.
cdmp-fit demo.csv --ridge 0.1 --basis 50 -o ridge.json  # by_path.json has N = 50 (auto)
check 'sum(w * w for r in dmp("ridge.json")["weights_o"] for w in r) < sum(w * w for r in dmp("by_path.json")["weights_o"] for w in r)' \
  "--ridge did not shrink the weights"

# A database: every demo by default, --demo picks (in the order given), names and queries kept.
make-synthetic slerp --count 3 --angle-min 30 --angle-max 90 --duration 1 --rate 200 -o db.csv
cdmp-fit db.csv -o db.json
check '[(d["name"], d["query"]) for d in doc("db.json")["dmps"]] == [("demo_00", [30]), ("demo_01", [60]), ("demo_02", [90])]' \
  "database names and queries"
cdmp-fit db.csv --demo demo_02 --demo demo_00 -o two.json
check '[d["name"] for d in doc("two.json")["dmps"]] == ["demo_02", "demo_00"]' "--demo selection"
make-synthetic slerp --count 3 --angle-min 30 --angle-max 90 --duration 1 --rate 200 -o db.h5
cdmp-fit db.h5 --no-provenance -o db_h5.json
cdmp-fit db.csv --no-provenance -o db_csv.json
cmp db_h5.json db_csv.json || fail "HDF5 and CSV inputs give different DMPs"
# --jobs: the same file for any number of threads, also with residuals; the first failing demo
# in input order is the one reported.
make-synthetic slerp --count 7 --angle-min 10 --angle-max 90 --duration 0.5 --rate 200 -o db7.h5
cdmp-fit db7.h5 --no-provenance --jobs 1 --residuals-file jobs1.csv -o jobs1.json
cdmp-fit db7.h5 --no-provenance --jobs 2 --residuals-file jobs2.csv -o jobs2.json
cdmp-fit db7.h5 --no-provenance -j 16 -o jobs16.json
cmp jobs1.json jobs2.json || fail "cdmp-fit --jobs 2 output differs from --jobs 1"
cmp jobs1.json jobs16.json || fail "cdmp-fit -j 16 output differs from --jobs 1"
cmp jobs1.csv jobs2.csv || fail "cdmp-fit --jobs 2 residuals differ from --jobs 1"
expect_status 2 cdmp-fit db7.h5 -N 400 --jobs 1 -o none.json
cp last.err jobs1.err
expect_status 2 cdmp-fit db7.h5 -N 400 --jobs 2 -o none.json
cmp jobs1.err last.err || fail "cdmp-fit --jobs 2 reports another error than --jobs 1"
[ ! -e none.json ] || fail "a failed --jobs 2 fit left an output file"
expect_status 2 cdmp-fit db7.h5 --jobs 0 -o none.json
# Demos are fitted while the file is still being read (io::for_each_trajectory), yet the outcome
# is that of reading first: a read error in a later demo wins over a failed fit of an earlier
# one, with any number of jobs. With --demo the first failing demo in the output's order is
# reported, and a missing name beats a failed fit.
python=$(python_with_h5py)
"$python" - <<'PY'
import shutil
import h5py
shutil.copy("db7.h5", "late_error.h5")
with h5py.File("late_error.h5", "r+") as f:
    position = f["demo_01/position"][...]
    position[:, 0] = 1e308 * (-1.0) ** (position.shape[0] // 2)
    position[::2, 0] *= -1
    f["demo_01/position"][...] = position  # velocities overflow: fit() fails
    del f["demo_05/orientation"]            # a read error, later in the file
PY
for jobs in 1 2; do
  expect_status 1 cdmp-fit late_error.h5 --jobs $jobs -o none.json
  expect_err_match "late_error.h5:/demo_05: missing dataset 'orientation'"
  expect_status 1 cdmp-fit late_error.h5 --jobs $jobs --demo demo_00 --demo demo_01 -o none.json
  expect_err_match "late_error.h5:/demo_05: missing dataset 'orientation'"
done
"$python" - <<'PY'
import shutil
import h5py
shutil.copy("db7.h5", "two_bad.h5")
with h5py.File("two_bad.h5", "r+") as f:
    for name in ("demo_02", "demo_04"):
        position = f[name + "/position"][...]
        position[::2, 0] = 1e308
        position[1::2, 0] = -1e308
        f[name + "/position"][...] = position
PY
for jobs in 1 2 4; do
  expect_status 1 cdmp-fit two_bad.h5 --jobs $jobs -o none.json
  expect_err_match "two_bad.h5: demo 'demo_02': .*overflow"
  expect_status 1 cdmp-fit two_bad.h5 --jobs $jobs --demo demo_06 --demo demo_04 --demo demo_02 \
    -o none.json
  expect_err_match "two_bad.h5: demo 'demo_04': .*overflow"
  expect_status 2 cdmp-fit two_bad.h5 --jobs $jobs --demo demo_02 --demo nothing -o none.json
  expect_err_match "--demo nothing: two_bad.h5 has no such demo \(it has \"demo_00\", "
  cdmp-fit two_bad.h5 --no-provenance --jobs $jobs --demo demo_06 --demo demo_00 -o pick$jobs.json
done
[ ! -e none.json ] || fail "a failed fit left an output file"
cmp pick1.json pick2.json || fail "cdmp-fit --demo: --jobs 2 differs from --jobs 1"
cmp pick1.json pick4.json || fail "cdmp-fit --demo: --jobs 4 differs from --jobs 1"
check '[d["name"] for d in doc("pick1.json")["dmps"]] == ["demo_06", "demo_00"]' \
  "--demo selection from HDF5 with --jobs"
# The DMP file is written entry by entry while the demos are fitted, into a temporary file
# renamed at the end (stdout gets it whole at the end): a failure after some entries were
# written leaves no temporary file and an existing file as it was, and a target that cannot be
# made is reported after the read and fit errors.
make-synthetic slerp --count 16 --duration 1 --rate 500 -o db16.h5
"$python" - <<'PY'
import shutil
import h5py
shutil.copy("db16.h5", "late_bad.h5")
with h5py.File("late_bad.h5", "r+") as f:
    position = f["demo_14/position"][...]
    position[::2, 0] = 1e308
    position[1::2, 0] = -1e308
    f["demo_14/position"][...] = position  # 14 entries of -N 150, about 0.3 MB, come first
PY
cp pick1.json kept.json
for jobs in 1 2; do
  expect_status 1 cdmp-fit late_bad.h5 -N 150 --jobs $jobs  # stdout: last.out
  [ -s last.out ] && fail "a failed fit (--jobs $jobs) wrote part of the DMP file to stdout"
  expect_status 1 cdmp-fit late_bad.h5 -N 150 --jobs $jobs -o kept.json
  cmp kept.json pick1.json || fail "a failed fit (--jobs $jobs) changed the existing output file"
  ls -a | grep -q '^\.kept\.json\.tmp' && fail "a failed fit (--jobs $jobs) left a temporary file"
  expect_status 1 cdmp-fit db7.h5 --jobs $jobs --residuals-file res_x.csv -o no_such_folder/x.json
  [ ! -e res_x.csv ] || fail "--residuals-file written although the DMP file could not be made"
  for bad in two_bad late_error; do
    expect_status 1 cdmp-fit $bad.h5 --jobs $jobs -o kept.json
    cmp kept.json pick1.json || fail "$bad.h5 (--jobs $jobs) changed the existing output file"
    ls -a | grep -q '^\.kept\.json\.tmp' && fail "$bad.h5 (--jobs $jobs) left a temporary file"
    expect_status 1 cdmp-fit $bad.h5 --jobs $jobs
    [ -s last.out ] && fail "$bad.h5 (--jobs $jobs) wrote part of the DMP file to stdout"
  done
  expect_status 1 cdmp-fit late_error.h5 --jobs $jobs -o no_such_folder/x.json
  expect_err_match "late_error.h5:/demo_05: missing dataset 'orientation'"
  expect_status 1 cdmp-fit db7.h5 --jobs $jobs -o no_such_folder/x.json
  expect_err_match "cannot create no_such_folder/x.json"
  cdmp-fit db7.h5 --no-provenance --jobs $jobs >stdout.json
  cmp stdout.json jobs1.json || fail "cdmp-fit --jobs $jobs: stdout differs from the file"
done

# The huge-page heap (cli::tune_allocator) changes no output, and a limit on address space that
# keeps it from growing (ulimit -v) only makes it step aside. Under ASan, whose shadow memory
# needs far more address space than any such limit, only the first part runs.
CDMP_HUGEPAGES=0 cdmp-fit db7.h5 --no-provenance --jobs 2 -o small_pages.json
cmp jobs1.json small_pages.json || fail "CDMP_HUGEPAGES=0 changed the output"
if [ "${CDMP_SANITIZED:-0}" = 1 ]; then
  echo "note: the ulimit -v case is not run under a sanitizer"
else
  (ulimit -v 700000 && cdmp-fit db7.h5 --no-provenance --jobs 2 -o limited.json) ||
    fail "cdmp-fit failed under ulimit -v 700000"
  cmp jobs1.json limited.json || fail "cdmp-fit under ulimit -v changed the output"
fi

# --position-scale multiplies positions on input and is recorded.
cdmp-fit demo.csv --position-scale 0.01 -o scaled.json
check 'abs(dmp("scaled.json")["goal_p"][0] - 0.01 * dmp("by_path.json")["goal_p"][0]) < 1e-15' \
  "--position-scale does not scale the goal"
check 'doc("scaled.json")["provenance"]["settings"]["position_scale"] == 0.01' \
  "position scale not in the provenance"

# --residuals: one line per demo on stderr; --residuals-file: CSV with a row per demo.
expect_status 0 cdmp-fit db.csv --residuals --no-provenance -o res.json
[ "$(grep -c '^cdmp-fit: demo demo_0[0-2]: ' last.err)" -eq 3 ] || fail "--residuals lines"
expect_status 0 cdmp-fit db.csv --residuals-file res.csv --no-provenance -o res2.json
[ ! -s last.err ] || fail "--residuals-file also printed to stderr"
head -1 res.csv | grep -q '^demo,samples,tau,rms_position_m,' || fail "residuals CSV header"
[ "$(wc -l <res.csv)" -eq 4 ] || fail "residuals CSV rows"
cmp res.json res2.json || fail "residuals changed the DMP file"

# Quaternion order of generic columns is never guessed.
awk -F, 'BEGIN{OFS=","} /^demo,/{for(i=1;i<=NF;i++) if($i=="qw")$i="q0"; else if($i=="qx")$i="q1";
  else if($i=="qy")$i="q2"; else if($i=="qz")$i="q3"} {print}' demo.csv >generic.csv
expect_status 1 cdmp-fit generic.csv
expect_err_match '^cdmp-fit: error: generic\.csv'
expect_status 0 cdmp-fit generic.csv --quat-order wxyz --no-provenance -o generic.json
cmp generic.json by_path.json || fail "--quat-order wxyz differs from named columns"

# Bad input: one line naming the file and line, exit 1, no output file, an existing one kept.
good_rows() {
  echo "t,px,py,pz,qw,qx,qy,qz"
  for i in 0 1 2 3 4 5 6 7; do echo "0.$i,0.$i,0,0,1,0,0,0"; done
}
good_rows >good.csv
expect_status 0 cdmp-fit good.csv -N 3 -o good.json
printf 't,px,py,pz,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n0.1,0.1,0,0,1,0,0,0\n' >few.csv
good_rows | sed '5s/^0\.3,/0.2,/' >time.csv
good_rows | sed '6s/^0\.4,0\.4,/0.4,nan,/' >nan.csv
good_rows | sed '7s/1,0,0,0$/0,0,0,0/' >zeroq.csv
for bad in few time nan zeroq; do
  rm -f "$bad.json"
  expect_status 1 cdmp-fit "$bad.csv" -N 3 -o "$bad.json"
  expect_err_match "^cdmp-fit: error: $bad\.csv"
  [ ! -e "$bad.json" ] || fail "$bad.csv: an output file was left behind"
  ls | grep -q "^$bad\.json." && fail "$bad.csv: a temporary file was left behind"
  cp good.json kept.json
  expect_status 1 cdmp-fit "$bad.csv" -N 3 -o kept.json
  cmp kept.json good.json || fail "$bad.csv: the existing output file was changed"
done
expect_status 1 cdmp-fit time.csv
expect_err_match '^cdmp-fit: error: time\.csv:5'
expect_status 1 cdmp-fit nan.csv
expect_err_match '^cdmp-fit: error: nan\.csv:6'
expect_status 1 cdmp-fit zeroq.csv
expect_err_match '^cdmp-fit: error: zeroq\.csv:7'
expect_status 1 cdmp-fit missing.csv
expect_err_match '^cdmp-fit: error: .*missing\.csv'

# Usage errors: exit 2, one line.
expect_status 2 cdmp-fit demo.csv -N 1
expect_status 2 cdmp-fit demo.csv --smooth -1
expect_status 2 cdmp-fit demo.csv --position-scale 0
expect_status 2 cdmp-fit demo.csv --bogus
expect_status 2 cdmp-fit db.csv --demo demo_07 -o none.json
expect_err_match "demo_07.*demo_00"
[ ! -e none.json ] || fail "usage error left an output file"
expect_status 0 cdmp-fit --help
grep -q -- '--position-scale' last.out || fail "--help lacks --position-scale"
expect_status 0 cdmp-fit --version
# The man pages of cdmp-fit and cdmp-run (both here, one loop) document every option of --help
# and pass mandoc's lint.
for tool in cdmp-fit cdmp-run; do
  man="$CDMP_SOURCE_DIR/man/$tool.1"
  for option in $("$tool" --help | grep -oE -- '--[a-z][a-z0-9-]+' | sort -u); do
    grep -qF -- "Fl \\${option#-}" "$man" || fail "$man does not document $option"
  done
  mandoc -Tlint -Wwarning "$man" || fail "$man does not pass mandoc -Tlint"
done
python3 "$CDMP_SOURCE_DIR/tests/cli/numeric_checks.py" checks.txt || fail "numeric checks"
echo "cdmp-fit: all checks passed"
