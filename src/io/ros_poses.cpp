// The poses of ROS 2 messages (src/io/ros_poses.hpp).
//
// CDR (OMG DDS-XTypes 1.3, extended CDR version 1, as ROS 2's rmw writes a message): a 4-byte
// encapsulation header (0x00 0x01: little-endian, 0x00 0x00: big-endian), then the fields in
// order, each number aligned to its size from the end of that header, a string as a uint32
// length (its terminating NUL counted) and its bytes. A header (std_msgs/msg/Header) is a stamp,
// int32 seconds and uint32 nanoseconds, and a frame id; TransformStamped and Odometry add a child
// frame id; then the pose, position x, y, z and orientation x, y, z, w in float64 (a Transform's
// translation and rotation; PoseWithCovariance's pose before its covariance).
#include "ros_poses.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <limits>
#include <utility>

#include "cdmp/detail/printable.hpp"
#include "cdmp/detail/trajectory_validation.hpp"
#include "cdmp/error.hpp"
#include "layouts.hpp"

namespace cdmp::io::ros {

namespace {

struct KnownType {
  const char* name;
  PoseType type;
};
constexpr std::array<KnownType, 5> kPoseTypes = {{
    {"geometry_msgs/msg/PoseStamped", PoseType::pose_stamped},
    {"geometry_msgs/msg/PoseWithCovarianceStamped", PoseType::pose_with_covariance_stamped},
    {"geometry_msgs/msg/TransformStamped", PoseType::transform_stamped},
    {"geometry_msgs/msg/Pose", PoseType::pose},
    {"nav_msgs/msg/Odometry", PoseType::odometry},
}};
constexpr const char* kPoseTypesText =
    "geometry_msgs/msg/PoseStamped, PoseWithCovarianceStamped, TransformStamped, Pose, "
    "nav_msgs/msg/Odometry";

// A CDR-encoded message: numbers aligned to their size from the end of the encapsulation header.
class Cdr {
 public:
  Cdr(std::string_view data, const std::string& where) : data_(data), where_(where) {
    if (data.size() < 4 || data[0] != 0 || (data[1] != 0 && data[1] != 1)) {
      throw DataError(where,
                      "not a CDR message (its encapsulation is not plain CDR, 00 00 or 00 01)");
    }
    little_ = data[1] == 1;
  }
  std::uint64_t number(std::size_t size) {
    pos_ = 4 + (pos_ - 4 + size - 1) / size * size;
    if (pos_ > data_.size() || size > data_.size() - pos_) {
      throw DataError(where_, "the message ends before its pose");
    }
    std::uint64_t out = 0;
    for (std::size_t k = 0; k < size; ++k) {
      const auto byte = static_cast<std::uint64_t>(static_cast<unsigned char>(data_[pos_ + k]));
      out |= byte << (8 * (little_ ? k : size - 1 - k));
    }
    pos_ += size;
    return out;
  }
  double float64() {
    const std::uint64_t bits = number(8);
    double out = 0.0;
    std::memcpy(&out, &bits, 8);
    return out;
  }
  void skip_string() {
    const std::uint64_t size = number(4);
    if (size > data_.size() - pos_) throw DataError(where_, "the message ends in a string");
    pos_ += static_cast<std::size_t>(size);
  }

 private:
  std::string_view data_;
  const std::string& where_;
  bool little_ = true;
  std::size_t pos_ = 4;
};

bool readable(const Topic& topic) {
  return pose_type(topic.type) != nullptr && topic.encoding == "cdr";
}

}  // namespace

const PoseType* pose_type(std::string_view type) {
  for (const KnownType& known : kPoseTypes) {
    if (type == known.name) return &known.type;
  }
  return nullptr;
}

PoseSample decode(PoseType type, std::string_view cdr, std::int64_t log_ns,
                  const std::string& where) {
  Cdr in(cdr, where);
  PoseSample out;
  out.log_ns = log_ns;
  out.stamp_ns = log_ns;
  if (type != PoseType::pose) {
    const auto sec = static_cast<std::int32_t>(static_cast<std::uint32_t>(in.number(4)));
    const auto nanosec = static_cast<std::uint32_t>(in.number(4));
    if (nanosec >= 1000000000U) {
      throw DataError(where, fmt::format("header stamp nanoseconds {} are not below 1e9", nanosec));
    }
    out.stamp_ns = std::int64_t{sec} * 1000000000 + std::int64_t{nanosec};
    in.skip_string();  // header.frame_id
    if (type == PoseType::transform_stamped || type == PoseType::odometry) in.skip_string();
  }
  for (double& v : out.pose) v = in.float64();
  return out;
}

std::string choose_topic(const std::vector<Topic>& topics, const std::string& wanted,
                         const std::string& name) {
  std::vector<std::string> candidates;  // the topics of a pose type, each once
  std::vector<std::string> all;
  for (const Topic& t : topics) {
    const std::string described =
        fmt::format("{} ({})", detail::printable(t.name),
                    t.type.empty() ? "no type" : detail::printable(t.type));
    if (std::find(all.begin(), all.end(), described) == all.end()) all.push_back(described);
    if (readable(t) &&
        std::find(candidates.begin(), candidates.end(), t.name) == candidates.end()) {
      candidates.push_back(t.name);
    }
  }
  const std::string listed = all.empty() ? "none" : fmt::format("{}", fmt::join(all, ", "));
  if (!wanted.empty()) {
    const auto found = std::find_if(topics.begin(), topics.end(),
                                    [&](const Topic& t) { return t.name == wanted; });
    if (found == topics.end()) {
      throw DataError(
          name, fmt::format("no topic {}; its topics: {}", detail::printable(wanted), listed));
    }
    if (!readable(*found)) {
      throw DataError(name,
                      fmt::format("topic {} is {} in {}, not a pose this reader takes ({}, as "
                                  "CDR)",
                                  detail::printable(wanted), detail::printable(found->type),
                                  detail::printable(found->encoding), kPoseTypesText));
    }
    return wanted;
  }
  if (candidates.size() == 1) return candidates.front();
  if (candidates.empty()) {
    throw DataError(name,
                    fmt::format("no topic of poses ({}); its topics: {}", kPoseTypesText, listed));
  }
  throw DataError(name, fmt::format("{} topics of poses ({}): choose one with --topic",
                                    candidates.size(), fmt::join(candidates, ", ")));
}

void check_options(const std::string& name, const ReadOptions& options) {
  if (options.rate > 0.0) {
    throw UsageError(
        fmt::format("--rate is for files without time stamps; {} is a ROS 2 "
                    "recording, whose messages have theirs",
                    name));
  }
  if (options.time_units_per_second != 1.0) {
    throw UsageError(
        fmt::format("--time-unit does not apply to {}: a ROS 2 recording's stamps "
                    "are nanoseconds",
                    name));
  }
}

Database demo_of(std::vector<PoseSample> samples, const std::string& topic, const std::string& name,
                 const ReadOptions& options) {
  if (samples.empty()) {
    throw DataError(name, fmt::format("topic {} has no messages", detail::printable(topic)));
  }
  const bool stamped = std::any_of(samples.begin(), samples.end(),
                                   [](const PoseSample& s) { return s.stamp_ns != 0; });
  if (!stamped) {
    for (PoseSample& s : samples) s.stamp_ns = s.log_ns;
    if (options.notes != nullptr) options.notes->recording_time_topic = topic;
  }
  std::stable_sort(samples.begin(), samples.end(), [](const PoseSample& a, const PoseSample& b) {
    return a.stamp_ns < b.stamp_ns;
  });
  Trajectory traj;
  const auto count = static_cast<Eigen::Index>(samples.size());
  traj.ts.resize(count);
  traj.ps.resize(count, 3);
  traj.qs.reserve(samples.size());
  for (Eigen::Index j = 0; j < count; ++j) {
    const PoseSample& s = samples[static_cast<std::size_t>(j)];
    // Exact nanoseconds divided once, as the CSV reader's integer stamps are.
    traj.ts(j) = static_cast<double>(static_cast<long double>(s.stamp_ns) / 1e9L);
    traj.ps.row(j) << s.pose[0], s.pose[1], s.pose[2];
    traj.qs.push_back(quat_xyzw(s.pose[3], s.pose[4], s.pose[5], s.pose[6]));
  }
  Database db;
  db.push_back(std::move(traj));
  detail::validate(db, options.validation,
                   [&](std::size_t, detail::Member, Eigen::Index row) -> std::string {
                     if (row < 0) return name;
                     return fmt::format("{}, sample {}", name, row);
                   });
  return db;
}

Database demo_of(Recording& recording, const std::string& name, const ReadOptions& options) {
  const std::string topic = choose_topic(recording.topics, options.topic, name);
  return demo_of(std::move(recording.samples[topic]), topic, name, options);
}

}  // namespace cdmp::io::ros

namespace cdmp::io {

void read_recording_folder(const std::string& path, const std::string& name,
                           const ReadOptions& options, const DemoSink& sink) {
  namespace fs = std::filesystem;
  std::vector<fs::path> mcap;
  std::vector<fs::path> sqlite;
  std::error_code error;
  for (const fs::directory_entry& entry : fs::directory_iterator(path, error)) {
    const std::string extension = entry.path().extension().string();
    if (extension == ".mcap") mcap.push_back(entry.path());
    if (extension == ".db3") sqlite.push_back(entry.path());
  }
  if (error) throw IoError(fmt::format("cannot read the folder {}: {}", name, error.message()));
  if (mcap.empty() && sqlite.empty()) {
    throw DataError(name, "a folder without .mcap or .db3 files, not a trajectory file");
  }
  if (!mcap.empty() && !sqlite.empty()) {
    throw DataError(name, "a folder of both .mcap and .db3 files: give the files of one recording");
  }
  std::vector<fs::path>& files = mcap.empty() ? sqlite : mcap;
  std::sort(files.begin(), files.end());
  ros::check_options(name, options);
  ros::Recording recording;
  for (const fs::path& file : files) {
    const std::string file_name = name + "/" + detail::escaped(file.filename().string());
    if (mcap.empty()) {
      ros::collect_sqlite(file.string(), file_name, options, recording);
    } else {
      ros::collect_mcap(file.string(), file_name, options, recording);
    }
  }
  Database db = ros::demo_of(recording, name, options);
  sink(0, 1, std::move(db.front()));
}

}  // namespace cdmp::io
