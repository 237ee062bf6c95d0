// ROS 2 recordings in SQLite files (.db3: ros2 bag record's storage before ROS 2 Iron, Humble's
// default; man/cdmp-formats.5, "ROS 2 RECORDINGS"). rosbag2's sqlite3 storage keeps the topics in
// a table topics (id, name, type, serialization_format, ...) and each message in a table
// messages (id, topic_id, timestamp: the recording time in ns, data: the serialized message).
// The file is opened read-only and immutable (no lock, journal or write-ahead log is touched: a
// recording on a read-only disk reads, and a recording being written is not disturbed); the
// messages of the chosen topics are read by SQLite's own queries, their poses decoded as in an
// MCAP file (src/io/ros_poses.hpp).
#include <fmt/format.h>
#include <sqlite3.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "cdmp/detail/printable.hpp"
#include "cdmp/error.hpp"
#include "cdmp/io/trajectory_io.hpp"
#include "layouts.hpp"
#include "ros_poses.hpp"

namespace cdmp::io {

namespace {

constexpr std::string_view kSignature("SQLite format 3\0", 16);

// `path` as an SQLite URI file name with immutable=1: each byte outside the unreserved set of RFC
// 3986 (and '/') written as %XX.
std::string immutable_uri(const std::string& path) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out = "file:";
  for (const char c : path) {
    const auto byte = static_cast<unsigned char>(c);
    const bool plain = (byte >= 'A' && byte <= 'Z') || (byte >= 'a' && byte <= 'z') ||
                       (byte >= '0' && byte <= '9') || c == '/' || c == '.' || c == '_' ||
                       c == '-' || c == '~';
    if (plain) {
      out += c;
    } else {
      out += '%';
      out += kHex[byte >> 4];
      out += kHex[byte & 15];
    }
  }
  return out + "?immutable=1";
}

// An open database and the statements on it, closed at the end of the scope.
class Database3 {
 public:
  // The file `path`.
  Database3(const std::string& path, const std::string& name) : name_(name) {
    const int status = sqlite3_open_v2(immutable_uri(path).c_str(), &db_,
                                       SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr);
    if (status != SQLITE_OK) fail("cannot open it");
    distrust();
  }
  // A file's bytes in memory (a copy, which SQLite frees).
  Database3(std::string_view bytes, const std::string& name) : name_(name) {
    if (sqlite3_open_v2(":memory:", &db_, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
      fail("cannot open it");
    }
    auto* copy = static_cast<unsigned char*>(sqlite3_malloc64(bytes.size()));
    if (copy == nullptr) fail("cannot hold it");
    std::memcpy(copy, bytes.data(), bytes.size());
    const auto size = static_cast<sqlite3_int64>(bytes.size());
    if (sqlite3_deserialize(db_, "main", copy, size, size,
                            SQLITE_DESERIALIZE_FREEONCLOSE | SQLITE_DESERIALIZE_READONLY) !=
        SQLITE_OK) {
      fail("cannot open it");
    }
    distrust();
  }
  ~Database3() {
    sqlite3_finalize(statement_);
    sqlite3_close(db_);
  }
  Database3(const Database3&) = delete;
  Database3& operator=(const Database3&) = delete;

  // Prepares `sql` (the previous statement finalized); false when the schema lacks its table.
  bool prepare(const char* sql) {
    sqlite3_finalize(statement_);
    statement_ = nullptr;
    const int status = sqlite3_prepare_v2(db_, sql, -1, &statement_, nullptr);
    if (status == SQLITE_ERROR) return false;  // no such table or column
    if (status != SQLITE_OK) fail("cannot read it");
    return true;
  }
  void bind(int index, const std::string& text) {
    if (sqlite3_bind_text(statement_, index, text.data(), static_cast<int>(text.size()),
                          SQLITE_TRANSIENT) != SQLITE_OK) {
      fail("cannot read it");
    }
  }
  // The next row; false after the last.
  bool step() {
    const int status = sqlite3_step(statement_);
    if (status == SQLITE_ROW) return true;
    if (status == SQLITE_DONE) return false;
    fail("cannot read it");
  }
  std::string text(int column) const {
    const unsigned char* value = sqlite3_column_text(statement_, column);
    return value == nullptr
               ? std::string()
               : std::string(reinterpret_cast<const char*>(value),
                             static_cast<std::size_t>(sqlite3_column_bytes(statement_, column)));
  }
  std::int64_t integer(int column) const { return sqlite3_column_int64(statement_, column); }
  std::string_view blob(int column) const {
    const void* value = sqlite3_column_blob(statement_, column);
    const int size = sqlite3_column_bytes(statement_, column);
    return value == nullptr
               ? std::string_view()
               : std::string_view(static_cast<const char*>(value), static_cast<std::size_t>(size));
  }

 private:
  // A recording is untrusted input: no function of its schema runs with side effects, nothing
  // can change the file (SQLite's defensive mode).
  void distrust() {
    sqlite3_db_config(db_, SQLITE_DBCONFIG_TRUSTED_SCHEMA, 0, nullptr);
    sqlite3_db_config(db_, SQLITE_DBCONFIG_DEFENSIVE, 1, nullptr);
  }
  [[noreturn]] void fail(const char* what) const {
    throw DataError(name_, fmt::format("{} as SQLite: {}", what,
                                       db_ == nullptr ? "out of memory" : sqlite3_errmsg(db_)));
  }
  const std::string& name_;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* statement_ = nullptr;
};

}  // namespace

bool has_sqlite_signature(std::string_view bytes) {
  return bytes.substr(0, kSignature.size()) == kSignature;
}

namespace {

// The topics of `db` and the poses of those of a pose type (all, or options.topic's), added to
// `out`.
void collect(Database3& db, const std::string& name, const ReadOptions& options,
             ros::Recording& out) {
  // Tables, not views: a view's rows may be endless (a recursive query), a table's are stored.
  if (!db.prepare("SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name IN "
                  "('topics', 'messages')") ||
      !db.step() || db.integer(0) != 2) {
    throw DataError(name,
                    "an SQLite file, but not a ROS 2 recording (it needs the tables topics "
                    "and messages)");
  }
  if (!db.prepare("SELECT name, type, serialization_format FROM topics")) {
    throw DataError(name,
                    "an SQLite file, but not a ROS 2 recording (no table topics with name, "
                    "type and serialization_format)");
  }
  std::vector<ros::Topic> topics;
  while (db.step()) topics.push_back(ros::Topic{db.text(0), db.text(1), db.text(2)});
  for (const ros::Topic& topic : topics) {
    out.topics.push_back(topic);
    const ros::PoseType* type = ros::pose_type(topic.type);
    if (type == nullptr || topic.encoding != "cdr") continue;
    if (!options.topic.empty() && topic.name != options.topic) continue;
    if (!db.prepare("SELECT timestamp, data FROM messages WHERE topic_id IN (SELECT id FROM "
                    "topics WHERE name = ?1)")) {
      throw DataError(name,
                      "an SQLite file, but not a ROS 2 recording (no table messages with "
                      "topic_id, timestamp and data)");
    }
    db.bind(1, topic.name);
    std::vector<ros::PoseSample>& samples = out.samples[topic.name];
    std::size_t index = 0;
    while (db.step()) {
      const std::string where =
          fmt::format("{}: topic {}, message {}", name, detail::printable(topic.name), index++);
      samples.push_back(ros::decode(*type, db.blob(1), db.integer(0), where));
    }
  }
}

}  // namespace

void ros::collect_sqlite(const std::string& path, const std::string& name,
                         const ReadOptions& options, Recording& out) {
  Database3 db(path, name);
  collect(db, name, options, out);
}

void read_rosbag_sqlite_file_each(const std::string& path, const std::string& name,
                                  const ReadOptions& options, const DemoSink& sink) {
  ros::check_options(name, options);
  ros::Recording recording;
  ros::collect_sqlite(path, name, options, recording);
  Database db = ros::demo_of(recording, name, options);
  sink(0, 1, std::move(db.front()));
}

Database read_rosbag_sqlite(const std::string& bytes, const std::string& name,
                            const ReadOptions& options) {
  ros::check_options(name, options);
  Database3 db(std::string_view(bytes), name);
  ros::Recording recording;
  collect(db, name, options, recording);
  return ros::demo_of(recording, name, options);
}

}  // namespace cdmp::io
