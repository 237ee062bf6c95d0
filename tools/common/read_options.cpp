#include "common/read_options.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <utility>
#include <vector>

#include "cdmp/error.hpp"
#include "cdmp/io/file.hpp"
#include "common/cli.hpp"

namespace cdmp::cli {

namespace {

// The units of --time-unit and their time units per second.
const std::pair<const char*, double> kTimeUnits[] = {
    {"s", 1.0}, {"ms", 1e3}, {"us", 1e6}, {"ns", 1e9}};

}  // namespace

io::ReadOptions ReadArgs::options(NormalizationReport* normalized, io::ReadNotes* notes) const {
  io::ReadOptions read;
  read.notes = notes;
  read.quat_order = quat_order;
  read.validation.norm_tolerance = norm_tolerance;
  read.validation.normalized = normalized;
  read.time_units_per_second = time_unit.value_or(1.0);
  read.rate = rate;
  read.columns = columns;
  read.layout = layout;
  read.topic = topic;
  // A unit or a rate given is known: only stamps taken as seconds by default are checked.
  read.validation.check_time_unit = !time_unit && rate == 0.0;
  for (const auto& [name, per_second] : kTimeUnits) {
    if (time_unit && *time_unit != 1.0 && *time_unit == per_second) {
      read.validation.time_unit_given = name;
    }
  }
  return read;
}

void add_read_options(CLI::App& app, ReadArgs& args, const std::string& quat_order_also) {
  add_quat_order_option(app, args.quat_order, quat_order_also);
  add_number_option(app, "--norm-tolerance", args.norm_tolerance,
                    "quaternions of input trajectories within this of unit norm (| |q| - 1 | <= "
                    "TOL) are normalized, with a note on stderr; beyond it they are an error",
                    "TOL", cli::kNonNegativeNumber);
  std::vector<std::pair<std::string, std::optional<double>>> units;
  for (const auto& [name, per_second] : kTimeUnits) units.emplace_back(name, per_second);
  CLI::Option* unit =
      add_choice_option(app, "--time-unit", args.time_unit, units,
                        "unit of the time stamps of input trajectories: s, ms, us or ns; they "
                        "are divided accordingly. Without it, stamps that do not look like "
                        "seconds (over an hour, or a median step under 10 us or over 10 s) are "
                        "an error. Files written by cdmp's tools are seconds: it does not apply "
                        "to them")
          ->type_name("UNIT")
          ->default_str("s");
  app.add_option("--rate", args.rate,
                 "sample rate of input trajectories without time stamps (a CSV without column "
                 "t, a .npy array, a robomimic dataset, whose default is 20): sample j is at j / "
                 "HZ s")
      ->type_name("HZ")
      ->check(cli::kPositiveNumber)
      ->excludes(unit);
  std::vector<std::pair<std::string, io::TrajectoryFormat>> layouts;
  for (const io::TrajectoryLayout& layout : io::trajectory_layouts()) {
    layouts.emplace_back(layout.name, layout.format);
  }
  std::sort(layouts.begin(), layouts.end());
  layouts.insert(layouts.begin(), {"auto", io::TrajectoryFormat::automatic});
  add_choice_option(app, "--input-layout", args.layout, layouts,
                    "layout of input trajectory files: auto (detected from the content), csv, "
                    "db3 and mcap (ROS 2 recordings), hdf5 (cdmp's), npy (NumPy arrays T x W or M "
                    "x T x W) or robomimic (HDF5 datasets, data/demo_N/obs/robot0_eef_pos and "
                    "robot0_eef_quat)")
      ->type_name("LAYOUT");
  app.add_option("--columns", args.column_texts,
                 fmt::format("map the columns of input CSV files (and of .npy arrays, named 0, 1, "
                             "...) to cdmp's: NAME=COLUMN,... (e.g. time=t,x=px or "
                             "0=t.ns,1=px), or a preset: {} (geometry_msgs/PoseStamped and "
                             "TransformStamped as rostopic echo -p, ros2 topic echo and bagpy "
                             "write them); repeatable",
                             fmt::join(io::column_presets(), ", ")))
      ->type_name("MAP")
      ->allow_extra_args(false)
      ->each([&args](const std::string& text) { io::add_column_mapping(args.columns, text); });
  app.add_option("--ignore-columns", args.ignore_texts,
                 "skip these columns of input CSV files and .npy arrays (NAME,...), or every "
                 "column that is not cdmp's or mapped (all); without it an unknown column is an "
                 "error; repeatable")
      ->type_name("NAMES")
      ->allow_extra_args(false)
      ->each([&args](const std::string& text) { io::add_ignored_columns(args.columns, text); });
  app.add_option("--topic", args.topic,
                 "the topic whose poses a ROS 2 recording (an MCAP or .db3 file, or its folder) "
                 "gives (e.g. /ee_pose); "
                 "without it, its one topic of geometry_msgs/msg/PoseStamped, "
                 "PoseWithCovarianceStamped, TransformStamped, Pose or nav_msgs/msg/Odometry")
      ->type_name("TOPIC");
}

void InputArgs::resolve() {
  inputs.clear();
  for (const std::string& file : files) inputs.push_back(io::InputFile{file, "", {}, ""});
  if (files.empty() && manifest.empty()) {
    if (required) throw UsageError("no input: give a trajectory file (- for stdin) or --manifest");
    inputs.push_back(io::InputFile{"-", "", {}, ""});
  }
  if (!manifest.empty()) {
    for (io::InputFile& input : io::read_manifest(manifest)) inputs.push_back(std::move(input));
  }
  if (!name.empty()) {
    if (inputs.size() != 1) {
      throw UsageError(
          fmt::format("--name names the demo of one file; {} files are given (a "
                      "manifest names each in its name column)",
                      inputs.size()));
    }
    inputs.front().name = name;
  }
}

std::vector<NamedFile> InputArgs::named(const std::string& option) const {
  std::vector<NamedFile> out;
  for (const io::InputFile& input : inputs) out.push_back({option, input.path});
  if (!manifest.empty()) out.push_back({"--manifest", manifest});
  return out;
}

std::string InputArgs::display() const { return io::inputs_name(inputs); }

void add_input_options(CLI::App& app, InputArgs& args, const std::string& positional,
                       const std::string& what, bool required, bool manifest) {
  app.add_option(positional, args.files, what)->type_name("FILE...");
  args.required = required;
  app.add_option("--name", args.name,
                 "name of the demo of the one input file (a file of one unnamed demo takes its "
                 "file name's stem; stdin none)")
      ->type_name("NAME");
  if (!manifest) return;
  app.add_option("--manifest", args.manifest,
                 "CSV listing input files (file, and optionally name and query columns s0, s1, "
                 "...; paths relative to its folder): a database from separate recordings")
      ->type_name("FILE");
}

void note_normalized(std::ostream& err, const std::string& tool, const std::string& input,
                     const NormalizationReport& report) {
  if (report.count == 0) return;
  err << fmt::format("{}: note: {}: {} quaternion{} normalized (largest | |q| - 1 | {:.2g})\n",
                     tool, io::display_name(input), report.count, report.count == 1 ? "" : "s",
                     report.largest);
}

}  // namespace cdmp::cli
