// quat-diff as a library (GDAL apps style): parse() turns a command line into Args, run() does
// the work, so that main.cpp is one call and tests run the tool in-process (man/quat-diff.1).
// Exit status like diff(1): 0 within the tolerances (or none given), 1 beyond them, 2 trouble.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "cdmp/compare.hpp"
#include "common/cli.hpp"
#include "common/read_options.hpp"

namespace cdmp::tools::quat_diff {

struct Args {
  std::string a;
  std::string b;
  std::vector<std::string> also_a;                ///< --also-a: more files on A's side
  std::vector<std::string> also_b;                ///< --also-b
  std::vector<io::InputFile> inputs_a, inputs_b;  ///< A and --also-a, B and --also-b
  bool json = false;
  std::string per_sample;
  std::optional<double> tolerance_rad;
  std::optional<double> tolerance_m;
  bool overlap = false;
  double time_tolerance = CompareOptions{}.time_tolerance;
  std::string demo;
  bool absolute_time = false;
  cli::ReadArgs read;                              ///< --quat-order, --norm-tolerance
  bool quiet = false;                              ///< -q: no notes on stderr
  TimeAlignment align = TimeAlignment::none;       ///< --align: dtw compares shape only
  double align_scale = DtwOptions{}.length_scale;  ///< --align-scale, m
  double position_scale = 1.0;                     ///< --position-scale: A's and B's positions
  std::optional<double> position_scale_b;          ///< --position-scale-b: B's instead
};

/// quat-diff's options put into `app` and argv parsed with them (UsageError for A and B both
/// stdin; CLI11's errors as CLI::ParseError).
Args parse(CLI::App& app, int argc, const char* const* argv);

/// Compares A and B, writes the summary to streams.out (and --per-sample); returns 0 within
/// the tolerances, 1 beyond; throws cdmp::Error for trouble (status 2 from run_main).
int run(const Args& args, cli::Streams& streams);

/// quat-diff as run_main runs it and tests call it: its name, --help description, parse and run.
extern const cli::Tool<Args> kTool;

}  // namespace cdmp::tools::quat_diff
