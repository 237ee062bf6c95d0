# An HDF5 database written by make-synthetic reads in Python with h5py, knowing only the man page
# (cdmp-formats(5)): root attributes, one group per demo in order, dataset shapes, unit quaternions.
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

[ -x "$CDMP_BIN/make-synthetic" ] ||
  fail "make-synthetic is not built in $CDMP_BIN (this test needs it to write the database)"

python=$(python_with_h5py)

expect_status 0 make-synthetic slerp --count 3 -o db.h5
[ -s db.h5 ] || fail "make-synthetic wrote no db.h5"

"$python" - db.h5 <<'PY' || fail "h5py could not read db.h5 as cdmp-formats(5) describes it"
import sys
import h5py
import numpy as np

def text(value):
    return value.decode() if isinstance(value, bytes) else str(value)

with h5py.File(sys.argv[1], "r") as f:
    assert text(f.attrs["format"]) == "cdmp-trajectories", f.attrs["format"]
    assert int(f.attrs["version"]) == 1, f.attrs["version"]
    assert text(f.attrs["quaternion_order"]) == "wxyz", f.attrs["quaternion_order"]
    assert "make-synthetic" in text(f.attrs["command"]), f.attrs["command"]
    names = list(f.keys())
    assert len(names) == 3, names
    dims = set()
    for name in names:
        demo = f[name]
        assert isinstance(demo, h5py.Group), name
        t = demo["time"][...]
        assert t.ndim == 1 and t.size >= 2, (name, t.shape)
        assert np.all(np.diff(t) > 0), name
        assert demo["position"].shape == (t.size, 3), (name, demo["position"].shape)
        q = demo["orientation"][...]
        assert q.shape == (t.size, 4), (name, q.shape)
        norms = np.linalg.norm(q, axis=1)
        assert np.all(np.abs(norms - 1.0) < 1e-9), (name, norms.min(), norms.max())
        for optional in ("velocity", "acceleration", "angular_velocity", "angular_acceleration"):
            if optional in demo:
                assert demo[optional].shape == (t.size, 3), (name, optional)
        if "query" in demo.attrs:
            dims.add(np.atleast_1d(demo.attrs["query"]).shape)
    assert len(dims) <= 1, dims
print("ok")
PY
echo "h5py read db.h5: 3 demos, shapes and unit quaternions as documented"
