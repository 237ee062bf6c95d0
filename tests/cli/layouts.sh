# Foreign layouts (issue 13, item 6), detected from the content and forced with --input-layout:
# robomimic HDF5 datasets (data/demo_N/obs/robot0_eef_pos and robot0_eef_quat, x y z w, no time
# stamps: --rate, default 20 Hz; demos in numerical order) and NumPy .npy arrays (T x 7 or
# M x T x 7, quaternion order by --quat-order, float32/float64, either byte order, C or Fortran
# order; --rate). The files are written here by numpy and h5py; each must read as the CSV of
# the same numbers.
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"
py=$(python_with_h5py)

# Poses of 3 demos of 60 samples: a position and a unit quaternion (w, x, y, z) per row; the
# reference CSVs hold the same doubles (repr round-trips), one per demo, without a t column.
"$py" - <<'PY'
import h5py, numpy as np
rng = np.random.default_rng(7)
M, T = 3, 60
pos = np.cumsum(rng.normal(0, 0.01, (M, T, 3)), axis=1)
angle = np.linspace(0, 1.2, T)
axis = np.array([0.0, 0.6, 0.8])
wxyz = np.zeros((M, T, 4))
for m in range(M):
    half = (angle + 0.1 * m) / 2
    wxyz[m, :, 0] = np.cos(half)
    wxyz[m, :, 1:] = np.sin(half)[:, None] * axis
xyzw = wxyz[:, :, [1, 2, 3, 0]]

def reference(path, p, q, name=None):
    with open(path, "w") as f:
        f.write(("demo," if name else "") + "px,py,pz,qw,qx,qy,qz\n")
        for j in range(p.shape[0]):
            values = [repr(float(v)) for v in list(p[j]) + list(q[j])]
            f.write((name + "," if name else "") + ",".join(values) + "\n")

# robomimic: float64 poses (robomimic stores what robosuite gives), demo groups written in an
# order that is not numerical; demo_10 holds demo 2's poses, demo_2 demo 1's.
with h5py.File("robomimic.hdf5", "w") as f:
    data = f.create_group("data")
    data.attrs["total"] = M * T
    for m, n in [(2, 10), (0, 0), (1, 2)]:
        g = data.create_group(f"demo_{n}")
        g.attrs["num_samples"] = T
        g.create_dataset("actions", data=np.zeros((T, 7)))
        g.create_dataset("obs/robot0_eef_pos", data=pos[m])
        g.create_dataset("obs/robot0_eef_quat", data=xyzw[m])
        g.create_dataset("obs/robot0_joint_pos", data=np.zeros((T, 7)))
with open("robomimic-ref.csv", "w") as f:
    f.write("demo,px,py,pz,qw,qx,qy,qz\n")
    for m, n in [(0, 0), (1, 2), (2, 10)]:
        for j in range(T):
            values = [repr(float(v)) for v in list(pos[m, j]) + list(wxyz[m, j])]
            f.write(f"demo_{n}," + ",".join(values) + "\n")

# .npy: one demo T x 7 (float64, C order, x y z w), three demos M x T x 7 (float32 big-endian,
# Fortran order, w x y z), the float32 reference holding the float32 values as doubles.
np.save("one.npy", np.concatenate([pos[0], xyzw[0]], axis=1))
reference("one-ref.csv", pos[0], wxyz[0])
many = np.asfortranarray(np.concatenate([pos, wxyz], axis=2).astype(">f4"))
np.save("many.npy", many)
with open("many-ref.csv", "w") as f:
    f.write("demo,px,py,pz,qw,qx,qy,qz\n")
    for m in range(M):
        for j in range(T):
            f.write(f"demo_{m}," + ",".join(repr(float(v)) for v in many[m, j]) + "\n")
np.save("ints.npy", np.zeros((T, 7), dtype="<i8"))
np.save("shape.npy", np.zeros((T, 6)))
np.save("nan.npy", np.where(np.arange(7) == 2, np.nan, np.concatenate([pos[0], xyzw[0]], axis=1)))
np.save("structured.npy", np.zeros(3, dtype=[("x", "<f8")]))
PY

# robomimic: detected, demos in numerical order, 20 Hz unless --rate; the CSV reference read at
# 20 Hz must be the same numbers at the same times.
expect_status 0 quat-diff --json --absolute-time robomimic.hdf5 robomimic-ref.csv \
  --tolerance-rad 0 --tolerance-m 0 --rate 20
grep -q '"interpolated": false' last.out || fail "robomimic's samples are not at 20 Hz"
cdmp-fit -N 10 --no-provenance robomimic.hdf5 -o robomimic.json
jq -r '.dmps[].name' robomimic.json | tr '\n' ' ' >names.txt
[ "$(cat names.txt)" = "demo_0 demo_2 demo_10 " ] || fail "robomimic demos out of order: $(cat names.txt)"
# tau of a demo of 60 samples at 20 Hz is 59 / 20 s; at --rate 10 twice that.
jq -e '.dmps[0].tau == 2.95' robomimic.json >/dev/null || fail "robomimic tau is not 59/20 s"
cdmp-fit -N 10 --no-provenance --rate 10 robomimic.hdf5 -o robomimic-10.json
jq -e '.dmps[0].tau == 5.9' robomimic-10.json >/dev/null || fail "--rate does not time robomimic"
expect_status 0 cdmp-fit -N 10 --no-provenance --input-layout robomimic robomimic.hdf5 -o forced.json
cmp robomimic.json forced.json || fail "--input-layout robomimic reads another database"
expect_status 0 cdmp-fit -N 10 --no-provenance - -o stdin.json <robomimic.hdf5
cmp robomimic.json stdin.json || fail "robomimic from stdin reads another database"
# cdmp's HDF5 forced as robomimic, and robomimic forced as cdmp's, are errors naming the file.
make-synthetic slerp --count 2 --no-provenance -o cdmp.h5
expect_status 1 cdmp-fit --input-layout robomimic cdmp.h5 -o /dev/null
expect_err_match "^cdmp-fit: error: cdmp\.h5: not a robomimic dataset"
expect_status 1 cdmp-fit --input-layout hdf5 robomimic.hdf5 -o /dev/null
expect_err_match "^cdmp-fit: error: robomimic\.hdf5"

# .npy
expect_status 2 quat-diff one.npy one-ref.csv --rate 20
expect_err_match "^quat-diff: error: one\.npy: the quaternion order of a \.npy array is not in the file: pass --quat-order"
expect_status 2 quat-diff one.npy one-ref.csv --quat-order xyzw
expect_err_match "^quat-diff: error: one\.npy: a \.npy array has no time stamps: pass --rate HZ"
expect_status 0 quat-diff --json --absolute-time --quat-order xyzw --rate 20 one.npy one-ref.csv \
  --tolerance-rad 0 --tolerance-m 0
grep -q '"interpolated": false' last.out || fail ".npy samples are not at --rate"
expect_status 0 quat-diff --json --absolute-time --quat-order wxyz --rate 20 many.npy \
  many-ref.csv --tolerance-rad 0 --tolerance-m 0
grep -q '"interpolated": false' last.out || fail ".npy M x T x 7 samples are not at --rate"
cdmp-fit -N 10 --no-provenance --quat-order wxyz --rate 20 many.npy -o many.json
[ "$(jq -r '[.dmps[].name] | join(" ")' many.json)" = "demo_0 demo_1 demo_2" ] ||
  fail ".npy demos are not demo_0 demo_1 demo_2"
expect_status 0 cdmp-fit -N 10 --no-provenance --quat-order wxyz --rate 20 --input-layout npy - \
  -o many-stdin.json <many.npy
cmp many.json many-stdin.json || fail ".npy from stdin reads another database"
expect_status 1 cdmp-fit -N 10 --quat-order xyzw --rate 20 ints.npy -o /dev/null
expect_err_match "^cdmp-fit: error: ints\.npy: not a readable \.npy header: dtype '<i8' is not float32 or float64"
expect_status 1 cdmp-fit -N 10 --quat-order xyzw --rate 20 shape.npy -o /dev/null
expect_err_match "^cdmp-fit: error: shape\.npy: array of shape \(60 x 6\); one of 7 columns is x, y, z and the quaternion"
# A structured array is read by its fields' names (tests/cli/npy_columns.sh): this one's x is
# not a cdmp column.
expect_status 1 cdmp-fit -N 10 --quat-order xyzw --rate 20 structured.npy -o /dev/null
expect_err_match "^cdmp-fit: error: structured\.npy: unknown column 'x'"
expect_status 1 cdmp-fit -N 10 --quat-order xyzw --rate 20 nan.npy -o /dev/null
expect_err_match "^cdmp-fit: error: nan\.npy, sample 0: .*(finite|nan)"
head -c 200 one.npy >truncated.npy
expect_status 1 cdmp-fit -N 10 --quat-order xyzw --rate 20 truncated.npy -o /dev/null
expect_err_match "^cdmp-fit: error: truncated\.npy: array of shape \(60 x 7\) of 8-byte numbers needs 3360 bytes of data; the file has [0-9]+ \(truncated\?\)"
# A header claiming 2^60 samples: refused by the size the file has, nothing allocated.
"$py" - <<'PY'
header = "{'descr': '<f8', 'fortran_order': False, 'shape': (1152921504606846976, 7), }"
header += " " * (63 - (10 + len(header)) % 64) + "\n"
open("huge.npy", "wb").write(b"\x93NUMPY\x01\x00" + len(header).to_bytes(2, "little") +
                             header.encode() + bytes(56))
PY
expect_status 1 cdmp-fit -N 10 --quat-order xyzw --rate 20 huge.npy -o /dev/null
expect_err_match "^cdmp-fit: error: huge\.npy: array of shape \(1152921504606846976 x 7\) is larger than memory"
# Writing them is not offered.
expect_status 2 make-synthetic slerp --format npy -o x.npy
echo "layouts: ok"
