// cdmp-run: integrate DMPs read from a parameter file into trajectories (man/cdmp-run.1).
#include "cdmp-run/cdmp_run.hpp"

#include <fmt/format.h>

#include "cdmp/detail/printable.hpp"
#include "cdmp/error.hpp"
#include "cdmp/io/dmp_json.hpp"
#include "cdmp/io/trajectory_io.hpp"
#include "common/fit_options.hpp"
#include "common/numbers.hpp"
#include "common/output_safety.hpp"

namespace cdmp::tools::cdmp_run {

namespace {

/// The options as given, before parse() reads them into Args.
struct Given {
  double dt = RunOptions{}.dt;
  double duration = 0.0;
  double tau = 0.0;
  std::string goal_position, goal_orientation, start_position, start_orientation;
};

// Refuses a rollout that overflowed: the command line's fault (exit 2) when it gave a position
// or a scale, else the DMP file's (exit 1, naming it and the DMP).
void check_finite(const Trajectory& traj, const Args& a, const std::string& input_name) {
  const std::optional<std::string> what = cli::rollout_overflow(traj);
  if (!what) return;
  if (a.overrides.goal_p || a.overrides.p0 || a.position_scale != 1.0) {
    throw UsageError(*what +
                     ": --goal-position, --start-position or --position-scale is too large");
  }
  throw DataError(input_name, *what + ": its start, goal, start velocity or weights are too large");
}

Eigen::Vector3d parse_position(const std::string& text, const std::string& option) {
  return cli::parse_numbers(text, option, 3, "x,y,z");
}

void add_options(CLI::App& app, Args& a, Given& g, CLI::Option*& dt, CLI::Option*& duration,
                 CLI::Option*& tau) {
  app.add_option("input", a.input, "DMP parameter file (JSON, as cdmp-fit writes); - reads stdin")
      ->capture_default_str();
  cli::add_output_option(app, a.output, "trajectories");
  cli::add_format_option(app, a.format);
  dt = app.add_option("--dt", g.dt,
                      "Time step in seconds; the last step ends exactly at the duration")
           ->capture_default_str()
           ->check(cli::kPositiveNumber);
  cli::add_choice_option(app, "--integrator", a.run.integrator,
                         {{"euler", Integrator::euler}, {"rk4", Integrator::rk4}},
                         "euler: the paper's scheme (Eq. 11), order 1; rk4: "
                         "Runge-Kutta(-Munthe-Kaas), order 4")
      ->type_name("INTEGRATOR")
      ->default_str("euler");
  duration = app.add_option("--duration", g.duration,
                            "Run for this many seconds (default: tau, after --tau)")
                 ->check(cli::kPositiveNumber);
  app.add_flag("--until-converged", a.run.until_converged,
               "After the duration, keep stepping until position, orientation and their "
               "velocities have converged to the goal (1e-6 m, rad, m/s, rad/s), at most 10 tau");
  app.add_option("--goal-position", g.goal_position, "New goal position x,y,z in metres")
      ->type_name("X,Y,Z");
  app.add_option("--goal-orientation", g.goal_orientation,
                 "New goal orientation, w,x,y,z or in the order of --quat-order (normalized)")
      ->type_name("W,X,Y,Z");
  app.add_option("--start-position", g.start_position, "New start position x,y,z in metres")
      ->type_name("X,Y,Z");
  app.add_option("--start-orientation", g.start_orientation,
                 "New start orientation, w,x,y,z or in the order of --quat-order (normalized)")
      ->type_name("W,X,Y,Z");
  cli::add_output_quat_order_option(app, a.quat_order,
                                    "the output and of --goal-orientation and --start-orientation");
  tau = app.add_option("--tau", g.tau, "New duration tau in seconds (stretches in time)")
            ->check(cli::kPositiveNumber);
  app.add_option("--demo", a.demos,
                 "Run only the DMP of this name (repeatable; default: every DMP of the file)")
      ->allow_extra_args(false)
      ->type_name("NAME");
  app.add_option("--position-scale", a.position_scale,
                 "Multiply output positions, velocities and accelerations by this, e.g. 100 to "
                 "write centimetres")
      ->capture_default_str()
      ->check(cli::kPositiveNumber);
  app.add_flag("--no-derivatives", a.no_derivatives,
               "Write only t, positions and orientations, no velocities and accelerations");
}

}  // namespace

Args parse(CLI::App& app, int argc, const char* const* argv) {
  Args a;
  Given g;
  CLI::Option* dt = nullptr;
  CLI::Option* duration = nullptr;
  CLI::Option* tau = nullptr;
  add_options(app, a, g, dt, duration, tau);
  cli::parse_command_line(app, argc, argv);
  cli::check_outputs({{"", a.input}}, {{"-o", a.output}});
  // Every option is read before any work, so a usage error never follows a long run.
  Overrides& o = a.overrides;
  if (!g.goal_position.empty()) o.goal_p = parse_position(g.goal_position, "--goal-position");
  if (!g.goal_orientation.empty()) {
    o.goal_o = cli::parse_quaternion(g.goal_orientation, "--goal-orientation", a.quat_order);
  }
  if (!g.start_position.empty()) o.p0 = parse_position(g.start_position, "--start-position");
  if (!g.start_orientation.empty()) {
    o.q0 = cli::parse_quaternion(g.start_orientation, "--start-orientation", a.quat_order);
  }
  if (*tau) o.tau = g.tau;
  a.run.dt = g.dt;
  if (*duration) a.run.end_time = g.duration;
  a.timing_given = *dt || *tau || *duration;
  return a;
}

int run(const Args& a, cli::Streams& streams) {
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
  const std::string input_name = io::display_name(a.input);
  Database db;
  for (const CartesianDmp* dmp : chosen) {
    try {
      db.push_back(rollout(*dmp, a.run, a.overrides));
    } catch (const UsageError& e) {
      if (a.timing_given)
        throw UsageError(fmt::format("DMP '{}': {}", detail::printable(dmp->name), e.what()));
      throw DataError(fmt::format("{}: DMP '{}'", input_name, detail::printable(dmp->name)),
                      e.what());
    }
    if (a.position_scale != 1.0) cli::scale_positions(db.back(), a.position_scale);
    check_finite(db.back(), a, input_name);
  }

  io::WriteOptions write;
  write.format = io::resolve_format(a.format, a.output);
  write.derivatives = !a.no_derivatives;
  write.provenance = cli::provenance_lines(streams.invocation);
  write.quat_order = a.quat_order;
  if (!write.provenance.empty()) {  // what was used, defaults included
    write.provenance.push_back(fmt::format("integrator: {}, dt: {} s",
                                           a.run.integrator == Integrator::rk4 ? "rk4" : "euler",
                                           a.run.dt));
  }
  io::write_trajectories(a.output, db, write);
  return cli::kExitOk;
}

const cli::Tool<Args> kTool{
    "cdmp-run",
    "Integrate the Cartesian DMPs of a parameter file (orientation on S^3 by Eq. 11) and write "
    "the trajectories, optionally with a new goal, start, duration tau or time step.",
    parse, run};

}  // namespace cdmp::tools::cdmp_run
