# ROS 2 recordings in MCAP and SQLite files (man/cdmp-formats.5, ROS 2 RECORDINGS). The MCAP files
# are written here byte by byte as the MCAP specification and CDR lay them out (no ROS is
# installed), the SQLite ones by Python's sqlite3 with rosbag2's tables and the same CDR: a
# geometry_msgs/msg/PoseStamped topic beside a topic of another type, in chunks stored, zstd- and
# lz4-compressed (the zstd and lz4 programs), messages out of order across chunks. Each must read
# as the CSV of the same poses with the same nanosecond stamps; TransformStamped, Odometry and
# Pose topics too; and the errors (no such topic, two pose topics, a damaged chunk, a cut file)
# are one line naming the file.
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

python3 - <<'PY'
import math, struct, subprocess, zlib

T = 60
base = 1_700_000_000_123_456_789          # ns; 50 Hz: 20 ms steps
stamps = [base + 20_000_000 * j for j in range(T)]

def pose(j):
    half = 0.6 * j / (T - 1) / 2
    return (0.4 + 0.002 * j, -0.1 + 0.001 * j * j / T, 0.3, 0.0, math.sin(half), 0.0, math.cos(half))

def s(text):
    b = text.encode()
    return struct.pack("<I", len(b)) + b

def rec(op, content):
    return bytes([op]) + struct.pack("<Q", len(content)) + content

def schema(sid, name):
    return rec(0x03, struct.pack("<H", sid) + s(name) + s("ros2msg") + s("(definition)"))

def channel(cid, sid, topic):
    return rec(0x04, struct.pack("<HH", cid, sid) + s(topic) + s("cdr") + struct.pack("<I", 0))

def message(cid, seq, log, data):
    return rec(0x05, struct.pack("<HIQQ", cid, seq, log, log) + data)

class Cdr:
    def __init__(self):
        self.body = b""
    def align(self, n):
        self.body += b"\0" * (-len(self.body) % n)
    def i32(self, v): self.align(4); self.body += struct.pack("<i", v)
    def u32(self, v): self.align(4); self.body += struct.pack("<I", v)
    def f64(self, *vs):
        for v in vs:
            self.align(8); self.body += struct.pack("<d", v)
    def string(self, text):
        b = text.encode() + b"\0"
        self.u32(len(b)); self.body += b
    def bytes(self):
        return b"\x00\x01\x00\x00" + self.body

def stamped(ns, frame, p, child=None, stamp=True, header=True, covariance=False):
    c = Cdr()
    if header:
        c.i32(ns // 1_000_000_000 if stamp else 0)
        c.u32(ns % 1_000_000_000 if stamp else 0)
        c.string(frame)
    if child is not None:
        c.string(child)
    c.f64(*p)
    if covariance:
        c.f64(*([0.01] * 36))
    return c.bytes()

def chunk(records, compression):
    plain = b"".join(records)
    stored = plain
    if compression:
        stored = subprocess.run([compression, "-q", "-c"], input=plain, capture_output=True,
                                check=True).stdout
    content = struct.pack("<QQQI", 0, 0, len(plain), zlib.crc32(plain)) + s(compression) + \
        struct.pack("<Q", len(stored)) + stored
    return rec(0x06, content)

MAGIC = b"\x89MCAP0\r\n"
HEADER = rec(0x01, s("ros2") + s("cdmp test"))
END = rec(0x0F, struct.pack("<I", 0)) + rec(0x02, struct.pack("<QQI", 0, 0, 0)) + MAGIC

def joint(j):  # sensor_msgs/msg/JointState-like bytes: not a pose, skipped
    return b"\x00\x01\x00\x00" + bytes(range(40))

def recording(path, compression):
    # Chunk 1: schemas, channels and the second half; chunk 2: the first half (out of order).
    first = [schema(1, "geometry_msgs/msg/PoseStamped"), schema(2, "sensor_msgs/msg/JointState"),
             channel(1, 1, "/ee_pose"), channel(2, 2, "/joint_states")]
    first += [message(1, j, stamps[j] + 5000, stamped(stamps[j], "base", pose(j))) for j in range(T // 2, T)]
    first += [message(2, j, stamps[j], joint(j)) for j in range(T)]
    second = [message(1, j, stamps[j] + 5000, stamped(stamps[j], "base", pose(j))) for j in range(T // 2)]
    with open(path, "wb") as f:
        f.write(MAGIC + HEADER + chunk(first, compression) + chunk(second, compression) + END)

recording("stored.mcap", "")
recording("zstd.mcap", "zstd")
recording("lz4.mcap", "lz4")

with open("poses.csv", "w") as f:
    f.write("stamp,px,py,pz,qx,qy,qz,qw\n")
    for j in range(T):
        f.write(f"{stamps[j]}," + ",".join(repr(v) for v in pose(j)) + "\n")

def one_topic(path, type_name, data_of):
    records = [schema(1, type_name), channel(1, 1, "/marker")]
    records += [message(1, j, stamps[j], data_of(j)) for j in range(T)]
    with open(path, "wb") as f:
        f.write(MAGIC + HEADER + b"".join(records) + END)   # messages outside chunks

one_topic("transform.mcap", "geometry_msgs/msg/TransformStamped",
          lambda j: stamped(stamps[j], "world", pose(j), child="marker"))
one_topic("odometry.mcap", "nav_msgs/msg/Odometry",
          lambda j: stamped(stamps[j], "odom", pose(j), child="base_link", covariance=True))
one_topic("covariance.mcap", "geometry_msgs/msg/PoseWithCovarianceStamped",
          lambda j: stamped(stamps[j], "map", pose(j), covariance=True))
one_topic("pose.mcap", "geometry_msgs/msg/Pose", lambda j: stamped(0, "", pose(j), header=False))
one_topic("unstamped.mcap", "geometry_msgs/msg/PoseStamped",
          lambda j: stamped(stamps[j], "base", pose(j), stamp=False))

# A split recording's folder (metadata.yaml beside rec_2.mcap and rec_10.mcap, each file with its
# own schemas and channels); a folder of SQLite files.
import os
os.makedirs("rec", exist_ok=True)
open("rec/metadata.yaml", "w").write("rosbag2_bagfile_information:\n  storage_identifier: mcap\n")
for part, js in (("rec_2", range(T // 2)), ("rec_10", range(T // 2, T))):
    records = [schema(1, "geometry_msgs/msg/PoseStamped"), channel(1, 1, "/ee_pose")]
    records += [message(1, j, stamps[j], stamped(stamps[j], "base", pose(j))) for j in js]
    with open(f"rec/{part}.mcap", "wb") as f:
        f.write(MAGIC + HEADER + chunk(records, "zstd") + END)
# A hostile nesting: 100000 chunks, each inside the one before (chunks hold no chunks: the inner
# ones are skipped, not followed down the stack), the innermost holding a PoseStamped topic.
inner = b"".join([schema(1, "geometry_msgs/msg/PoseStamped"), channel(1, 1, "/deep")] +
                 [message(1, j, stamps[j], stamped(stamps[j], "base", pose(j))) for j in range(T)])
heads = []
content_tail = len(inner)  # the bytes inside the chunk being wrapped
for level in range(100000):
    chunk_fixed = struct.pack("<QQQI", 0, 0, content_tail, 0) + s("") + struct.pack("<Q", content_tail)
    heads.append(bytes([0x06]) + struct.pack("<Q", len(chunk_fixed) + content_tail) + chunk_fixed)
    content_tail += len(heads[-1])
with open("nested.mcap", "wb") as f:
    f.write(MAGIC + HEADER + b"".join(reversed(heads)) + inner + END)

# rosbag2's sqlite3 storage (Humble): the same topics, the messages in another order; a split
# recording's folder of two; an SQLite file that is not a recording.
import sqlite3
def db3(path, js):
    db = sqlite3.connect(path)
    db.executescript("""
      CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);
      CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,
                          serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);
      CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL,
                            timestamp INTEGER NOT NULL, data BLOB NOT NULL);
      INSERT INTO schema VALUES (3, 'humble');
      INSERT INTO topics VALUES (1, '/joint_states', 'sensor_msgs/msg/JointState', 'cdr', '');
      INSERT INTO topics VALUES (2, '/ee_pose', 'geometry_msgs/msg/PoseStamped', 'cdr', '');""")
    for j in js:
        db.execute("INSERT INTO messages(topic_id, timestamp, data) VALUES (1, ?, ?)", (stamps[j], joint(j)))
        db.execute("INSERT INTO messages(topic_id, timestamp, data) VALUES (2, ?, ?)",
                   (stamps[j] + 5000, stamped(stamps[j], "base", pose(j))))
    db.commit()
    db.close()
db3("humble.db3", list(range(T // 2, T)) + list(range(T // 2)))
os.makedirs("humble", exist_ok=True)
open("humble/metadata.yaml", "w").write("rosbag2_bagfile_information:\n  storage_identifier: sqlite3\n")
db3("humble/humble_0.db3", range(T // 2))
db3("humble/humble_1.db3", range(T // 2, T))
other = sqlite3.connect("other.db3")
other.execute("CREATE TABLE t(x)")
other.commit()
other.close()
# Views for tables, the messages endless (a recursive query): refused, not read forever.
endless = sqlite3.connect("endless.db3")
endless.executescript("""
  CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT, type TEXT, serialization_format TEXT);
  INSERT INTO topics VALUES (1, '/p', 'geometry_msgs/msg/Pose', 'cdr');
  CREATE VIEW messages AS WITH RECURSIVE n(k) AS (SELECT 1 UNION ALL SELECT k + 1 FROM n)
    SELECT 1 AS topic_id, k AS timestamp, zeroblob(60) AS data FROM n;""")
endless.commit()
endless.close()

# Two pose topics; a damaged chunk (one byte of its data changed); a cut recording.
records = [schema(1, "geometry_msgs/msg/PoseStamped"), channel(1, 1, "/a"), channel(2, 1, "/b")]
records += [message(c, j, stamps[j], stamped(stamps[j], "base", pose(j))) for j in range(T) for c in (1, 2)]
with open("two.mcap", "wb") as f:
    f.write(MAGIC + HEADER + chunk(records, "") + END)
data = bytearray(open("stored.mcap", "rb").read())
data[len(MAGIC) + len(HEADER) + 200] ^= 0x40
open("damaged.mcap", "wb").write(bytes(data))
whole = open("stored.mcap", "rb").read()
open("cut.mcap", "wb").write(whole[: len(whole) - len(END) - 100])
PY

fit() { cdmp-fit -N 20 --no-provenance --name d "$@"; }
expect_status 0 fit --columns stamp=t.ns poses.csv -o csv.json
for f in stored zstd lz4; do
  expect_status 0 fit "$f.mcap" -o "$f.json"
  cmp "$f.json" csv.json || fail "$f.mcap reads other poses or times than its CSV"
done
expect_status 0 fit --topic /ee_pose - -o stdin.json <zstd.mcap
cmp stdin.json csv.json || fail "an MCAP recording on stdin reads another demo"
for f in transform odometry covariance; do
  expect_status 0 fit "$f.mcap" -o "$f.json"
  cmp "$f.json" csv.json || fail "$f.mcap: its pose or its stamps are misread"
done
# No header (geometry_msgs/msg/Pose), or stamps all zero: the recording times, which are the
# stamps here; the latter with a note.
expect_status 0 fit pose.mcap -o pose.json
cmp pose.json csv.json || fail "a Pose topic is not at its recording times"
expect_status 0 fit unstamped.mcap -o unstamped.json
cmp unstamped.json csv.json || fail "a topic without stamps is not at its recording times"
grep -q "note: unstamped\.mcap: the header stamps of topic /marker are all zero" last.err ||
  fail "no note for the recording times"

expect_status 0 fit rec -o rec.json
cmp rec.json csv.json || fail "a split recording's folder reads another demo"
expect_status 0 cdmp-fit -N 20 --no-provenance rec/ -o rec-named.json
grep -q '"name": "rec"' rec-named.json || fail "a folder given as rec/ does not name its demo rec"
# SQLite: the file, its folder, and through a pipe (a copy, read by SQLite from that file).
expect_status 0 fit humble.db3 -o humble.json
cmp humble.json csv.json || fail "an SQLite recording reads other poses or times than its CSV"
expect_status 0 fit humble -o humble-folder.json
cmp humble-folder.json csv.json || fail "a split SQLite recording's folder reads another demo"
expect_status 0 fit - -o humble-stdin.json < <(cat humble.db3)
cmp humble-stdin.json csv.json || fail "an SQLite recording through a pipe reads another demo"
chmod a-w humble.db3
expect_status 0 fit humble.db3 -o humble-ro.json
chmod u+w humble.db3
cmp humble-ro.json csv.json || fail "a read-only SQLite recording does not read"
expect_status 1 fit --topic /joint_states humble.db3 -o /dev/null
expect_err_match "^cdmp-fit: error: humble\.db3: topic /joint_states is sensor_msgs/msg/JointState in cdr, not a pose"
expect_status 1 fit other.db3 -o /dev/null
expect_err_match "^cdmp-fit: error: other\.db3: an SQLite file, but not a ROS 2 recording \(it needs the tables topics and messages\)$"
expect_status 1 timeout 20 cdmp-fit endless.db3 -o /dev/null
expect_err_match "^cdmp-fit: error: endless\.db3: an SQLite file, but not a ROS 2 recording \(it needs the tables topics and messages\)$"
mkdir -p nothing
expect_status 1 fit nothing -o /dev/null
expect_err_match "^cdmp-fit: error: nothing: a folder without \.mcap or \.db3 files, not a trajectory file$"
expect_status 1 fit nested.mcap -o /dev/null
expect_err_match "^cdmp-fit: error: nested\.mcap: no topic of poses \(.*\); its topics: none$"
expect_status 1 fit two.mcap -o /dev/null
expect_err_match "^cdmp-fit: error: two\.mcap: 2 topics of poses \(/a, /b\): choose one with --topic$"
expect_status 0 fit --topic /b two.mcap -o b.json
cmp b.json csv.json || fail "--topic /b reads another topic"
expect_status 1 fit --topic /nothing stored.mcap -o /dev/null
expect_err_match "^cdmp-fit: error: stored\.mcap: no topic /nothing; its topics: /ee_pose \(geometry_msgs/msg/PoseStamped\), /joint_states \(sensor_msgs/msg/JointState\)$"
expect_status 1 fit --topic /joint_states stored.mcap -o /dev/null
expect_err_match "^cdmp-fit: error: stored\.mcap: topic /joint_states is sensor_msgs/msg/JointState in cdr, not a pose"
expect_status 1 fit damaged.mcap -o /dev/null
expect_err_match "^cdmp-fit: error: damaged\.mcap, byte [0-9]+, chunk 1: its CRC-32 does not match its data"
expect_status 1 fit cut.mcap -o /dev/null
expect_err_match "^cdmp-fit: error: cut\.mcap, byte [0-9]+: record 0x06 of [0-9]+ bytes runs past the end of the file$"
expect_status 2 fit --rate 50 stored.mcap -o /dev/null
expect_err_match "^cdmp-fit: error: --rate is for files without time stamps; stored\.mcap is a ROS 2 recording"
echo "ros2_recordings: ok"
