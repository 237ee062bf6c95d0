// The poses of ROS 2 messages, shared by the readers of ROS 2 recordings (src/io/mcap.cpp for
// MCAP files, src/io/rosbag_sqlite.cpp for the SQLite files before Iron): the message types read,
// their CDR decoding, the choice of a recording's topic and the demo of its samples. Private to
// src/io; man/cdmp-formats.5, "ROS 2 RECORDINGS".
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "cdmp/io/trajectory_io.hpp"

namespace cdmp::io::ros {

/// The message types whose pose is read.
enum class PoseType {
  pose_stamped,
  pose_with_covariance_stamped,
  transform_stamped,
  pose,
  odometry
};

/// The type named `type` (its name in a recording: "geometry_msgs/msg/PoseStamped", ...), or null.
const PoseType* pose_type(std::string_view type);

/// One message's pose: its time (the header stamp, or the recording time where the type has none)
/// and the recording time, in ns; position x, y, z then orientation x, y, z, w.
struct PoseSample {
  std::int64_t stamp_ns = 0;
  std::int64_t log_ns = 0;
  std::array<double, 7> pose{};
};

/// The pose of a message of `type` from its CDR bytes (OMG DDS-XTypes 1.3, extended CDR version 1,
/// as ROS 2 serializes it), recorded at `log_ns`; DataError naming `where` when they are short or
/// not CDR.
PoseSample decode(PoseType type, std::string_view cdr, std::int64_t log_ns,
                  const std::string& where);

/// A topic of a recording: its name, its type and the serialization of its messages ("cdr").
struct Topic {
  std::string name;
  std::string type;
  std::string encoding;
};

/// The topic whose poses a recording gives: `wanted` (--topic), which must be one of `topics` and
/// of a pose type, or without it the one topic of a pose type; DataError naming `name` (which
/// lists the topics) otherwise.
std::string choose_topic(const std::vector<Topic>& topics, const std::string& wanted,
                         const std::string& name);

/// What a recording's files hold: their topics (as found; a topic may come twice) and the samples
/// of the topics of a pose type (all, or only options.topic's), by topic name.
struct Recording {
  std::vector<Topic> topics;
  std::map<std::string, std::vector<PoseSample>> samples;
};

/// The topics and poses of the MCAP file `path` (src/io/mcap.cpp) or of the SQLite file `path`
/// (src/io/rosbag_sqlite.cpp), named `name` in messages, added to `out`.
void collect_mcap(const std::string& path, const std::string& name, const ReadOptions& options,
                  Recording& out);
void collect_sqlite(const std::string& path, const std::string& name, const ReadOptions& options,
                    Recording& out);

/// The one demo of `recording`: its topic chosen (choose_topic) and demo_of its samples.
Database demo_of(Recording& recording, const std::string& name, const ReadOptions& options);

/// UsageError for the options that do not apply to a recording: --rate, --time-unit.
void check_options(const std::string& name, const ReadOptions& options);

/// The one demo of a recording's samples of `topic`: sorted by time, at their header stamps, or,
/// where every stamp is zero, at the recording times (noted in options.notes); validated, errors
/// naming "NAME, sample J". DataError when there are none.
Database demo_of(std::vector<PoseSample> samples, const std::string& topic, const std::string& name,
                 const ReadOptions& options);

}  // namespace cdmp::io::ros
