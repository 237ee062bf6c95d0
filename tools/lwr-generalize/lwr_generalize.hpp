// lwr-generalize as a library (GDAL apps style): parse() turns a command line into Args, run()
// does the work, so that main.cpp is one call and tests run the tool in-process
// (man/lwr-generalize.1).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "cdmp/evaluate.hpp"
#include "cdmp/generalize.hpp"
#include "cdmp/rollout.hpp"
#include "common/cli.hpp"
#include "common/fit_options.hpp"
#include "common/read_options.hpp"

namespace cdmp::tools::lwr_generalize {

struct Args {
  cli::InputArgs database;   ///< the files, --name, --manifest
  std::string query;         ///< --query, as given (read when the database is ready)
  std::string queries_file;  ///< --queries
  std::string query_table;
  std::string output = "-";
  std::string trajectory;
  std::string difference_vectors;
  io::TrajectoryFormat format = io::TrajectoryFormat::automatic;
  double dt = 0.001;
  Integrator integrator = Integrator::euler;  ///< --integrator of --trajectory and leave-one-out
  GeneralizeMethod method = GeneralizeMethod::paper;
  lwr::LocalModel model = lwr::LocalModel::constant;
  lwr::SphereMean mean = lwr::SphereMean::karcher;
  double max_spread = lwr::MeanOptions{}.max_spread;  ///< --max-spread, rad
  std::string bandwidth;        ///< "", "auto" or a number (read when the database is ready)
  Eigen::VectorXd query_scale;  ///< --scale; empty: 1 for every dimension
  SampleWeighting weighting = SampleWeighting::duration;
  double servo_dt = 0.001;
  double blend = GeneralizeOptions{}.blend_fraction;
  cli::FitArgs fit;
  double position_scale = 1.0;
  cli::ReadArgs read;  ///< --quat-order, --norm-tolerance
  bool leave_one_out = false;
  bool quiet = false;

  // Start adaptation (issue 15): the start pose as given, read with the database's units.
  std::string start_position;              ///< --start-position X,Y,Z (input units)
  std::string start_orientation;           ///< --start-orientation W,X,Y,Z
  std::optional<Eigen::Vector3d> start_p;  ///< --start-position read by parse(), input units
  std::optional<Quat> start_q;             ///< --start-orientation read by parse()
  double start_fade = GeneralizeOptions{}.start_fade;
  /// --loo-start: recorded by default, what a robot that knows its start pose gets (issue 15).
  LooStart loo_start = LooStart::recorded;
  bool loo_start_given = false;  ///< --loo-start was on the command line
  bool loo_full = false;         ///< --loo-report full: the timed errors and baselines too
  bool loo_shape = false;        ///< --loo-shape: the shape-only errors (DTW) too
  TimeAlignment align = TimeAlignment::none;       ///< --align of the demos' phases
  double align_scale = DtwOptions{}.length_scale;  ///< --align-scale, m
};

/// lwr-generalize's options put into `app` and argv parsed with them; the usage errors that need
/// no input (no query, outputs that collide, --scale) are thrown as UsageError, CLI11's as
/// CLI::ParseError.
Args parse(CLI::App& app, int argc, const char* const* argv);

/// Generalizes the queries (or runs the leave-one-out) and writes the outputs; returns the exit
/// status, throws cdmp::Error like the tool reports them.
int run(const Args& args, cli::Streams& streams);

/// lwr-generalize as run_main runs it and tests call it: its name, --help description, parse and
/// run.
extern const cli::Tool<Args> kTool;

}  // namespace cdmp::tools::lwr_generalize
