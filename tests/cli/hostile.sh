#!/usr/bin/env bash
# Hostile and broken input: a matrix over every reader (CSV and HDF5 trajectories, the JSON DMP
# file, the CSV query tables) and every tool. Each case must give exit status 1 (quat-diff: 2,
# trouble, like diff), one line on stderr that names the file (and the line or the object where
# the reader knows it), no output file and no temporary file, within a time limit (no hang) and
# with peak memory (GNU time's maximum RSS) bounded by a base plus a small multiple of the input.
# CDMP_LONG=1 makes the long line 1 GB instead of 100 MB (a minute or more, and more disk).
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

gnu_time=$(type -P time || true)
[ -n "$gnu_time" ] || fail "GNU time is not installed (Debian: apt-get install time)"
python=$(python_with_h5py)
long_line_mb=100
[ "${CDMP_LONG:-0}" = 1 ] && long_line_mb=1024

# Good inputs, and from them the hostile ones.
expect_status 0 make-synthetic slerp --count 3 --rate 20 --translation 0.1,0,0 -o db.h5
expect_status 0 make-synthetic slerp --count 3 --rate 20 --translation 0.1,0,0 -o db.csv --query-table queries.csv
expect_status 0 make-synthetic slerp --truth 30 --rate 20 --translation 0.1,0,0 -o good.csv
expect_status 0 cdmp-fit good.csv -N 5 -o good.json
mkdir cases
"$python" - "$long_line_mb" <<'PY' || fail "generating the hostile inputs"
import json, os, sys, h5py, numpy as np
long_mb = int(sys.argv[1])
os.chdir("cases")
H = "t,px,py,pz,qw,qx,qy,qz"
def row(t, p=(0, 0, 0), q=(1, 0, 0, 0)):
    return ",".join(repr(float(v)) for v in (t, *p, *q))
def good_rows(n=5, **kw):
    return [row(0.1 * k, **kw) for k in range(n)]
def csv(name, lines):
    with open(name, "w") as f:
        f.write("\n".join(lines) + ("\n" if lines else ""))
csv("empty.csv", [])
csv("header_only.csv", [H])
csv("comments_only.csv", ["# nothing but a comment"])
csv("missing_columns.csv", ["t,px,py,pz,qw,qx,qy"] + [r.rsplit(",", 1)[0] for r in good_rows()])
csv("no_quaternion.csv", ["t,px,py,pz"] + ["%g,0,0,0" % (0.1 * k) for k in range(5)])
csv("duplicate_columns.csv", [H + ",px"] + [r + ",0" for r in good_rows()])
csv("text_in_number.csv", [H] + good_rows(2) + ["0.2,zero,0,0,1,0,0,0"] + good_rows(5)[3:])
csv("number_then_text.csv", [H] + good_rows(2) + ["0.2,1.5abc,0,0,1,0,0,0"] + good_rows(5)[3:])
csv("short_row.csv", [H] + good_rows(2) + ["0.2,0,0"] + good_rows(5)[3:])
csv("long_row.csv", [H] + good_rows(2) + [row(0.2) + ",7"] + good_rows(5)[3:])
csv("nan.csv", [H] + good_rows(2) + [row(0.2, p=(float("nan"), 0, 0))] + good_rows(5)[3:])
csv("inf.csv", [H] + good_rows(2) + ["0.2,inf,0,0,1,0,0,0"] + good_rows(5)[3:])
csv("nan_time.csv", [H] + good_rows(2) + ["nan,0,0,0,1,0,0,0"] + good_rows(5)[3:])
csv("huge.csv", [H] + [row(0.1 * k, p=(1e308 * (-1) ** k, 0, 0)) for k in range(20)])
csv("huge_mixed.csv", [H] + [row(0.1 * k, p=(1e308 if k == 10 else 0, 0, 0)) for k in range(20)])
csv("overflow_literal.csv", [H] + good_rows(2) + ["0.2,1e999,0,0,1,0,0,0"] + good_rows(5)[3:])
csv("time_decreasing.csv", [H, row(0), row(0.2), row(0.1), row(0.3)])
csv("time_duplicated.csv", [H, row(0), row(0.1), row(0.1), row(0.2)])
csv("time_huge.csv", [H, row(0), row(1e308)])
csv("single_sample.csv", [H, row(0)])
# Found by fuzz-csv: a query column index of a billion allocated a table of that size.
csv("query_index_huge.csv", [H + ",s924988498"] + [r + ",1" for r in good_rows()])
csv("zero_quaternion.csv", [H] + good_rows(2) + [row(0.2, q=(0, 0, 0, 0))] + good_rows(5)[3:])
csv("norm2_quaternion.csv", [H] + good_rows(2) + [row(0.2, q=(2, 0, 0, 0))] + good_rows(5)[3:])
csv("quaternion_nan.csv", [H] + good_rows(2) + [row(0.2, q=(float("nan"), 0, 0, 0))] + good_rows(5)[3:])
with open("million_columns.csv", "w") as f:
    f.write(H + "," + ",".join("c%d" % k for k in range(10**6)) + "\n")
    f.write(row(0) + ",0" * 10**6 + "\n")
with open("million_fields_row.csv", "w") as f:
    f.write(H + "\n" + row(0) + ",0" * 10**6 + "\n")
with open("long_line.csv", "w") as f:  # one field of long_mb MB, written in pieces
    f.write(H + "\n0.0,")
    chunk = "1" * (1 << 20)
    for _ in range(long_mb):
        f.write(chunk)
    f.write(",0,0,1,0,0,0\n")
with open("long_comment.csv", "w") as f:
    f.write("#")
    chunk = "x" * (1 << 20)
    for _ in range(long_mb):
        f.write(chunk)
    f.write("\n")
with open("binary.csv", "wb") as f:
    f.write(bytes(np.random.default_rng(1).integers(0, 256, 4096, dtype=np.uint8)))
with open("nul_bytes.csv", "wb") as f:
    f.write((H + "\n").encode() + b"0.0,0\x00,0,0,1,0,0,0\n")
with open("crlf_text.csv", "wb") as f:
    f.write(("t,px,\r\n" * 3).encode())

# HDF5: truncated, corrupted, another layout, wrong types and shapes.
image = open("../db.h5", "rb").read()
open("truncated.h5", "wb").write(image[: len(image) // 2])
open("signature_only.h5", "wb").write(image[:8])
bad = bytearray(image)
for k in range(0, len(bad), 97):
    if k > 64: bad[k] ^= 0x5A
open("corrupted.h5", "wb").write(bytes(bad))
with h5py.File("other_layout.h5", "w") as f:
    f["data"] = np.zeros((10, 8))
with h5py.File("empty_group.h5", "w") as f:
    f.attrs["format"] = "cdmp-trajectories"; f.attrs["version"] = 1
def db(name, edit):
    with h5py.File(name, "w") as f:
        f.attrs["format"] = "cdmp-trajectories"; f.attrs["version"] = 1
        f.attrs["quaternion_order"] = "wxyz"
        g = f.create_group("demo_00")
        g.attrs["query"] = np.array([0.0])
        t = np.linspace(0, 1, 11)
        d = {"time": t, "position": np.zeros((11, 3)),
             "orientation": np.tile([1.0, 0, 0, 0], (11, 1))}
        edit(f, g, d)
        for k, v in d.items():
            if v is not None: g[k] = v
db("newer_version.h5", lambda f, g, d: f.attrs.__setitem__("version", 99))
db("wrong_format_name.h5", lambda f, g, d: f.attrs.__setitem__("format", "something-else"))
db("string_time.h5", lambda f, g, d: d.__setitem__("time", np.array([b"a"] * 11)))
db("wrong_shape.h5", lambda f, g, d: d.__setitem__("position", np.zeros((11, 2))))
db("wrong_length.h5", lambda f, g, d: d.__setitem__("position", np.zeros((7, 3))))
db("missing_orientation.h5", lambda f, g, d: d.__setitem__("orientation", None))
db("nan_position.h5", lambda f, g, d: d["position"].__setitem__((3, 0), np.nan))
db("huge_position.h5", lambda f, g, d: d["position"].__setitem__((slice(None), 0), 1e308 * (-1) ** np.arange(11)))
db("zero_quaternion.h5", lambda f, g, d: d["orientation"].__setitem__(4, [0, 0, 0, 0]))
db("norm2_quaternion.h5", lambda f, g, d: d["orientation"].__setitem__(4, [2, 0, 0, 0]))
db("time_decreasing.h5", lambda f, g, d: d.__setitem__("time", d["time"][::-1].copy()))
db("single_sample.h5", lambda f, g, d: [d.__setitem__(k, v[:1]) for k, v in list(d.items())])
db("empty_datasets.h5", lambda f, g, d: [d.__setitem__(k, v[:0]) for k, v in list(d.items())])
db("scalar_time.h5", lambda f, g, d: d.__setitem__("time", np.float64(1.0)))
db("int_time.h5", lambda f, g, d: d.__setitem__("time", np.arange(11, dtype=np.int64)))

# JSON DMP files: wrong types, shapes, missing and unknown keys, newer version, deep nesting.
good = json.load(open("../good.json"))
def js(name, edit=None, text=None):
    if text is None:
        doc = json.loads(json.dumps(good))
        edit(doc)
        text = json.dumps(doc)
    open(name, "w").write(text)
dmp = lambda d: d["dmps"][0]
js("empty.json", text="")
js("not_json.json", text="{\"format\": \"cdmp-dmp\", \"version\": 1,")
js("array_top.json", text="[1, 2, 3]")
js("deep_nesting.json", text="[" * 100000 + "]" * 100000)
js("deep_nesting_object.json", text='{"a":' * 100000 + "1" + "}" * 100000)
js("newer_version.json", lambda d: d.__setitem__("version", 99))
js("version_string.json", lambda d: d.__setitem__("version", "1"))
js("wrong_format.json", lambda d: d.__setitem__("format", "cdmp-trajectories"))
js("missing_dmps.json", lambda d: d.pop("dmps"))
js("empty_dmps.json", lambda d: d.__setitem__("dmps", []))
js("unknown_key.json", lambda d: d.__setitem__("colour", "blue"))
js("unknown_dmp_key.json", lambda d: dmp(d).__setitem__("colour", "blue"))
js("missing_tau.json", lambda d: dmp(d).pop("tau"))
js("tau_string.json", lambda d: dmp(d).__setitem__("tau", "2.0"))
js("tau_negative.json", lambda d: dmp(d).__setitem__("tau", -2.0))
js("tau_zero.json", lambda d: dmp(d).__setitem__("tau", 0.0))
js("tau_huge.json", lambda d: dmp(d).__setitem__("tau", 1e308))
js("n_float.json", lambda d: dmp(d).__setitem__("N", 5.5))
js("n_mismatch.json", lambda d: dmp(d).__setitem__("N", 7))
js("n_huge.json", lambda d: dmp(d).__setitem__("N", 10**15))
js("weights_shape.json", lambda d: dmp(d).__setitem__("weights_p", [[0.0, 0.0]] * 5))
js("weights_flat.json", lambda d: dmp(d).__setitem__("weights_o", [0.0] * 15))
js("weights_null.json", lambda d: dmp(d)["weights_p"][0].__setitem__(0, None))
js("weights_huge.json", lambda d: dmp(d).__setitem__("weights_p", [[1e308, -1e308, 1e308]] * 5))
js("goal_short.json", lambda d: dmp(d).__setitem__("goal_p", [0.1, 0.0]))
js("zero_quaternion.json", lambda d: dmp(d).__setitem__("goal_o_wxyz", [0.0, 0.0, 0.0, 0.0]))
js("norm2_quaternion.json", lambda d: dmp(d).__setitem__("q0_wxyz", [2.0, 0.0, 0.0, 0.0]))
js("nan_literal.json", text=json.dumps(good).replace('"tau": 2.0', '"tau": NaN'))
js("big_number.json", text=json.dumps(good).replace('"tau": 2.0', '"tau": 1e999'))
js("dmps_object.json", lambda d: d.__setitem__("dmps", {"a": 1}))
with open("binary.json", "wb") as f:
    f.write(bytes(np.random.default_rng(2).integers(0, 256, 4096, dtype=np.uint8)))
with open("bad_utf8.json", "wb") as f:
    f.write(json.dumps(good).replace('"truth"', '"tr\\u00ffth"').encode().replace(b"\\u00ff", b"\xff"))

# Query tables (lwr-generalize --queries, --query-table).
csv("queries_empty.csv", [])
csv("queries_text.csv", ["s0", "abc"])
csv("queries_nan.csv", ["s0", "nan"])
csv("queries_huge.csv", ["s0", "1e308"])
csv("queries_wrong_dim.csv", ["s0,s1", "1,2"])
csv("queries_dup.csv", ["s0,s0", "1,2"])
csv("table_missing_demo.csv", ["demo,s0", "demo_00,0"])
csv("table_dup_demo.csv", ["demo,s0", "demo_00,0", "demo_00,1", "demo_01,45", "demo_02,90"])
csv("table_text.csv", ["demo,s0", "demo_00,zero", "demo_01,45", "demo_02,90"])

# NumPy .npy arrays (read with --quat-order xyzw --rate 20): broken headers, other dtypes and
# shapes, dimensions that claim more than the file holds, NaN.
poses = np.tile([0.0, 0, 0, 0, 0, 0, 1], (11, 1))
def npy(name, header, data=b""):
    header += " " * (63 - (10 + len(header)) % 64) + "\n"
    open(name, "wb").write(b"\x93NUMPY\x01\x00" + len(header).to_bytes(2, "little") +
                           header.encode() + data)
np.save("npy_good.npy", poses)
good_npy = open("npy_good.npy", "rb").read()
open("npy_truncated_header.npy", "wb").write(good_npy[:40])
open("npy_truncated_data.npy", "wb").write(good_npy[:-8])
open("npy_signature_only.npy", "wb").write(b"\x93NUMPY")
npy("npy_huge_dims.npy", "{'descr': '<f8', 'fortran_order': False, 'shape': (4611686018427387904, 7), }")
npy("npy_overflow_dims.npy", "{'descr': '<f8', 'fortran_order': False, 'shape': (99999999999999999999999, 7), }")
npy("npy_product_overflow.npy", "{'descr': '<f8', 'fortran_order': False, 'shape': (4294967296, 4294967296, 7), }")
npy("npy_negative_dim.npy", "{'descr': '<f8', 'fortran_order': False, 'shape': (-1, 7), }")
npy("npy_zero_dim.npy", "{'descr': '<f8', 'fortran_order': False, 'shape': (0, 7), }")
npy("npy_garbage_header.npy", "{'descr': '<f8', 'fortran_order': Maybe, 'shape': (11, 7), }", poses.tobytes())
npy("npy_unclosed.npy", "{'descr': '<f8, 'fortran_order': False", poses.tobytes())
npy("npy_missing_key.npy", "{'descr': '<f8', 'shape': (11, 7), }", poses.tobytes())
npy("npy_object.npy", "{'descr': '|O', 'fortran_order': False, 'shape': (11, 7), }", poses.tobytes())
open("npy_header_length.npy", "wb").write(b"\x93NUMPY\x02\x00\xff\xff\xff\x7f{")
open("npy_version9.npy", "wb").write(b"\x93NUMPY\x09\x00" + good_npy[8:])
np.save("npy_int.npy", poses.astype(np.int32))
np.save("npy_shape.npy", np.zeros((11, 4)))
np.save("npy_4d.npy", np.zeros((2, 2, 11, 7)))
np.save("npy_nan.npy", np.where(np.arange(7) == 6, np.nan, poses))
np.save("npy_zero_quaternion.npy", np.zeros((11, 7)))
np.save("npy_single_sample.npy", poses[:1])

# robomimic datasets: truncated, no demos, other names, shapes, lengths, NaN, a shape that
# claims far more than is stored.
def robomimic(name, edit):
    with h5py.File(name, "w") as f:
        g = f.create_group("data/demo_0")
        d = {"obs/robot0_eef_pos": np.zeros((11, 3)),
             "obs/robot0_eef_quat": np.tile([0.0, 0, 0, 1], (11, 1))}
        edit(f, g, d)
        for k, v in d.items():
            if v is not None: g[k] = v
robomimic("rm_good.hdf5", lambda f, g, d: None)
rm = open("rm_good.hdf5", "rb").read()
open("rm_truncated.hdf5", "wb").write(rm[: len(rm) // 2])
robomimic("rm_no_demos.hdf5", lambda f, g, d: [d.clear(), f["data"].__delitem__("demo_0")])
robomimic("rm_other_name.hdf5", lambda f, g, d: f.create_group("data/episode_1"))
robomimic("rm_missing_quat.hdf5", lambda f, g, d: d.__setitem__("obs/robot0_eef_quat", None))
robomimic("rm_wrong_shape.hdf5", lambda f, g, d: d.__setitem__("obs/robot0_eef_pos", np.zeros((11, 2))))
robomimic("rm_wrong_length.hdf5", lambda f, g, d: d.__setitem__("obs/robot0_eef_pos", np.zeros((7, 3))))
robomimic("rm_nan.hdf5", lambda f, g, d: d["obs/robot0_eef_pos"].__setitem__((3, 0), np.nan))
robomimic("rm_zero_quaternion.hdf5", lambda f, g, d: d["obs/robot0_eef_quat"].__setitem__(4, [0, 0, 0, 0]))
robomimic("rm_string.hdf5", lambda f, g, d: d.__setitem__("obs/robot0_eef_pos", np.array([[b"a"] * 3] * 11)))
robomimic("rm_huge_claim.hdf5", lambda f, g, d: [d.__setitem__("obs/robot0_eef_pos", None),
    g.create_dataset("obs/robot0_eef_pos", shape=(1 << 36, 3), dtype="f8", chunks=(1024, 3))])

# ROS CSV (read with --columns ros-pose): stamps that are not integers, nanoseconds out of range.
R1 = ("%time,field.header.seq,field.header.stamp,field.header.frame_id,field.pose.position.x,"
      "field.pose.position.y,field.pose.position.z,field.pose.orientation.x,"
      "field.pose.orientation.y,field.pose.orientation.z,field.pose.orientation.w")
ros_row = lambda k, stamp: "%d,%d,%s,base,0,0,0,0,0,0,1" % (k, k, stamp)
csv("ros1_float_stamp.csv", [R1] + [ros_row(k, "1.5e18") for k in range(5)])
csv("ros1_stamp_overflow.csv", [R1] + [ros_row(k, "99999999999999999999") for k in range(5)])
csv("ros1_missing_orientation.csv", [R1.rsplit(",", 1)[0]] + [ros_row(k, k).rsplit(",", 1)[0] for k in range(5)])
csv("ros2_nanosec.csv", ["1700000000,%d,,0,0,0,0,0,0,1" % (k * 10**9) for k in range(5)])
csv("ros2_sec_overflow.csv", ["99999999999999999999,0,,0,0,0,0,0,0,1" for k in range(5)])
csv("ros2_short_row.csv", ["1700000000,%d,,0,0,0,0,0,0,1" % k for k in range(4)] + ["1700000000,9,,0,0"])

# Manifests (cdmp-fit and lwr-generalize --manifest): empty, another layout, missing files, a
# query index of a billion, text for a query.
csv("manifest_empty.csv", [])
csv("manifest_no_file.csv", ["name,s0", "a,1"])
csv("manifest_missing.csv", ["file,s0", "no-such-file.csv,1"])
csv("manifest_query_index.csv", ["file,s924988498", "../good.csv,1"])
csv("manifest_text.csv", ["file,s0", "../good.csv,zero"])
csv("manifest_itself.csv", ["file,s0", "manifest_itself.csv,1"])
PY

# run_case STATUS REGEX CMD...: one hostile run. Out-of-time, a crash (a signal), a second line
# on stderr, an output or temporary file left behind, or too much memory fail the test.
max_rss_kb=0
max_rss_case=""
failures=0
bad() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }
declare -A baseline_cache=()
baseline_kb() {
  if [ -z "${baseline_cache[$1]:-}" ]; then
    "$gnu_time" -f '%M' -o baseline.txt "$1" --version >/dev/null 2>&1 || true
    baseline_cache[$1]=$(tail -n1 baseline.txt)
  fi
  echo "${baseline_cache[$1]}"
}

run_case() {
  local want=$1 regex=$2; shift 2
  local input_bytes=0 arg
  for arg in "$@"; do [ -f "$arg" ] && input_bytes=$((input_bytes + $(stat -c %s "$arg"))); done
  rm -rf out && mkdir out
  local got=0
  (cd out && timeout 120 "$gnu_time" -f '%M' -o ../rss.txt "$@" <"${STDIN_FILE:-/dev/null}" \
    >../last.out 2>../last.err) || got=$?
  [ "$got" -ne 124 ] || { bad "'$*' did not finish in 120 s"; return 0; }
  if grep -q "^Command terminated by signal" rss.txt; then bad "'$*' was killed by a signal"; return 0; fi
  [[ $got =~ ^($want)$ ]] || { bad "'$*' exited $got, expected $want: $(head -c 300 last.err)"; return 0; }
  local lines
  lines=$(wc -l <last.err)
  [ "$lines" -eq 1 ] || { bad "'$*': expected one line on stderr, got $lines: $(head -c 300 last.err)"; return 0; }
  grep -Eq -- "^$1: error: .*($regex)" last.err || bad "'$*': stderr does not name '$regex': $(cat last.err)"
  [ -z "$(ls -A out)" ] || bad "'$*' left files behind: $(ls -A out)"
  [ ! -s last.out ] || bad "'$*' wrote to stdout: $(head -c 200 last.out)"
  local rss
  rss=$(tail -n1 rss.txt)
  # Bound: the tool's own footprint (its --version run: libraries, and the shadow memory of a
  # sanitizer build), plus 64 MB, plus 4 times the input.
  baseline_kb "$1" >/dev/null  # fills the cache in this shell
  local bound_kb=$((baseline_cache[$1] + 65536 + 4 * input_bytes / 1024))
  [ "$rss" -le "$bound_kb" ] || bad "'$*' used $rss kB at peak, more than $bound_kb kB for $input_bytes bytes of input"
  if [ "$rss" -gt "$max_rss_kb" ]; then max_rss_kb=$rss; max_rss_case="$*"; fi
  echo "$rss kB  $*" >>rss-all.txt
  return 0
}

C=$CDMP_TMP/cases
# run_ok CMD... OUTPUT: a hostile but valid input: exit 0 and an output without inf or nan.
run_ok() {
  local output=${*: -1}
  rm -f "$output"
  local got=0
  timeout 120 "$@" >last.out 2>last.err || got=$?
  [ "$got" -eq 0 ] || { bad "'$*' exited $got, expected 0: $(head -c 300 last.err)"; return 0; }
  [ -s "$output" ] || { bad "'$*' wrote no $output"; return 0; }
  # Not "grep -v | grep -q": under pipefail, the first grep dies of SIGPIPE once the second has
  # its match, and the check passed exactly when it should fail.
  if grep -v '^#' "$output" | grep -Eic '(^|,)[-+]?(inf|nan)' >/dev/null; then
    bad "'$*' wrote inf or nan"
  fi
  return 0
}
expect_status 0 lwr-generalize db.h5 --query 30 -N 5 -o gen.json
# Trajectory readers (CSV, HDF5) through every tool that reads trajectories.
trajectory_cases=(
  empty.csv header_only.csv comments_only.csv missing_columns.csv no_quaternion.csv
  duplicate_columns.csv text_in_number.csv number_then_text.csv short_row.csv long_row.csv
  nan.csv inf.csv nan_time.csv huge.csv huge_mixed.csv overflow_literal.csv time_decreasing.csv
  time_duplicated.csv time_huge.csv single_sample.csv query_index_huge.csv zero_quaternion.csv norm2_quaternion.csv
  quaternion_nan.csv million_columns.csv million_fields_row.csv long_line.csv long_comment.csv
  binary.csv nul_bytes.csv crlf_text.csv
  truncated.h5 signature_only.h5 corrupted.h5 other_layout.h5 empty_group.h5 newer_version.h5
  wrong_format_name.h5 string_time.h5 wrong_shape.h5 wrong_length.h5 missing_orientation.h5
  nan_position.h5 huge_position.h5 zero_quaternion.h5 norm2_quaternion.h5 time_decreasing.h5
  single_sample.h5 empty_datasets.h5 scalar_time.h5 int_time.h5)
for case in "${trajectory_cases[@]}"; do
  name=${case//./\\.}
  if [ "$case" = time_huge.csv ]; then
    # A movement of 1e308 s is not in seconds (issue 13: over an hour) unless --time-unit s
    # says so. Then two samples 1e308 s apart cover good.csv's time span: a valid comparison,
    # and the error the other way round names good.csv, the file that does not cover.
    run_case 2 "$name.*more than an hour" quat-diff ../good.csv "$C/$case"
    run_ok quat-diff --time-unit s good.csv "$C/$case" --per-sample per-sample.csv
    run_case 2 "good\\.csv" quat-diff --time-unit s "$C/$case" ../good.csv
    run_case 1 "$name.*more than an hour" cdmp-fit "$C/$case" -o fit.json
    run_case 1 "$name" cdmp-fit --time-unit s "$C/$case" -o fit.json
    continue
  fi
  case $case in
    huge.csv | huge_mixed.csv | huge_position.h5)
      # Finite values whose finite differences overflow: quat-diff compares them with scaled
      # norms and sums (no distance may overflow to inf); the fit fails with exit 1 and says the
      # derivatives overflow, at which sample.
      timeout 60 quat-diff "$C/$case" good.csv --per-sample per-sample.csv >qd.out 2>qd.err ||
        bad "quat-diff $case good.csv failed: $(head -c 300 qd.err)"
      if grep -qi inf qd.out per-sample.csv; then
        bad "quat-diff $case good.csv writes inf distances"
      fi
      run_case 1 "$name.*overflow \\(not finite\\) at sample" cdmp-fit "$C/$case" -o fit.json
      run_case 1 "$name" lwr-generalize "$C/$case" --query 30 -o gen.json
      run_case 1 "$name" cdmp-run "$C/$case" -o run.csv
      continue
      ;;
  esac
  run_case 1 "$name" cdmp-fit "$C/$case" -o fit.json
  run_case 2 "$name" quat-diff "$C/$case" ../good.csv
  run_case 2 "$name" quat-diff ../good.csv "$C/$case"
  run_case 1 "$name" lwr-generalize "$C/$case" --query 30 -o gen.json
  run_case 1 "$name" cdmp-run "$C/$case" -o run.csv
  run_case 1 "$name" cdmp-plot "$C/$case" -o plot.png
done
# The foreign readers, each with the options it needs: .npy arrays (--quat-order, --rate),
# robomimic datasets, ROS CSV (--columns ros-pose).
foreign_cases=(
  npy_truncated_header.npy npy_truncated_data.npy npy_signature_only.npy npy_huge_dims.npy
  npy_overflow_dims.npy npy_product_overflow.npy npy_negative_dim.npy npy_zero_dim.npy
  npy_garbage_header.npy npy_unclosed.npy npy_missing_key.npy npy_object.npy
  npy_header_length.npy npy_version9.npy npy_int.npy npy_shape.npy npy_4d.npy npy_nan.npy
  npy_zero_quaternion.npy npy_single_sample.npy
  rm_truncated.hdf5 rm_no_demos.hdf5 rm_other_name.hdf5 rm_missing_quat.hdf5 rm_wrong_shape.hdf5
  rm_wrong_length.hdf5 rm_nan.hdf5 rm_zero_quaternion.hdf5 rm_string.hdf5 rm_huge_claim.hdf5
  ros1_float_stamp.csv ros1_stamp_overflow.csv ros1_missing_orientation.csv ros2_nanosec.csv
  ros2_sec_overflow.csv ros2_short_row.csv)
for case in "${foreign_cases[@]}"; do
  name=${case//./\\.}
  case $case in
    npy_*) opts=(--quat-order xyzw --rate 20) ;;
    ros*) opts=(--columns ros-pose) ;;
    *) opts=() ;;
  esac
  run_case 1 "$name" cdmp-fit "${opts[@]}" "$C/$case" -o fit.json
  run_case 2 "$name" quat-diff "${opts[@]}" "$C/$case" ../good.csv
  run_case 1 "$name" lwr-generalize "${opts[@]}" "$C/$case" --query 30 -o gen.json
done
for case in manifest_empty.csv manifest_no_file.csv manifest_missing.csv \
  manifest_query_index.csv manifest_text.csv manifest_itself.csv; do
  run_case 1 "${case//./\\.}|no-such-file" cdmp-fit --manifest "$C/$case" -o fit.json
  run_case 1 "${case//./\\.}|no-such-file" lwr-generalize --manifest "$C/$case" --query 30 -o gen.json
done
STDIN_FILE="$C/npy_huge_dims.npy" run_case 1 "<stdin>" cdmp-fit --quat-order xyzw --rate 20 - -o fit.json
STDIN_FILE="$C/rm_huge_claim.hdf5" run_case 1 "<stdin>" cdmp-fit - -o fit.json
# The good ones read.
run_ok cdmp-fit -N 5 --quat-order xyzw --rate 20 "$C/npy_good.npy" -o fit.json
run_ok cdmp-fit -N 5 "$C/rm_good.hdf5" -o fit.json

# By pipe: the place is <stdin>.
for case in header_only.csv nan.csv truncated.h5 corrupted.h5 binary.csv deep_nesting.json; do
  STDIN_FILE="$C/$case" run_case 1 "<stdin>" cdmp-fit - -o fit.json
  STDIN_FILE="$C/$case" run_case 1 "<stdin>" lwr-generalize - --query 30 -o gen.json
  STDIN_FILE="$C/$case" run_case 1 "<stdin>" cdmp-run - -o run.csv
  STDIN_FILE="$C/$case" run_case 2 "<stdin>" quat-diff - ../good.csv
done

# The JSON DMP reader.
json_cases=(
  empty.json not_json.json array_top.json deep_nesting.json deep_nesting_object.json
  newer_version.json version_string.json wrong_format.json missing_dmps.json empty_dmps.json
  unknown_key.json unknown_dmp_key.json missing_tau.json tau_string.json tau_negative.json
  tau_zero.json n_float.json n_mismatch.json n_huge.json weights_shape.json
  weights_flat.json weights_null.json goal_short.json zero_quaternion.json
  norm2_quaternion.json nan_literal.json big_number.json dmps_object.json binary.json bad_utf8.json)
for case in "${json_cases[@]}"; do
  run_case 1 "${case//./\\.}" cdmp-run "$C/$case" -o run.csv
  run_case 1 "${case//./\\.}" cdmp-run "$C/$case" -o run.h5
  run_case 1 "${case//./\\.}" cdmp-plot "$C/$case" -o plot.svg
done
# tau = 1e308 cannot be integrated at the default dt: with no timing option given, the file's tau
# is at fault (exit 1, naming the file and the DMP); with --dt the command line is (exit 2).
run_case 1 "tau_huge\\.json: DMP 'truth': .*tau 1e\\+308" cdmp-run "$C/tau_huge.json" -o run.csv
run_case 2 "DMP 'truth': .*tau 1e\\+308" cdmp-run "$C/tau_huge.json" --dt 0.001 -o run.csv
run_case 1 "tau_huge\\.json: DMP 'truth': .*tau 1e\\+308" cdmp-plot "$C/tau_huge.json" -o plot.png
# Huge but finite weights overflow the rollout's accelerations: an error naming the file, the DMP
# and the sample (they were written as inf, exit 0, and run_ok's check did not see it).
run_case 1 "weights_huge\\.json: DMP 'truth': the rollout overflows \\(not finite\\) at t = 0\\.247 s" \
  cdmp-run "$C/weights_huge.json" -o run.csv
# JSON given where trajectories are expected, and the other way round.
run_case 1 "good\.json" cdmp-fit ../good.json -o fit.json
run_case 2 "good\.json" quat-diff ../good.json ../good.csv

# Query tables of lwr-generalize.
for case in queries_empty.csv queries_text.csv queries_nan.csv queries_huge.csv \
  queries_wrong_dim.csv queries_dup.csv; do
  run_case 1 "${case//./\\.}" lwr-generalize ../db.h5 -N 5 --queries "$C/$case" -o gen.json
done
for case in table_missing_demo.csv table_dup_demo.csv table_text.csv queries_empty.csv; do
  run_case 1 "${case//./\\.}" lwr-generalize ../db.csv -N 5 --query-table "$C/$case" --query 30 -o gen.json
done

# make-synthetic reads no files; its hostile input is its numbers: usage errors (exit 2).
for args in "--start 0,0,0,0" "--axis 0,0,0" "--duration 1e308" "--rate 1e308" "--duration nan" \
  "--angle-max inf" "--truth nan" "--count 1000000000"; do
  # shellcheck disable=SC2086
  run_case 2 "." make-synthetic slerp $args -o db.h5
done
# Documented as normalized, and huge but finite: valid, and no inf in the output.
run_ok make-synthetic slerp --start 2,0,0,0 -o syn.csv
run_ok make-synthetic slerp --translation 1e300,0,0 -o syn.csv

[ "$failures" -eq 0 ] || fail "$failures hostile cases failed (above)"
echo "hostile: all checks passed; peak RSS $max_rss_kb kB ($max_rss_case)"
# Not "sort | head": under pipefail, sort dies of SIGPIPE once head has its five lines.
sort -rn -o rss-sorted.txt rss-all.txt
head -n 5 rss-sorted.txt
