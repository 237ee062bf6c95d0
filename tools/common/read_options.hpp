// The options of the tools that read trajectory files (cdmp-fit, lwr-generalize, quat-diff),
// declared once so that each spells, describes and defaults them alike (man/cdmp-formats.5,
// "QUATERNIONS"), and the note a tool prints about what the reading changed.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "cdmp/io/trajectory_io.hpp"
#include "cdmp/trajectory.hpp"
#include "common/output_safety.hpp"

namespace cdmp::cli {

/// The command-line form of io::ReadOptions, as add_read_options fills it.
struct ReadArgs {
  io::QuatOrder quat_order = io::QuatOrder::unstated;          ///< --quat-order
  double norm_tolerance = ValidationOptions{}.norm_tolerance;  ///< --norm-tolerance
  /// --time-unit, as units in a second; unset: seconds, and stamps that do not look like
  /// seconds are an error (ValidationOptions::check_time_unit).
  std::optional<double> time_unit;
  double rate = 0.0;  ///< --rate HZ; 0: the files have time stamps
  io::TrajectoryFormat layout = io::TrajectoryFormat::automatic;  ///< --input-layout
  io::ColumnMap columns;                                ///< --columns, --ignore-columns, as parsed
  std::vector<std::string> column_texts, ignore_texts;  ///< their texts, as given
  std::string topic;  ///< --topic: the topic of a ROS 2 recording

  /// The ReadOptions these stand for; the reading adds what it normalizes to `normalized`
  /// (may be null).
  io::ReadOptions options(NormalizationReport* normalized, io::ReadNotes* notes = nullptr) const;
};

/// --quat-order, --norm-tolerance, --time-unit, --rate, --input-layout, --columns,
/// --ignore-columns and --topic; `quat_order_also` names what else --quat-order orders in this tool
/// (add_quat_order_option).
void add_read_options(CLI::App& app, ReadArgs& args, const std::string& quat_order_also = "");

/// The input files of a tool that reads several (cdmp-fit, lwr-generalize; quat-diff for each
/// side): the files of the command line, --name and --manifest (man/cdmp-formats.5, "MANY FILES
/// AND MANIFESTS").
struct InputArgs {
  /// As given on the command line; none: stdin, unless a manifest lists the files.
  std::vector<std::string> files;
  std::string name;       ///< --name
  std::string manifest;   ///< --manifest
  bool required = false;  ///< a file or a manifest must be given (else stdin is read)
  /// The files with what is said of them, made by resolve(): the command line's, then the
  /// manifest's.
  std::vector<io::InputFile> inputs;

  /// Reads the manifest (DataError naming it) and gives --name to the one file (UsageError with
  /// several); parse() calls it before check_outputs.
  void resolve();
  /// Every input file, the manifest and the files it lists included, for check_outputs;
  /// `option` names the positional in messages.
  std::vector<NamedFile> named(const std::string& option) const;
  /// The inputs for messages and provenance: "demo.csv", or "a.csv, b.csv".
  std::string display() const;
};

/// The positional `positional` (FILE...) of `args` (`what` its --help text; `required`: a file or a
/// manifest must be given, else stdin is read), --name and, with `manifest`, --manifest.
void add_input_options(CLI::App& app, InputArgs& args, const std::string& positional,
                       const std::string& what, bool required, bool manifest);

/// The note "<tool>: note: <input>: N quaternions normalized (largest | |q| - 1 | D)" on `err`,
/// when the reading of `input` normalized any; nothing for files of unit quaternions.
void note_normalized(std::ostream& err, const std::string& tool, const std::string& input,
                     const NormalizationReport& report);

}  // namespace cdmp::cli
