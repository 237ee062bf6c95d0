// cdmp-plot as a library (GDAL apps style): parse() turns a command line into Args, run() does
// the work, so that main.cpp is one call and tests run the tool in-process (man/cdmp-plot.1).
#pragma once

#include <string>
#include <vector>

#include "cdmp-plot/figure.hpp"
#include "common/cli.hpp"
#include "common/read_options.hpp"

namespace cdmp::tools::cdmp_plot {

struct Args {
  std::vector<std::string> inputs;  ///< trajectory, DMP, per-sample or difference-vector files
  std::string output;               ///< -o; empty: text on stdout
  std::string script;               ///< --script: the gnuplot script with its data
  std::vector<std::string> demos;   ///< --demo (repeatable)
  std::vector<View> views;          ///< --what; empty: the default panels of the inputs' kinds
  Terminal terminal = Terminal::automatic;
  std::string size;  ///< --size W,H as given
  std::string title;
  double dt = 0.01;  ///< --dt: the time step of DMP rollouts
  double position_scale = 1.0;
  std::size_t max_curves = 12;
  cli::ReadArgs read;
  bool quiet = false;
};

/// cdmp-plot's options put into `app` and argv parsed with them; the terminal, the size and the
/// output names are checked here (UsageError; CLI11's as CLI::ParseError).
Args parse(CLI::App& app, int argc, const char* const* argv);

/// Reads the inputs, writes the gnuplot script, runs gnuplot and writes its image to -o (or the
/// text to stdout); returns 0, throws cdmp::Error like the tool reports them.
int run(const Args& args, cli::Streams& streams);

/// cdmp-plot as run_main runs it and tests call it: its name, --help description, parse and run.
extern const cli::Tool<Args> kTool;

}  // namespace cdmp::tools::cdmp_plot
