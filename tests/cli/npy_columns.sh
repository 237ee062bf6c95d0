# NumPy arrays of other widths than 7 (man/cdmp-formats.5, NUMPY ARRAYS): columns named 0 .. W-1,
# mapped by --columns and skipped by --ignore-columns as a CSV's are; a time column in seconds or in
# integral nanoseconds (float64, as numpy stores a stamp beside poses); a gripper column; M x T x W.
# Each must read as the CSV of the same numbers; an array of another width without --columns, an
# unmapped column, no time and no --rate, and a stamp that is no integer are one-line errors.
# And a .npy on standard input is read only as far as its header says (a stream is not held whole).
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"
py=$(python_with_h5py)

"$py" - <<'PY'
import numpy as np
rng = np.random.default_rng(11)
M, T = 2, 80
pos = np.cumsum(rng.normal(0, 0.01, (M, T, 3)), axis=1)
angle = np.linspace(0, 1.0, T)
axis = np.array([0.6, 0.0, 0.8])
wxyz = np.zeros((M, T, 4))
for m in range(M):
    half = (angle + 0.2 * m) / 2
    wxyz[m, :, 0] = np.cos(half)
    wxyz[m, :, 1:] = np.sin(half)[:, None] * axis
xyzw = wxyz[:, :, [1, 2, 3, 0]]
# 50 Hz stamps in ns from the epoch: 2e7 ns steps are multiples of 256, so every stamp is a
# float64 integer exactly (as a recording's int64 stamps are once numpy stacks them with poses).
ns = 1_700_000_000_000_000_000 + 20_000_000 * np.arange(T)
seconds = 0.02 * np.arange(T)
gripper = rng.uniform(0, 0.08, (M, T, 1))

def csv(path, demos, stamp, header):
    """A CSV of the demos' poses (w, x, y, z), each row led by the demo's name and `stamp(j)`."""
    with open(path, "w") as f:
        f.write(("demo," if len(demos) > 1 else "") + header + "px,py,pz,qw,qx,qy,qz\n")
        for m in demos:
            for j in range(T):
                values = [repr(float(v)) for v in list(pos[m, j]) + list(wxyz[m, j])]
                f.write((f"demo_{m}," if len(demos) > 1 else "") + stamp(j) + ",".join(values) + "\n")

def one(m, stamp):
    return np.concatenate([stamp[:, None], pos[m], xyzw[m], gripper[m]], axis=1)

np.save("seconds.npy", one(0, seconds))                       # t, x, y, z, qx, qy, qz, qw, gripper
np.save("ns.npy", one(0, ns.astype(np.float64)))
np.save("many.npy", np.stack([one(m, ns.astype(np.float64)) for m in range(M)]).astype("<f8"))
np.save("wxyz-first.npy", np.concatenate([wxyz[0], pos[0]], axis=1))   # T x 7, another order
np.save("eight.npy", one(0, seconds)[:, :8])
bad = one(0, ns.astype(np.float64))
bad[5, 0] = 12.5  # not a whole number of ns
np.save("half-ns.npy", bad)
csv("one.csv", [0], lambda j: repr(float(seconds[j])) + ",", "t,")
csv("one-no-t.csv", [0], lambda j: "", "")
csv("one-ns.csv", [0], lambda j: str(int(ns[j])) + ",", "stamp,")
csv("many-ns.csv", range(M), lambda j: str(int(ns[j])) + ",", "stamp,")
PY

cols='--columns 0=t,1=px,2=py,3=pz,4=qx,5=qy,6=qz,7=qw --ignore-columns 8'
cols_ns='--columns 0=t.ns,1=px,2=py,3=pz,4=qx,5=qy,6=qz,7=qw --ignore-columns 8'
fit() { cdmp-fit -N 20 --no-provenance "$@"; }
fit1() { fit --name d "$@"; }  # one demo, named alike whatever its file

# Seconds in column 0, the gripper skipped: the same DMP as the CSV of the same numbers.
expect_status 0 fit1 $cols seconds.npy -o seconds.json
expect_status 0 fit1 one.csv -o one.json
cmp seconds.json one.json || fail "a T x 9 .npy with --columns reads another demo than its CSV"
# Nanosecond stamps stored as float64 integers, as t.ns: the same as the CSV's integer stamps.
expect_status 0 fit1 $cols_ns ns.npy -o ns.json
expect_status 0 fit1 --columns stamp=t.ns one-ns.csv -o one-ns.json
cmp ns.json one-ns.json || fail "t.ns from a .npy column reads other times than from a CSV"
# M x T x 9: demos demo_0, demo_1, each as the CSV's.
expect_status 0 fit $cols_ns many.npy -o many.json
expect_status 0 fit --columns stamp=t.ns many-ns.csv -o many-csv.json
cmp many.json many-csv.json || fail "an M x T x 9 .npy with --columns reads other demos"
# A T x 7 array in another column order, named by number (no --quat-order needed: qw.. are named).
expect_status 0 fit1 --rate 50 --columns 0=qw,1=qx,2=qy,3=qz,4=px,5=py,6=pz wxyz-first.npy \
  -o wxyz-first.json
expect_status 0 fit1 --rate 50 one-no-t.csv -o one-rate.json
cmp wxyz-first.json one-rate.json || fail "a T x 7 .npy in another order is misread"
# The same through a pipe: read as far as its header says.
expect_status 0 fit1 $cols - -o stdin.json <seconds.npy
cmp stdin.json one.json || fail "a .npy on stdin reads another demo"

# Errors, one line each, naming the file.
expect_status 1 fit eight.npy -o /dev/null
expect_err_match "^cdmp-fit: error: eight\.npy: array of shape \(80 x 8\); one of 7 columns is x, y, z and the quaternion, any other is read by column number: name its columns with --columns"
expect_status 1 fit --columns 0=t,1=px,2=py,3=pz,4=qx,5=qy,6=qz,7=qw seconds.npy -o /dev/null
expect_err_match "^cdmp-fit: error: seconds\.npy: unknown column '8'.*--ignore-columns"
expect_status 2 fit --columns 1=px,2=py,3=pz,4=qx,5=qy,6=qz,7=qw --ignore-columns 0,8 seconds.npy \
  -o /dev/null
expect_err_match "^cdmp-fit: error: seconds\.npy: no column of the \.npy array is mapped to the time"
expect_status 1 fit $cols_ns half-ns.npy -o /dev/null
expect_err_match "^cdmp-fit: error: half-ns\.npy, sample 5: column 0: .* is not an integer"
expect_status 2 fit $cols --rate 50 seconds.npy -o /dev/null
expect_err_match "^cdmp-fit: error: --rate is for files without time stamps; seconds\.npy has a time column"

# A stream whose header declares more data than the bound of a stream is refused at its header,
# before any of it is read; one that goes on beyond its array is refused there, not read to its end.
"$py" - <<'PY'
header = "{'descr': '<f8', 'fortran_order': False, 'shape': (100000000, 7), }"
header += " " * (63 - (10 + len(header)) % 64) + "\n"
open("big-header.npy", "wb").write(b"\x93NUMPY\x01\x00" + len(header).to_bytes(2, "little") +
                                   header.encode())
PY
expect_status 1 env CDMP_SPOOL_MAX_MIB=1 cdmp-fit --quat-order xyzw --rate 20 - -o /dev/null \
  < <(cat big-header.npy /dev/zero)
expect_err_match "^cdmp-fit: error: <stdin>: its .npy header declares 5600000128 bytes, more than the 1 MiB"
expect_status 1 fit $cols - -o /dev/null < <(cat seconds.npy /dev/zero)
expect_err_match "^cdmp-fit: error: <stdin>: more bytes than the 5888 of the .npy array"

# Structured arrays (numpy's records, as DataFrame.to_records writes them): fields by name, int64
# nanosecond stamps read exactly (these are not multiples of 256: a float64 would round them),
# float32 quaternion fields, pandas' index field skipped with a note, padding of an aligned dtype,
# datetime64[ns] stamps, M x T records; the same demo as the CSV of the same numbers.
"$py" - <<'PY'
import numpy as np
rng = np.random.default_rng(5)
M, T = 2, 60
ns = 1_700_000_000_000_000_001 + 16_666_667 * np.arange(T)   # 60 Hz, odd: no float64 holds them
pos = np.cumsum(rng.normal(0, 0.01, (M, T, 3)), axis=1)
half = np.linspace(0, 0.5, T)
quat = np.stack([np.zeros(T), np.sin(half), np.zeros(T), np.cos(half)], axis=1).astype("<f4")
fields = [("index", "<i8"), ("timestamp", "<i8"), ("x", "<f8"), ("y", "<f8"), ("z", "<f8"),
          ("qx", "<f4"), ("qy", "<f4"), ("qz", "<f4"), ("qw", "<f4"), ("gripper", "<f8")]
def records(m, dtype):
    r = np.zeros(T, dtype=dtype)
    r["index"] = np.arange(T)
    r["timestamp"] = ns
    for k, axis in enumerate("xyz"):
        r[axis] = pos[m, :, k]
    for k, c in enumerate(["qx", "qy", "qz", "qw"]):
        r[c] = quat[:, k]
    r["gripper"] = rng.uniform(0, 0.08, T)
    return r
np.save("records.npy", records(0, fields))
aligned = np.dtype([("flag", "u1")] + fields, align=True)   # padding after the byte: '|V7'
assert any(name == "" for name, *_ in aligned.descr)
np.save("aligned.npy", records(0, aligned))
dated = np.zeros(T, dtype=[("time", "<M8[ns]"), ("px", "<f8"), ("py", "<f8"), ("pz", "<f8"),
                           ("qw", "<f8"), ("qx", "<f8"), ("qy", "<f8"), ("qz", "<f8")])
dated["time"] = ns.astype("datetime64[ns]")
for k, axis in enumerate(["px", "py", "pz"]):
    dated[axis] = pos[0, :, k]
for k, c in enumerate(["qx", "qy", "qz", "qw"]):
    dated[c] = quat[:, k]
np.save("dated.npy", dated)
np.save("dated-us.npy", dated.astype([(n, "<M8[us]" if n == "time" else t) for n, t in dated.dtype.descr]))
np.save("records-many.npy", np.stack([records(m, fields) for m in range(M)]))
np.save("subarray.npy", np.zeros(T, dtype=[("t", "<f8"), ("pos", "<f8", (3,))]))
with open("records.csv", "w") as f:
    f.write("demo,stamp,px,py,pz,qw,qx,qy,qz\n")
    for m in range(M):
        for j in range(T):
            q = [repr(float(v)) for v in (quat[j, 3], quat[j, 0], quat[j, 1], quat[j, 2])]
            f.write(f"demo_{m},{int(ns[j])}," + ",".join(repr(float(v)) for v in pos[m, j]) +
                    "," + ",".join(q) + "\n")
PY
head -n $((1 + 60)) records.csv | cut -d, -f2- >records-one.csv
rec='--columns timestamp=t.ns,x=px,y=py,z=pz --ignore-columns gripper'
expect_status 0 fit1 --columns stamp=t.ns records-one.csv -o records-csv.json
expect_status 0 fit1 $rec records.npy -o records.json
cmp records.json records-csv.json || fail "a structured array reads another demo than its CSV"
grep -q "note: records\.npy: field 'index' holds 0 to 59, pandas' index: skipped" last.err ||
  fail "no note for the pandas index field"
expect_status 0 fit1 $rec --ignore-columns flag aligned.npy -o aligned.json
cmp aligned.json records-csv.json || fail "an aligned structured array (with padding) is misread"
expect_status 0 fit1 --columns time=t.ns dated.npy -o dated.json
cmp dated.json records-csv.json || fail "datetime64[ns] stamps are misread"
expect_status 0 fit $rec --ignore-columns index records-many.npy -o records-many.json
expect_status 0 fit --columns stamp=t.ns records.csv -o records-many-csv.json
cmp records-many.json records-many-csv.json || fail "M x T records read other demos"
expect_status 1 fit --columns time=t.ns dated-us.npy -o /dev/null
expect_err_match "^cdmp-fit: error: dated-us\.npy: not a readable \.npy header: dtype '<M8\[us\]': a datetime64 or timedelta64 is read in nanoseconds only"
expect_status 1 fit subarray.npy -o /dev/null
expect_err_match "^cdmp-fit: error: subarray\.npy: not a readable \.npy header: field 'pos' holds an array of numbers in each record"
expect_status 2 fit --columns x=px,y=py,z=pz --ignore-columns gripper,timestamp records.npy -o /dev/null
expect_err_match "^cdmp-fit: error: records\.npy: no field of the \.npy array is the time"
expect_status 1 fit --columns timestamp=t.ns,x=px,y=py,z=pz records.npy -o /dev/null
expect_err_match "^cdmp-fit: error: records\.npy: unknown column 'gripper'"
echo "npy_columns: ok"
