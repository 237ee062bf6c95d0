# make-synthetic by path and by pipe: databases, --truth, noise, formats, errors.
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

# no_temp_files: an aborted write leaves no temporary file behind.
no_temp_files() {
  if ls -a | grep -q '\.tmp\.'; then ls -a >&2; fail "temporary files left behind"; fi
}

# header_of FILE: the header row of a CSV (the first line that is not a comment).
header_of() { awk '!/^#/ {print; exit}' "$1"; }

# csv_rows FILE: data rows of a CSV (not comments, not the header).
csv_rows() { grep -v '^#' "$1" | tail -n +2 | wc -l; }

# --- help and usage --------------------------------------------------------------------------
expect_status 0 make-synthetic --help
grep -q slerp last.out || fail "--help does not list the slerp family"
expect_status 0 make-synthetic slerp --help
grep -q -- --truth last.out || fail "slerp --help does not list --truth"
expect_status 2 make-synthetic
expect_err_match '^make-synthetic: error: .*subcommand'
expect_status 2 make-synthetic slerp --bogus
expect_err_match '^make-synthetic: error: .*--bogus'
expect_status 2 make-synthetic slerp --axis q
expect_err_match "^make-synthetic: error: --axis 'q': expected x, y, z"

# --- the paper-size database, by path ---------------------------------------------------------
expect_status 0 make-synthetic slerp --count 11 -o db.h5 --query-table q.csv
[ "$(head -c 8 db.h5 | od -An -c | tr -d ' ')" = '211HDF\r\n032\n' ] || fail "db.h5 is not HDF5"
[ "$(csv_rows q.csv)" -eq 11 ] || fail "query table: expected 11 rows"
grep -qx 'demo,angle_deg' q.csv || fail "query table header"
grep -qx 'demo_04,36' q.csv || fail "query table: demo_04 is not at 36 degrees"
grep -qx 'demo_10,90' q.csv || fail "query table: demo_10 is not at 90 degrees"
grep -q '^# command: make-synthetic slerp --count 11' q.csv || fail "query table lacks provenance"

# The done criterion of issue 2: the exact trajectory at a database query is that demo, to 1e-12.
expect_status 0 make-synthetic slerp --truth 36 -o t.csv
[ "$(csv_rows t.csv)" -eq 1001 ] || fail "truth: expected 1001 samples (2 s at 500 Hz)"
expect_status 0 quat-diff --demo demo_04 --tolerance-rad 1e-12 --tolerance-m 1e-12 t.csv db.h5
expect_status 0 quat-diff --demo demo_04 --json t.csv db.h5
python3 - last.out <<'EOF' || fail "truth vs demo_04 is not at distance 0"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["samples"] == 1001, j["samples"]
assert j["orientation_rad"]["max"] <= 1e-12 and j["position_m"]["max"] <= 1e-12, j
EOF
# ... and not the neighbouring demo, whose goal is 9 degrees away.
expect_status 1 quat-diff --demo demo_05 --tolerance-rad 1e-12 t.csv db.h5

# --- by pipe, CSV on stdout -------------------------------------------------------------------
make-synthetic slerp --count 3 --rate 50 -o db3.csv
make-synthetic slerp --count 3 --rate 50 | quat-diff --tolerance-rad 0 --tolerance-m 0 - db3.csv \
  >pipe.out || fail "stdout database differs from the file database"
make-synthetic slerp --count 3 --rate 50 | grep -v '^#' | cmp - <(grep -v '^#' db3.csv) ||
  fail "stdout and file data differ"
[ "$(head -c 17 db3.csv)" = '# make-synthetic ' ] || fail "CSV lacks the provenance comment"
[ "$(header_of db3.csv)" = demo,t,px,py,pz,qw,qx,qy,qz,vx,vy,vz,ax,ay,az,wx,wy,wz,dwx,dwy,dwz,s0 ] ||
  fail "CSV header: expected all derivative columns and the query"

# --- options ------------------------------------------------------------------------------------
expect_status 0 make-synthetic slerp --count 2 --rate 10 --no-derivatives -o nod.csv
[ "$(header_of nod.csv)" = demo,t,px,py,pz,qw,qx,qy,qz,s0 ] || fail "--no-derivatives"
expect_status 0 make-synthetic --no-provenance slerp --count 2 --rate 10 -o noprov.csv
! grep -q '^#' noprov.csv || fail "--no-provenance left comments"
expect_status 0 make-synthetic slerp --no-provenance --count 2 --rate 10 -o noprov2.csv
cmp noprov.csv noprov2.csv || fail "--no-provenance after the family name differs"
expect_status 0 make-synthetic slerp --count 2 --rate 10 --format csv -o fmt.h5
[ "$(head -c 1 fmt.h5)" = '#' ] || fail "--format csv did not write CSV to a .h5 name"
make-synthetic slerp --count 2 --rate 10 --format hdf5 >stdout.h5
[ "$(head -c 8 stdout.h5 | od -An -c | tr -d ' ')" = '211HDF\r\n032\n' ] ||
  fail "--format hdf5 to stdout is not HDF5"

# A 2-D grid: count x count2 demos, the second index fastest; truth at a grid query matches.
expect_status 0 make-synthetic slerp --count 3 --count2 2 --angle2-min -20 --angle2-max 20 \
  --rate 50 -o grid.h5 --query-table q2.csv
[ "$(csv_rows q2.csv)" -eq 6 ] || fail "2-D query table: expected 6 rows"
grep -qx 'demo,angle_deg,angle2_deg' q2.csv || fail "2-D query table header"
grep -qx 'demo_03,45,20' q2.csv || fail "2-D grid order: demo_03 is not (45, 20)"
expect_status 0 make-synthetic slerp --rate 50 --truth 45,20 -o t2.csv
expect_status 0 quat-diff --demo demo_03 --tolerance-rad 1e-12 t2.csv grid.h5
expect_status 2 make-synthetic slerp --count2 2 --truth 45 -o bad2.csv
expect_err_match '^make-synthetic: error: --truth has 1 value'
[ ! -e bad2.csv ] || fail "bad2.csv written on a usage error"

# Positions: start + translation + per-degree change; the goal is checked through quat-diff against
# a database whose only difference is a known offset (0.03 m at the goal of a 10-degree demo).
expect_status 0 make-synthetic slerp --count 2 --angle-max 10 --rate 20 --start-position 0.5,0,0.2 \
  --translation=-0.1,0.2,0 --position-per-query 0.001,0.002,0.002 -o pos.csv
expect_status 0 make-synthetic slerp --count 2 --angle-max 10 --rate 20 --start-position 0.5,0,0.2 \
  --translation=-0.1,0.2,0 -o pos0.csv
expect_status 0 quat-diff --json pos.csv pos0.csv
python3 - last.out <<'EOF' || fail "position per query: expected 0.03 m at the goal of demo_01"
import json, sys
j = json.load(open(sys.argv[1]))
d1 = [d for d in j["demos"] if d["name"] == "demo_01"][0]
assert abs(d1["position_m"]["final"] - 0.03) < 1e-12, d1
assert j["orientation_rad"]["max"] == 0.0, j
EOF

# --- noise: seeded, repeatable, derivatives dropped, truth noise-free --------------------------
expect_status 0 make-synthetic slerp --count 3 --rate 50 --noise-rad 0.01 --noise-m 0.001 -o n1.csv
expect_status 0 make-synthetic slerp --count 3 --rate 50 --noise-rad 0.01 --noise-m 0.001 -o n2.csv
expect_status 0 make-synthetic slerp --count 3 --rate 50 --noise-rad 0.01 --noise-m 0.001 \
  --seed 99 -o n3.csv
diff <(grep -v '^#' n1.csv) <(grep -v '^#' n2.csv) >/dev/null || fail "same seed, different noise"
! diff <(grep -v '^#' n1.csv) <(grep -v '^#' n3.csv) >/dev/null || fail "another seed, same noise"
[ "$(header_of n1.csv)" = demo,t,px,py,pz,qw,qx,qy,qz,s0 ] ||
  fail "noisy database still has derivative columns"
expect_status 0 quat-diff --json n1.csv db3.csv
python3 - last.out <<'EOF' || fail "noise size: expected RMS angle near sqrt(3) * 0.01 rad"
import json, sys, math
j = json.load(open(sys.argv[1]))
rms = j["orientation_rad"]["rms"]
assert abs(rms - math.sqrt(3) * 0.01) < 0.15 * math.sqrt(3) * 0.01, rms
EOF
expect_status 0 make-synthetic slerp --rate 50 --noise-rad 0.01 --truth 45 -o tn.csv
header_of tn.csv | grep -q ',wx,' || fail "--truth with noise options is not the exact one"

# --- the valve family: 5 demos by default, truth exact, variation seeded -----------------------
expect_status 0 make-synthetic valve --rate 100 -o valve.h5 --query-table vq.csv
[ "$(csv_rows vq.csv)" -eq 5 ] || fail "valve: expected 5 demos"
grep -qx 'demo_00,-45' vq.csv && grep -qx 'demo_04,45' vq.csv || fail "valve: query angles"
expect_status 0 make-synthetic valve --rate 100 -o valve2.h5
expect_status 0 quat-diff --tolerance-rad 0 --tolerance-m 0 valve.h5 valve2.h5
expect_status 0 make-synthetic valve --rate 100 --truth 0 -o vt0.csv
expect_status 0 make-synthetic valve --rate 100 --no-variation --noise-rad 0 --noise-m 0 -o vexact.csv
expect_status 0 quat-diff --demo demo_02 --tolerance-rad 1e-12 --tolerance-m 1e-12 vt0.csv vexact.csv
expect_status 1 quat-diff --demo demo_02 --overlap --tolerance-rad 1e-3 vt0.csv valve.h5
expect_status 2 make-synthetic valve --truth 1,2
expect_err_match '^make-synthetic: error: --truth: a valve query is one start angle'

# --- HDF5 bytes: the same database makes the same file, whenever and however it is written ------
# (no object times; written by libhdf5's file driver to a file, as an image in memory to stdout)
make-synthetic slerp --count 3 --rate 50 --no-provenance -o same1.h5
sleep 1.1  # libhdf5's object times have whole seconds
make-synthetic slerp --count 3 --rate 50 --no-provenance -o same2.h5
make-synthetic slerp --count 3 --rate 50 --no-provenance --format hdf5 >same3.h5
cmp same1.h5 same2.h5 || fail "two runs wrote different HDF5 bytes"
cmp same1.h5 same3.h5 || fail "HDF5 to a file and to stdout differ"

# --- errors: one line naming the problem, no output left behind ---------------------------------
expect_status 2 make-synthetic slerp --truth 1,2,3 -o bad.csv
expect_err_match "^make-synthetic: error: --truth '1,2,3': a query has 1 or 2 values"
[ ! -e bad.csv ] || fail "bad.csv written on a usage error"
expect_status 1 make-synthetic slerp --count 2 -o no/such/folder/x.csv
expect_err_match '^make-synthetic: error: .*no/such/folder/x.csv'
expect_status 2 make-synthetic slerp --count 2 --rate 10 --query-table -
expect_err_match '^make-synthetic: error: .*stdout'
expect_status 2 make-synthetic slerp --duration 0
expect_err_match '^make-synthetic: error: --duration'
no_temp_files
echo "make_synthetic: ok"
