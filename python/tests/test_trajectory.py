"""cdmp.Trajectory, cdmp.read and cdmp.write against the files of the tools."""

import math

import numpy as np
import pytest

import cdmp


def write_text(path, text):
    path.write_text(text)
    return path


def simple_csv(header, rows):
    return header + "\n" + "".join(",".join(map(repr, row)) + "\n" for row in rows)


def turn(j):
    """(w, x, y, z) of a rotation by 0.1 j rad about z, written out."""
    return [math.cos(0.05 * j), 0.0, 0.0, math.sin(0.05 * j)]


def test_read_hdf5_and_write_csv_give_the_tools_bytes(tool, tmp_path):
    # make-synthetic writes the same database as HDF5 and as CSV; reading the HDF5 file and
    # writing it as CSV must give the CSV file byte for byte (every number read and written
    # back to the last bit, names and queries included).
    tool("make-synthetic", "slerp", "--count", 3, "--no-provenance", "-o", tmp_path / "db.h5")
    tool("make-synthetic", "slerp", "--count", 3, "--no-provenance", "-o", tmp_path / "db.csv")
    demos = cdmp.read(tmp_path / "db.h5")
    assert [len(d) for d in demos] == [1001] * 3
    assert demos[0].query.shape == (1,) and demos[0].v is not None
    cdmp.write(tmp_path / "out.csv", demos)
    assert (tmp_path / "out.csv").read_bytes() == (tmp_path / "db.csv").read_bytes()
    # and back through HDF5 written by the module
    cdmp.write(str(tmp_path / "out.h5"), demos)
    again = cdmp.read(tmp_path / "out.h5")
    for a, b in zip(demos, again):
        assert a.name == b.name and np.array_equal(a.query, b.query)
        for member in ("t", "p", "q", "v", "a", "omega_world", "domega_world"):
            assert np.array_equal(getattr(a, member), getattr(b, member)), member


def test_trajectory_from_arrays_equals_the_file(tool, tmp_path):
    tool("make-synthetic", "slerp", "--count", 2, "--no-provenance", "-o", tmp_path / "db.csv")
    demos = cdmp.read(tmp_path / "db.csv")
    made = [cdmp.Trajectory(d.t, d.p, d.quaternions("xyzw"), quat_order="xyzw", v=d.v, a=d.a,
                            omega_world=d.omega_world, domega_world=d.domega_world,
                            name=d.name, query=d.query) for d in demos]
    cdmp.write(tmp_path / "made.csv", made)
    assert (tmp_path / "made.csv").read_bytes() == (tmp_path / "db.csv").read_bytes()
    assert np.array_equal(made[0].q, demos[0].q)
    assert np.array_equal(demos[0].quaternions("xyzw"), np.roll(demos[0].q, -1, axis=1))


def test_reader_options(tmp_path):
    rows = [[0.01 * j, 0.1 * j, 0.0, 0.0] + turn(j) for j in range(5)]
    generic = write_text(tmp_path / "generic.csv", simple_csv("t,px,py,pz,q0,q1,q2,q3", rows))
    with pytest.raises(ValueError, match="quat"):
        cdmp.read(generic)  # the order of q0..q3 is never guessed
    wxyz = cdmp.read(generic, quat_order="wxyz")[0]
    assert np.array_equal(wxyz.q, np.array([r[4:] for r in rows]))
    xyzw = cdmp.read(generic, quat_order="xyzw")[0]
    assert np.array_equal(xyzw.q, np.roll(np.array([r[4:] for r in rows]), 1, axis=1))

    ms = [[10.0 * j] + r[1:] for j, r in enumerate(rows)]  # 10 ms steps, written in ms
    ms_file = write_text(tmp_path / "ms.csv", simple_csv("t,px,py,pz,qw,qx,qy,qz", ms))
    assert np.array_equal(cdmp.read(ms_file, time_unit="ms")[0].t, [0.0, 0.01, 0.02, 0.03, 0.04])
    untimed = write_text(tmp_path / "untimed.csv",
                         simple_csv("px,py,pz,qw,qx,qy,qz", [r[1:] for r in rows]))
    assert np.array_equal(cdmp.read(untimed, rate=100)[0].t, np.arange(5) / 100)
    with pytest.raises(ValueError, match="exclude each other"):
        cdmp.read(untimed, rate=100, time_unit="s")
    with pytest.raises(ValueError, match="time_unit 'h' is not one of s, ms, us, ns"):
        cdmp.read(ms_file, time_unit="h")

    off = [r[:4] + [1.001 * c for c in r[4:]] for r in rows]  # |q| = 1.001
    off_file = write_text(tmp_path / "off.csv", simple_csv("t,px,py,pz,qw,qx,qy,qz", off))
    np.testing.assert_allclose(np.linalg.norm(cdmp.read(off_file)[0].q, axis=1), 1.0, atol=1e-15)
    with pytest.raises(cdmp.DataError, match=r"off\.csv:2: quaternion norm 1\.001"):
        cdmp.read(off_file, norm_tolerance=1e-6)


def test_bad_data_raises_value_error_with_the_place(tmp_path):
    t = np.linspace(0.0, 1.0, 5)
    p = np.zeros((5, 3))
    q = np.tile([1.0, 0, 0, 0], (5, 1))
    with pytest.raises(cdmp.DataError, match=r"Trajectory 'd': t\[2\]"):
        cdmp.Trajectory([0.0, 0.5, 0.5, 0.7, 1.0], p, q, name="d")
    q_bad = q.copy()
    q_bad[3] = [0.5, 0, 0, 0]
    with pytest.raises(ValueError, match=r"Trajectory: q\[3\]: quaternion norm 0\.5"):
        cdmp.Trajectory(t, p, q_bad)
    with pytest.raises(ValueError, match=r"p must have the shape \(T, 3\), not \(5, 2\)"):
        cdmp.Trajectory(t, np.zeros((5, 2)), q)
    with pytest.raises(ValueError, match="Trajectory: p: position has 4 samples, time has 5"):
        cdmp.Trajectory(t, np.zeros((4, 3)), q)
    p_nan = p.copy()
    p_nan[1, 2] = math.nan
    with pytest.raises(ValueError, match="finite"):
        cdmp.Trajectory(t, p_nan, q)
    broken = write_text(tmp_path / "broken.csv", "t,px,py,pz,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n1,x\n")
    with pytest.raises(cdmp.DataError, match=r"broken\.csv:3"):
        cdmp.read(broken)


def test_files_that_cannot_be_read_or_written_raise_os_error(tmp_path):
    with pytest.raises(OSError, match=r"cannot open .*missing\.csv"):
        cdmp.read(tmp_path / "missing.csv")
    t = np.linspace(0.0, 1.0, 5)
    traj = cdmp.Trajectory(t, np.zeros((5, 3)), np.tile([1.0, 0, 0, 0], (5, 1)))
    with pytest.raises(OSError):
        cdmp.write(tmp_path / "no" / "such" / "folder.csv", [traj])
    assert len(traj) == 5 and traj.v is None and traj.duration == 1.0


def test_read_maps_columns_and_forces_layouts(tmp_path):
    # A spreadsheet's header with a gripper column, as cdmp-fit --columns ... --ignore-columns
    # reads it; the same numbers as cdmp's own header.
    own = tmp_path / "own.csv"
    own.write_text("t,px,py,pz,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n0.5,0.1,0,0,1,0,0,0\n"
                   "1,0.2,0,0,1,0,0,0\n")
    mine = tmp_path / "mine.csv"
    mine.write_text("time,x,y,z,qx,qy,qz,qw,gripper\n0,0,0,0,0,0,0,1,0\n0.5,0.1,0,0,0,0,0,1,1\n"
                    "1,0.2,0,0,0,0,0,1,1\n")
    with pytest.raises(cdmp.DataError, match="gripper"):
        cdmp.read(mine, columns="t=time,px=x,py=y,pz=z")
    read = cdmp.read(mine, columns="t=time,px=x,py=y,pz=z", ignore_columns="gripper")[0]
    expected = cdmp.read(own)[0]
    for member in ("t", "p", "q"):
        assert np.array_equal(getattr(read, member), getattr(expected, member)), member
    with pytest.raises(cdmp.UsageError, match="input_layout"):
        cdmp.read(own, input_layout="excel")
    with pytest.raises(ValueError):
        cdmp.read(own, input_layout="hdf5")


def test_read_ros2_recording_topic(tmp_path):
    # A ROS 2 recording (rosbag2's SQLite storage) of two PoseStamped topics: the topic keyword
    # chooses one (--topic); without it the reader refuses to guess.
    import sqlite3
    import struct

    def pose_stamped(ns, x):
        frame = b"base\0"
        body = struct.pack("<iI", ns // 10**9, ns % 10**9) + struct.pack("<I", len(frame)) + frame
        body += b"\0" * (-len(body) % 8)
        return b"\x00\x01\x00\x00" + body + struct.pack("<7d", x, 0.2, 0.3, 0, 0, 0, 1)

    path = tmp_path / "rec.db3"
    db = sqlite3.connect(path)
    db.executescript("""
      CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT, type TEXT, serialization_format TEXT);
      CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER, timestamp INTEGER,
                            data BLOB);
      INSERT INTO topics VALUES (1, '/a', 'geometry_msgs/msg/PoseStamped', 'cdr');
      INSERT INTO topics VALUES (2, '/b', 'geometry_msgs/msg/PoseStamped', 'cdr');""")
    for j in range(5):
        ns = 1_700_000_000_000_000_000 + 10**7 * j
        db.execute("INSERT INTO messages(topic_id, timestamp, data) VALUES (1, ?, ?)",
                   (ns, pose_stamped(ns, 0.1 * j)))
        db.execute("INSERT INTO messages(topic_id, timestamp, data) VALUES (2, ?, ?)",
                   (ns, pose_stamped(ns, -0.1 * j)))
    db.commit()
    db.close()
    with pytest.raises(cdmp.DataError, match="choose one with --topic"):
        cdmp.read(path)
    b = cdmp.read(path, topic="/b")[0]
    assert np.array_equal(b.p[:, 0], [-0.1 * j for j in range(5)])
    assert b.t[1] - b.t[0] == pytest.approx(0.01, abs=1e-6)
