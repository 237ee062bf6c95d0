// Column mapping of trajectory CSV (cdmp/io/trajectory_io.hpp, ColumnMap; man/cdmp-formats.5,
// "COLUMN MAPPING") and its presets.
#include "columns.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <utility>

#include "cdmp/detail/printable.hpp"
#include "cdmp/error.hpp"

namespace cdmp::io {

namespace {

struct Preset {
  const char* name;
  std::vector<std::pair<std::string, std::string>> names;  // file column -> cdmp column ("")
  std::vector<std::string> header;  // implied when a file has no header line, or empty
};

// geometry_msgs/PoseStamped as ROS writes it. `rostopic echo -p` (ROS 1) writes a header
// "%time,field.header.seq,field.header.stamp,field.header.frame_id,field.pose.position.x, ...,
// field.pose.orientation.w", %time (the receipt) and the stamp in integer nanoseconds;
// `ros2 topic echo --csv` writes no header, the fields in the message's order: stamp seconds,
// stamp nanoseconds, frame id, position x y z, orientation x y z w. The header's stamp is the
// time of the sample; the frame id, the sequence number and the receipt time are skipped.
// bagpy's message_by_topic (ROS 1 bags to CSV) writes "Time" (the receipt, in seconds), then the
// message's fields by their dotted paths, the stamp as header.stamp.secs and header.stamp.nsecs.
// geometry_msgs/TransformStamped (vicon_bridge, tf's transforms one at a time) is the same with
// child_frame_id and transform.translation / transform.rotation for the pose: preset
// ros-transform.
constexpr std::pair<const char*, const char*> kRosHeader[] = {
    {"%time", ""},
    {"field.header.seq", ""},
    {"field.header.stamp", "t.ns"},
    {"field.header.frame_id", ""},
    {"header.stamp.sec", "t.sec"},
    {"header.stamp.nanosec", "t.nanosec"},
    {"header.frame_id", ""},
    {"Time", ""},
    {"header.seq", ""},
    {"header.stamp.secs", "t.sec"},
    {"header.stamp.nsecs", "t.nanosec"},
};

// The names of a ROS message's pose fields under `prefix` ("pose.", "transform."): the position
// (or translation) and the orientation (or rotation), as rostopic ("field." before them) and the
// others write them.
std::vector<std::pair<std::string, std::string>> ros_pose_fields(const std::string& position,
                                                                 const std::string& rotation) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [file, cdmp] : kRosHeader) out.emplace_back(file, cdmp);
  for (const std::string lead : {"field.", ""}) {
    for (const char* axis : {"x", "y", "z"}) {
      out.emplace_back(lead + position + axis, std::string("p") + axis);
    }
    for (const char* axis : {"x", "y", "z", "w"}) {
      out.emplace_back(lead + rotation + axis, std::string("q") + axis);
    }
  }
  return out;
}

// The presets' names, in the order of presets(): what every tool's --columns help lists, at each
// start, without building the tables (their strings were 6 % of `cdmp-fit --version`).
constexpr std::array<const char*, 2> kPresetNames = {"ros-pose", "ros-transform"};

const std::vector<Preset>& presets() {
  static const std::vector<Preset> kPresets = [] {
    std::vector<Preset> out = {
        {kPresetNames[0],
         ros_pose_fields("pose.position.", "pose.orientation."),
         {"header.stamp.sec", "header.stamp.nanosec", "header.frame_id", "pose.position.x",
          "pose.position.y", "pose.position.z", "pose.orientation.x", "pose.orientation.y",
          "pose.orientation.z", "pose.orientation.w"}},
        {kPresetNames[1],
         ros_pose_fields("transform.translation.", "transform.rotation."),
         {"header.stamp.sec", "header.stamp.nanosec", "header.frame_id", "child_frame_id",
          "transform.translation.x", "transform.translation.y", "transform.translation.z",
          "transform.rotation.x", "transform.rotation.y", "transform.rotation.z",
          "transform.rotation.w"}},
    };
    out[1].names.emplace_back("field.child_frame_id", "");
    out[1].names.emplace_back("child_frame_id", "");
    return out;
  }();
  return kPresets;
}

const Preset* find_preset(std::string_view name) {
  for (const Preset& preset : presets()) {
    if (name == preset.name) return &preset;
  }
  return nullptr;
}

// The cdmp columns a mapping may name (the CSV reader's, cdmp-formats(5)) and the time parts.
bool is_target(std::string_view name) {
  static const char* const kFixed[] = {"demo", "t",   "px",  "py",  "pz",   "qw",    "qx",
                                       "qy",   "qz",  "q0",  "q1",  "q2",   "q3",    "vx",
                                       "vy",   "vz",  "ax",  "ay",  "az",   "wx",    "wy",
                                       "wz",   "dwx", "dwy", "dwz", "t.ns", "t.sec", "t.nanosec"};
  for (const char* fixed : kFixed) {
    if (name == fixed) return true;
  }
  // s0, s1, ...: digits without a leading zero
  if (name.size() < 2 || name[0] != 's' || (name[1] == '0' && name.size() > 2)) return false;
  return std::all_of(name.begin() + 1, name.end(), [](char c) { return c >= '0' && c <= '9'; });
}

std::string_view trim(std::string_view s) {
  const std::size_t first = s.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

std::vector<std::string> split_list(const std::string& text, const char* option) {
  std::vector<std::string> items;
  std::size_t pos = 0;
  while (true) {
    const std::size_t end = text.find(',', pos);
    const std::string_view item =
        trim(std::string_view(text).substr(pos, end == std::string::npos ? end : end - pos));
    if (item.empty()) {
      throw UsageError(fmt::format("{} '{}': an empty item", option, detail::printable(text)));
    }
    items.emplace_back(item);
    if (end == std::string::npos) return items;
    pos = end + 1;
  }
}

std::string preset_names() { return fmt::format("{}", fmt::join(column_presets(), ", ")); }

}  // namespace

std::vector<std::string> column_presets() {
  return std::vector<std::string>(kPresetNames.begin(), kPresetNames.end());
}

void add_column_mapping(ColumnMap& map, const std::string& text) {
  for (const std::string& item : split_list(text, "--columns")) {
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos) {
      if (find_preset(item) == nullptr) {
        throw UsageError(fmt::format("--columns: '{}' is neither NAME=COLUMN nor a preset ({})",
                                     detail::printable(item), preset_names()));
      }
      map.presets.push_back(item);
      continue;
    }
    std::string name(trim(std::string_view(item).substr(0, eq)));
    std::string target(trim(std::string_view(item).substr(eq + 1)));
    // FILE=CDMP ("time=t") or, when only its left side is a cdmp column, CDMP=FILE ("t=time",
    // as issue 13 writes it): either way round, one side names cdmp's column. When both do
    // ("qx=qw"), the left one is the file's.
    if (!is_target(target) && is_target(name)) std::swap(name, target);
    if (name.empty()) {
      throw UsageError(
          fmt::format("--columns: '{}' names no file column", detail::printable(item)));
    }
    if (!is_target(target)) {
      throw UsageError(fmt::format(
          "--columns: '{}' is not a cdmp column (t, px, py, pz, qw, qx, qy, qz, q0..q3, vx.., "
          "ax.., wx.., dwx.., s0, s1, ..., demo, t.ns, t.sec, t.nanosec)",
          detail::printable(target)));
    }
    for (const auto& [known, _] : map.names) {
      if (known == name) {
        throw UsageError(
            fmt::format("--columns: column '{}' is mapped twice", detail::printable(name)));
      }
    }
    map.names.emplace_back(name, target);
  }
}

void add_ignored_columns(ColumnMap& map, const std::string& text) {
  if (trim(text) == "all") {
    map.ignore_all = true;
    return;
  }
  for (std::string& item : split_list(text, "--ignore-columns")) map.ignored.push_back(item);
}

namespace mapping {

std::optional<std::string> mapped_column(const ColumnMap& map, std::string_view name) {
  for (const auto& [from, to] : map.names) {
    if (from == name) return to;
  }
  for (const std::string& preset_name : map.presets) {
    for (const auto& [from, to] : find_preset(preset_name)->names) {
      if (from == name) return to;
    }
  }
  return std::nullopt;
}

bool ignored_column(const ColumnMap& map, std::string_view name) {
  return map.ignore_all ||
         std::find(map.ignored.begin(), map.ignored.end(), name) != map.ignored.end();
}

std::vector<std::string> implied_header(const ColumnMap& map, std::size_t fields) {
  for (const std::string& preset_name : map.presets) {
    const Preset& preset = *find_preset(preset_name);
    if (!preset.header.empty() && preset.header.size() == fields) return preset.header;
  }
  return {};
}

}  // namespace mapping

}  // namespace cdmp::io
