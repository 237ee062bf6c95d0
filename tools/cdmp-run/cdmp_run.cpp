// cdmp-run: integrate DMPs read from a parameter file into trajectories (man/cdmp-run.1).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "common/cli.hpp"
#include "cdmp/error.hpp"
#include "cdmp/io/dmp_json.hpp"
#include "cdmp/io/trajectory_io.hpp"
#include "cdmp/rollout.hpp"
#include "common/tools.hpp"

namespace cdmp::tools {

namespace {

constexpr const char* kTool = "cdmp-run";

struct RunArgs {
  std::string input = "-";
  std::string output = "-";
  io::TrajectoryFormat format = io::TrajectoryFormat::automatic;
  double dt = RunOptions{}.dt;
  Integrator integrator = Integrator::euler;
  double duration = 0.0;
  CLI::Option* duration_option = nullptr;
  bool until_converged = false;
  std::string goal_position, goal_orientation, start_position, start_orientation;
  double tau = 0.0;
  CLI::Option* tau_option = nullptr;
  CLI::Option* dt_option = nullptr;
  std::vector<std::string> demos;
  double position_scale = 1.0;
  bool no_derivatives = false;
};

// "x,y,z" (or "w,x,y,z") from an option value: exactly `size` finite numbers.
Eigen::VectorXd parse_numbers(const std::string& text, int size, const std::string& option) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    const bool blank_rest = item.find_first_not_of(" \t", used) == std::string::npos;
    if (used == 0 || !blank_rest || !std::isfinite(v)) {
      throw UsageError(fmt::format("{} {}: '{}' is not a finite number", option, text, item));
    }
    values.push_back(v);
  }
  if (static_cast<int>(values.size()) != size || (!text.empty() && text.back() == ',')) {
    throw UsageError(fmt::format("{} {}: expected {} comma-separated numbers", option, text, size));
  }
  return Eigen::Map<const Eigen::VectorXd>(values.data(), size);
}

Quat parse_quaternion(const std::string& text, const std::string& option) {
  const Eigen::Vector4d wxyz = parse_numbers(text, 4, option);
  if (!(wxyz.norm() > 0.0)) throw UsageError(option + " " + text + ": a zero quaternion");
  return quat_from_wxyz(wxyz);
}

void configure(CLI::App& app, RunArgs& a) {
  app.add_option("input", a.input, "DMP parameter file (JSON, as cdmp-fit writes); - reads stdin")
      ->capture_default_str();
  cli::add_output_option(app, a.output, "trajectories");
  cli::add_format_option(app, a.format);
  a.dt_option = app.add_option("--dt", a.dt,
                               "Time step in seconds; the last step ends exactly at the duration")
                    ->capture_default_str()
                    ->check(CLI::PositiveNumber);
  cli::add_choice_option(app, "--integrator", a.integrator,
                         {{"euler", Integrator::euler}, {"rk4", Integrator::rk4}},
                         "euler: the paper's scheme (Eq. 11), order 1; rk4: "
                         "Runge-Kutta(-Munthe-Kaas), order 4")
      ->type_name("INTEGRATOR")
      ->default_str("euler");
  a.duration_option = app.add_option("--duration", a.duration,
                                     "Run for this many seconds (default: tau, after --tau)")
                          ->check(CLI::PositiveNumber);
  app.add_flag("--until-converged", a.until_converged,
               "After the duration, keep stepping until position, orientation and their "
               "velocities have converged to the goal (1e-6 m, rad, m/s, rad/s), at most 10 tau");
  app.add_option("--goal-position", a.goal_position, "New goal position x,y,z in metres")
      ->type_name("X,Y,Z");
  app.add_option("--goal-orientation", a.goal_orientation,
                 "New goal orientation w,x,y,z (normalized)")
      ->type_name("W,X,Y,Z");
  app.add_option("--start-position", a.start_position, "New start position x,y,z in metres")
      ->type_name("X,Y,Z");
  app.add_option("--start-orientation", a.start_orientation,
                 "New start orientation w,x,y,z (normalized)")
      ->type_name("W,X,Y,Z");
  a.tau_option = app.add_option("--tau", a.tau, "New duration tau in seconds (stretches in time)")
                     ->check(CLI::PositiveNumber);
  app.add_option("--demo", a.demos,
                 "Run only the DMP of this name (repeatable; default: every DMP of the file)")
      ->allow_extra_args(false)
      ->type_name("NAME");
  app.add_option("--position-scale", a.position_scale,
                 "Multiply output positions, velocities and accelerations by this, e.g. 100 to "
                 "write centimetres")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_flag("--no-derivatives", a.no_derivatives,
               "Write only t, positions and orientations, no velocities and accelerations");
}

int run(const RunArgs& a, const cli::Invocation& inv) {
  // Every option is checked before any work, so a usage error never follows a long run.
  Overrides overrides;
  if (!a.goal_position.empty()) {
    overrides.goal_p = parse_numbers(a.goal_position, 3, "--goal-position");
  }
  if (!a.goal_orientation.empty()) {
    overrides.goal_o = parse_quaternion(a.goal_orientation, "--goal-orientation");
  }
  if (!a.start_position.empty()) {
    overrides.p0 = parse_numbers(a.start_position, 3, "--start-position");
  }
  if (!a.start_orientation.empty()) {
    overrides.q0 = parse_quaternion(a.start_orientation, "--start-orientation");
  }
  if (*a.tau_option) overrides.tau = a.tau;
  RunOptions options;
  options.dt = a.dt;
  options.integrator = a.integrator;
  if (*a.duration_option) options.end_time = a.duration;
  options.until_converged = a.until_converged;

  const io::DmpFile file = io::read_dmp_json(a.input);
  std::vector<const CartesianDmp*> chosen;
  if (a.demos.empty()) {
    for (const CartesianDmp& dmp : file.dmps) chosen.push_back(&dmp);
  } else {
    for (const std::string& name : a.demos) {
      chosen.push_back(&io::find_dmp(file, name, io::display_name(a.input)));
    }
  }

  // A rollout refused for its length or its stability is the command line's fault when it set the
  // time step, tau or the duration (exit 2); with none of them, the DMP file's tau alone made it
  // (exit 1, a data error at that DMP).
  const bool timing_given = *a.dt_option || *a.tau_option || *a.duration_option;
  const std::string input_name = io::display_name(a.input);
  Database db;
  for (const CartesianDmp* dmp : chosen) {
    try {
      db.push_back(rollout(*dmp, options, overrides));
    } catch (const UsageError& e) {
      if (timing_given) throw UsageError(fmt::format("DMP '{}': {}", dmp->name, e.what()));
      throw DataError(fmt::format("{}: DMP '{}'", input_name, dmp->name), e.what());
    }
    Trajectory& traj = db.back();
    if (a.position_scale != 1.0) {
      traj.ps *= a.position_scale;
      if (traj.vs) *traj.vs *= a.position_scale;
      if (traj.as) *traj.as *= a.position_scale;
    }
  }

  io::WriteOptions write;
  write.format = io::resolve_format(a.format, a.output);
  write.derivatives = !a.no_derivatives;
  write.provenance = cli::provenance_lines(inv);
  io::write_trajectories(a.output, db, write);
  return cli::kExitOk;
}

}  // namespace

int cdmp_run_main(int argc, char** argv) {
  RunArgs args;
  return cli::run_main(
      kTool,
      "Integrate the Cartesian DMPs of a parameter file (orientation on S^3 by Eq. 11) and write "
      "the trajectories, optionally with a new goal, start, duration tau or time step.",
      argc, argv, [&](CLI::App& app, cli::Invocation&) { configure(app, args); },
      [&](const cli::Invocation& inv) { return run(args, inv); });
}

}  // namespace cdmp::tools
