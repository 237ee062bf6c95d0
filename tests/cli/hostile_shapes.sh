#!/usr/bin/env bash
# Hostile inputs in the shapes real users bring them (spreadsheets, ROS exports, devices, DMP
# files edited by hand), each found by a review of the built tools: one clear line naming the
# file, a non-zero exit, no output, and nothing of the input silently dropped.
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

make-synthetic slerp --truth 30 --rate 50 --translation 0.1,0,0 --no-derivatives \
  --no-provenance -o good.csv
[ "$(head -n 1 good.csv)" = "demo,t,px,py,pz,qw,qx,qy,qz,s0" ] || fail "good.csv's columns changed"
cdmp-fit --no-provenance good.csv -o good.json

# A header field left empty (a spreadsheet's trailing separator) names no column: empty fields
# under it are read as before, a value under it is an error naming the line and the field (it
# was dropped without a word), and two such fields are not "a column named twice".
sed 's/$/,/' good.csv >trailing.csv
expect_status 0 cdmp-fit --no-provenance trailing.csv -o trailing.json
cmp good.json trailing.json || fail "a trailing empty column changed the DMP"
sed 's/$/,,/' good.csv >trailing2.csv
expect_status 0 cdmp-fit --no-provenance trailing2.csv -o trailing2.json
cmp good.json trailing2.json || fail "two trailing empty columns changed the DMP"
awk 'NR == 1 { print $0 ","; next } { print $0 ",1" }' good.csv >unnamed_value.csv
for tool in "cdmp-fit unnamed_value.csv -o out.json" "quat-diff unnamed_value.csv good.csv"; do
  # shellcheck disable=SC2086
  expect_status "$([ "${tool%% *}" = quat-diff ] && echo 2 || echo 1)" $tool
  expect_err_match "^${tool%% *}: error: unnamed_value\.csv:2: field 11 holds '1' but its column has no name in the header"
done
[ ! -e out.json ] || fail "cdmp-fit wrote out.json for a file it refused"
# The leading unnamed column pandas' to_csv writes for its default index (0, 1, 2, ... in order)
# was an error: now exactly that column is skipped, with a note. Any other unnamed first column
# with values (an index from 1, one that breaks its count) is still an error.
awk '{ print (NR == 1 ? "" : NR - 2) "," $0 }' good.csv >index_column.csv
expect_status 0 cdmp-fit --no-provenance index_column.csv -o index.json
expect_err_match "^cdmp-fit: note: index_column\.csv: the unnamed first column holds 0 to 100, pandas' index: skipped$"
cmp good.json index.json || fail "the pandas index column changed the DMP"
expect_status 0 cdmp-fit --no-provenance --ignore-columns all index_column.csv -o index.json
cmp good.json index.json || fail "--ignore-columns all read another DMP from index_column.csv"
awk '{ print (NR == 1 ? "" : NR - 1) "," $0 }' good.csv >index_from_1.csv
expect_status 1 cdmp-fit index_from_1.csv -o out.json
expect_err_match "^cdmp-fit: error: index_from_1\.csv:2: field 1 holds '1' but its column has no name"
awk '{ print (NR == 1 ? "" : (NR == 40 ? 7 : NR - 2)) "," $0 }' good.csv >index_broken.csv
expect_status 1 cdmp-fit index_broken.csv -o out.json
expect_err_match "^cdmp-fit: error: index_broken\.csv:40: field 1 holds '7' but its column has no name in the header, and it is not a pandas index \(0, 1, 2, \.\.\.: 38 here\)"
[ ! -e out.json ] || fail "cdmp-fit wrote out.json for an unnamed column that is no index"

# A DMP file whose start, goal or start velocity is near the largest double: the rollout
# overflows, and it was written with nan and inf (exit 0), which no reader takes back. Now the
# file and the DMP are named (exit 1), or the option that made it overflow (exit 2).
dmp_with() {  # dmp_with KEY VALUE OUT: good.json with one DMP key replaced
  "$(python_with_h5py)" - "$@" <<'PY'
import json, sys
key, value, out = sys.argv[1:]
doc = json.load(open("good.json"))
doc["dmps"][0][key] = json.loads(value)
json.dump(doc, open(out, "w"))
PY
}
for key in p0 goal_p v0 omega0_world; do
  dmp_with "$key" "[1e308, -1e308, 0]" "huge_$key.json"
  expect_status 1 cdmp-run "huge_$key.json" -o run.csv
  expect_err_match "^cdmp-run: error: huge_$key\.json: DMP 'truth': the rollout overflows \(not finite\) at t = 0 s \(sample 0\)"
  [ ! -e run.csv ] || fail "cdmp-run wrote run.csv for huge_$key.json"
  expect_status 1 cdmp-plot "huge_$key.json" -o plot.svg
  expect_err_match "^cdmp-plot: error: huge_$key\.json: DMP 'truth': the rollout overflows"
done
expect_status 2 cdmp-run good.json --goal-position 1e308,0,0 -o run.csv
expect_err_match "^cdmp-run: error: DMP 'truth': the rollout overflows .*--goal-position"
dmp_with p0 "[1e200, 0, 0]" big_p0.json
expect_status 0 cdmp-run big_p0.json -o run.csv  # large but finite: a valid rollout
expect_status 2 cdmp-run big_p0.json --position-scale 1e200 -o run2.csv
expect_err_match "rollout overflows .*--position-scale"

# Names. A recording named by its date and task has a stem over 64 bytes: it fitted, and the CSV
# that cdmp-run wrote of it was refused by cdmp-fit (demo names were cut at 64 bytes). A name
# with a NUL byte in a DMP file became the HDF5 group "a" without a word; one with a control
# character came in through HDF5 and --name and went out into files no reader takes back.
long=recording_2024_12_18_franka_panda_pouring_task_kinesthetic_demonstration_001
cut -d, -f2-9 good.csv >"$long.csv"
expect_status 0 cdmp-fit -N 5 "$long.csv" -o long.json
expect_status 0 cdmp-run long.json -o long-run.csv
grep -q "^$long," long-run.csv || fail "cdmp-run did not write the long name"
expect_status 0 cdmp-fit -N 5 long-run.csv -o long-run.json
dmp_with name '"a\u0000b"' nul_name.json
rm -f run.csv run.json
for out in run.h5 run.csv; do
  expect_status 1 cdmp-run nul_name.json -o "$out"
  expect_err_match '^cdmp-run: error: nul_name\.json:/dmps/0/name: expected a name \(at most 255 bytes of text without control characters\), found "a\\x00b"'
  [ ! -e "$out" ] || fail "cdmp-run wrote $out for a name with a NUL byte"
done
dmp_with name '"'"$(printf 'x%.0s' {1..256})"'"' long_name.json
expect_status 1 cdmp-run long_name.json -o run.csv
expect_err_match "long_name\.json:/dmps/0/name: expected a name"
"$(python_with_h5py)" - <<'PY'
import h5py, numpy as np
with h5py.File("control_name.h5", "w") as f:
    f.attrs["format"] = "cdmp-trajectories"; f.attrs["version"] = 1
    f.attrs["quaternion_order"] = "wxyz"
    g = f.create_group("a\x01b")
    g["time"] = np.linspace(0, 1, 11); g["position"] = np.zeros((11, 3))
    g["orientation"] = np.tile([1.0, 0, 0, 0], (11, 1))
PY
expect_status 1 cdmp-fit -N 5 control_name.h5 -o run.json
expect_err_match '^cdmp-fit: error: control_name\.h5:/a\\x01b: a demo group.s name is not a demo name'
expect_status 2 cdmp-fit -N 5 --name "$(printf 'a\001b')" good.csv -o run.json
expect_err_match '^cdmp-fit: error: --name .a\\x01b. is not a demo name'
[ ! -e run.json ] || fail "cdmp-fit wrote run.json for a name it refused"

# An input without end or line ends (a device given by mistake): the CSV readers read one line
# and the JSON reader the whole input before they looked, and grew without bound (1.8 GB after
# 10 s). Now a line over 16 MiB is an error, and a DMP file is refused by its first bytes.
gnu_time=$(type -P time || true)
[ -n "$gnu_time" ] || fail "GNU time is not installed (Debian: apt-get install time)"
endless() {  # endless STATUS CMD...: refused within 20 s and 200 MB, naming /dev/zero
  local want=$1 got=0; shift
  timeout 20 "$gnu_time" -f '%M' -o rss.txt "$@" >last.out 2>last.err || got=$?
  [ "$got" -eq "$want" ] || { cat last.err >&2; fail "'$*' exited $got, expected $want"; }
  [ "$(tail -n1 rss.txt)" -lt 200000 ] || fail "'$*' used $(tail -n1 rss.txt) kB"
}
endless 1 cdmp-fit /dev/zero -o out.json
expect_err_match '^cdmp-fit: error: /dev/zero:1: a line longer than 16 MiB'
endless 1 cdmp-fit - -o out.json </dev/zero
expect_err_match '^cdmp-fit: error: <stdin>:1: a line longer than 16 MiB'
endless 2 quat-diff /dev/zero good.csv
expect_err_match '^quat-diff: error: /dev/zero:1: a line longer than 16 MiB'
endless 1 cdmp-fit --manifest /dev/zero -o out.json
expect_err_match '^cdmp-fit: error: /dev/zero:1: a line longer than 16 MiB'
make-synthetic slerp --count 3 --rate 20 -o db.h5
endless 1 lwr-generalize db.h5 --queries /dev/zero -o out.json
expect_err_match '^lwr-generalize: error: /dev/zero:1: a line longer than 16 MiB'
endless 1 cdmp-run /dev/zero -o out.csv
expect_err_match '^cdmp-run: error: /dev/zero:1: not JSON'
endless 1 cdmp-run /dev/urandom -o out.csv
expect_err_match '^cdmp-run: error: /dev/urandom:1: '
[ ! -e out.json ] && [ ! -e out.csv ] || fail "an output was written for an endless input"

# lwr-generalize's --basis auto (the default) reads its database twice: a stream is first copied
# to TMPDIR, and /dev/zero was copied until the disk was full. Now a stream its layout refuses
# from its first bytes is refused before the copy, and a copy stops at 16 GiB
# (CDMP_SPOOL_MAX_MIB, here 4 MiB), also for the copy of HDF5 on stdin that cdmp-fit reads: one
# line naming the input, exit 1, no output and nothing left in TMPDIR.
mkdir -p spool
endless 1 env TMPDIR="$PWD/spool" lwr-generalize --query 0.5 /dev/zero -o out.json
expect_err_match '^lwr-generalize: error: /dev/zero:1: a line longer than 16 MiB'
endless 1 env TMPDIR="$PWD/spool" lwr-generalize --query 0.5 - -o out.json </dev/zero
expect_err_match '^lwr-generalize: error: <stdin>:1: a line longer than 16 MiB'
make-synthetic slerp --count 3 --rate 20 -o db.csv
endless_csv() { head -n 1 db.csv; yes "$(tail -n 1 db.csv)" || true; }
endless_hdf5() { head -c 8 db.h5; cat /dev/zero || true; }
endless_json() { echo '{'; cat /dev/zero || true; }
for stream in endless_csv endless_hdf5; do
  for tool in lwr-generalize cdmp-fit; do
    [ "$tool.$stream" != cdmp-fit.endless_csv ] || continue  # CSV is read as it streams there
    args=(-o out.json)
    [ "$tool" = cdmp-fit ] || args+=(--query 0.5)
    endless 1 env TMPDIR="$PWD/spool" CDMP_SPOOL_MAX_MIB=4 "$tool" - "${args[@]}" < <("$stream")
    expect_err_match "^$tool: error: <stdin>: longer than 4 MiB, the most of a stream copied to a temporary file in $PWD/spool \(CDMP_SPOOL_MAX_MIB\): an endless input\?$"
  done
done
[ -z "$(ls -A spool)" ] || fail "a copy was left in TMPDIR: $(ls -A spool)"
[ ! -e out.json ] || fail "an output was written for an endless input"
# cdmp-plot reads stdin whole before it knows its kind, and /dev/zero grew its memory without
# bound: now refused as the CSV reader refuses it (a line over 16 MiB), and any other stream at
# the bound of a copy.
endless 1 cdmp-plot - -o plot.svg </dev/zero
expect_err_match '^cdmp-plot: error: <stdin>:1: a line longer than 16 MiB: not a CSV text'
endless 1 cdmp-plot /dev/zero -o plot.svg
expect_err_match '^cdmp-plot: error: /dev/zero:1: a line longer than 16 MiB'
for stream in endless_hdf5 endless_json; do
  endless 1 env CDMP_SPOOL_MAX_MIB=4 cdmp-plot - -o plot.svg < <("$stream")
  expect_err_match '^cdmp-plot: error: <stdin>: longer than 4 MiB, the most of a stream read \(CDMP_SPOOL_MAX_MIB\): an endless input\?$'
done
[ ! -e plot.svg ] || fail "cdmp-plot wrote plot.svg for an endless input"
expect_status 2 env CDMP_SPOOL_MAX_MIB=4x lwr-generalize --query 0.5 - -o out.json <db.h5
expect_err_match "^lwr-generalize: error: CDMP_SPOOL_MAX_MIB='4x' is not a number of MiB"
expect_status 0 env TMPDIR="$PWD/spool" CDMP_SPOOL_MAX_MIB=4 lwr-generalize --query 0.5 - \
  -o out.json <db.h5  # a database under the bound is copied and read as before

# An absurd basis size: -N 100000 on a short demo said only "out of memory" (its 80 GB normal
# matrix). Now a usage error before the fit, naming the option: more kernels than the demo's
# samples can determine without a ridge, or a normal matrix beyond the memory (RAM, ulimit -v).
# Every N that fitted still does: N = T, and N > T with a ridge.
make-synthetic slerp --truth 30 -o truth30.csv  # the default demo: 2 s at 500 Hz, 1001 samples
make-synthetic slerp --count 3 -o db3.csv
for tool in "cdmp-fit truth30.csv" "lwr-generalize --query 30 db3.csv"; do
  # shellcheck disable=SC2086
  expect_status 2 $tool -N 100000 -o out.json
  expect_err_match "^${tool%% *}: error: -N/--basis 100000: "
  # shellcheck disable=SC2086
  expect_status 2 $tool -N 1002 -o out.json
  expect_err_match "^${tool%% *}: error: -N/--basis 1002: more basis functions than the 1001 samples of demo '(truth|demo_00)' of (truth30|db3)\.csv can determine .*use -N 1001 or fewer, --basis auto, or --ridge > 0"
  # shellcheck disable=SC2086
  expect_status 0 $tool -N 1001 -o out.json
done
expect_status 0 cdmp-fit -N 1100 --ridge 1e-6 truth30.csv -o out.json
rm -f out.json
if [ "${CDMP_SANITIZED:-0}" = 1 ]; then
  echo "note: the ulimit -v case of -N is not run under a sanitizer (its shadow memory needs more)"
else
  (
    ulimit -v 2000000
    expect_status 2 cdmp-fit --ridge 1e-6 -N 20000 truth30.csv -o out.json
    expect_err_match "^cdmp-fit: error: -N/--basis 20000: the fit's normal matrix alone \(20000 x 20000 doubles\) needs 3\.2 GB, more than the 2\.05 GB of memory this process may use"
  )
fi
[ ! -e out.json ] || fail "an output was written for a refused -N"

# A file name with control characters (a newline, ESC, a tab) was printed as it is in errors: the
# line broke in two, and ESC sequences reached the terminal. Now every error line naming a file
# escapes them (\x0a, \x1b, \x09), for an input, an input that does not exist and an output.
hostile_name=$'two\nlines\e[31m\tred.csv'
printf 't,px\n0,0\n' >"$hostile_name"
escaped_name='two\\x0alines\\x1b\[31m\\x09red\.csv'
for tool in cdmp-fit quat-diff lwr-generalize; do
  args=("$hostile_name" -o out.json)
  [ "$tool" != quat-diff ] || args=("$hostile_name" good.csv)
  [ "$tool" != lwr-generalize ] || args+=(--query 1)
  expect_status "$([ "$tool" = quat-diff ] && echo 2 || echo 1)" "$tool" "${args[@]}"
  expect_err_match "^$tool: error: $escaped_name:1: missing columns py, pz"
done
expect_status 1 cdmp-run "$hostile_name" -o out.csv
expect_err_match "^cdmp-run: error: $escaped_name:1: not JSON"
expect_status 1 cdmp-fit "missing-$hostile_name" -o out.json
expect_err_match "^cdmp-fit: error: cannot open missing-$escaped_name: No such file"
expect_status 1 cdmp-fit good.csv -o "$hostile_name/out.json"
expect_err_match "^cdmp-fit: error: cannot create $escaped_name/out\.json: Not a directory"
if grep -q $'\e' last.err; then fail "an ESC reached stderr"; fi

# A number option out of its range: the message says what is wanted; it was CLI11's "Value 0 not
# in range 0.000000 to" and the 309 digits of the largest double, also for a value that was not
# a number at all.
for args in "cdmp-run good.json --dt 0" "cdmp-run good.json --dt -1" "cdmp-run good.json --tau inf" \
  "cdmp-fit good.csv --ridge -1" "quat-diff good.csv good.csv --tolerance-rad nan" \
  "make-synthetic slerp --rate abc" "lwr-generalize good.csv --query 30 --dt 0"; do
  # shellcheck disable=SC2086
  expect_status 2 $args -o out.csv
  expect_err_match "^${args%% *}: error: --[a-z-]+: expected a finite number >=? 0, got '[^']*'; see '${args%% *} --help'$"
  [ "$(wc -c <last.err)" -lt 200 ] || fail "'$args': a message of $(wc -c <last.err) bytes"
done

# NumPy's .npz (a ZIP archive of .npy arrays) is not read: it is named as such, by path and on
# stdin, instead of its binary header quoted as an unknown CSV column.
"$(python_with_h5py)" -c '
import numpy as np
np.savez("arrays.npz", poses=np.tile([0.0, 0, 0, 0, 0, 0, 1], (11, 1)))'
expect_status 1 cdmp-fit --quat-order xyzw --rate 20 arrays.npz -o out.json
expect_err_match '^cdmp-fit: error: arrays\.npz: this is a ZIP archive \(a NumPy \.npz\?\), not a trajectory file: save each array with numpy\.save'
expect_status 2 quat-diff - good.csv <arrays.npz
expect_err_match '^quat-diff: error: <stdin>: this is a ZIP archive'

echo "hostile_shapes: all checks passed"
