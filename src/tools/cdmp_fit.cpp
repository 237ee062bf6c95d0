// cdmp-fit: learn Cartesian DMPs from demonstrations (man/cdmp-fit.1).
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "cdmp/cli.hpp"
#include "cdmp/error.hpp"
#include "cdmp/fit.hpp"
#include "cdmp/io/dmp_json.hpp"
#include "cdmp/io/trajectory_io.hpp"
#include "cdmp/rollout.hpp"
#include "cdmp/tools.hpp"
#include "cdmp/version.hpp"

namespace cdmp::tools {

namespace {

constexpr const char* kTool = "cdmp-fit";

// The reproduction error of --residuals integrates the fitted DMP with RK4 in steps of at most
// this: its integration error (order dt^4) is then far below any fit error worth reporting.
constexpr double kResidualMaxStep = 1e-3;

// More threads than this is a typo, not a machine.
constexpr int kMaxJobs = 1024;

struct FitArgs {
  std::string input = "-";
  std::string output = "-";
  FitOptions fit;
  CLI::Option* beta_z_option = nullptr;
  double smooth_sigma = SmoothingOptions{}.bandwidth_s;
  bool no_smooth = false;
  bool no_recorded_derivatives = false;
  std::vector<std::string> demos;
  double position_scale = 1.0;
  io::QuatOrder quat_order = io::QuatOrder::unstated;
  bool residuals = false;
  std::string residuals_file;
  int jobs = 1;
};

/// How far the DMP's own path is from the demonstration at its time stamps.
struct Reproduction {
  double rms_position = 0.0;  // m
  double max_position = 0.0;
  double rms_orientation = 0.0;  // rad, Eq. 9
  double max_orientation = 0.0;
};

Reproduction reproduction_error(const CartesianDmp& dmp, const Trajectory& demo) {
  DmpRunner runner(dmp, Integrator::rk4);
  Reproduction r;
  double sum_p = 0.0;
  double sum_o = 0.0;
  for (Eigen::Index j = 0; j < demo.size(); ++j) {
    if (j > 0) {
      const double span = demo.ts(j) - demo.ts(j - 1);
      const int steps = static_cast<int>(std::ceil(span / kResidualMaxStep));
      for (int k = 0; k < steps; ++k) runner.step(span / steps);
    }
    const double ep = (runner.state().p - demo.ps.row(j).transpose()).norm();
    const double eo = distance(runner.state().q, demo.qs[static_cast<std::size_t>(j)]);
    sum_p += ep * ep;
    sum_o += eo * eo;
    r.max_position = std::max(r.max_position, ep);
    r.max_orientation = std::max(r.max_orientation, eo);
  }
  const double n = static_cast<double>(demo.size());
  r.rms_position = std::sqrt(sum_p / n);
  r.rms_orientation = std::sqrt(sum_o / n);
  return r;
}

void scale_positions(Trajectory& demo, double scale) {
  demo.ps *= scale;
  if (demo.vs) *demo.vs *= scale;
  if (demo.as) *demo.as *= scale;
}

// The demos named by --demo, in the order given; all of them without --demo.
Database select_demos(Database db, const std::vector<std::string>& names,
                      const std::string& input) {
  if (names.empty()) return db;
  Database out;
  for (const std::string& name : names) {
    if (std::count(names.begin(), names.end(), name) > 1) {
      throw UsageError(fmt::format("--demo {} is given more than once", name));
    }
    const auto it =
        std::find_if(db.begin(), db.end(), [&](const Trajectory& t) { return t.name == name; });
    if (it == db.end()) {
      std::vector<std::string> have;
      for (const Trajectory& t : db) have.push_back(t.name);
      throw UsageError(fmt::format("--demo {}: {} has no such demo (it has {})", name,
                                   cli::display_name(input), cli::name_list(have)));
    }
    out.push_back(*it);
  }
  return out;
}

// fit(), with the input file (and the demo, when it has a name) as the place of a DataError;
// the library knows only the demo.
CartesianDmp fit_with_place(const Trajectory& demo, const FitOptions& options, FitReport& report,
                            const std::string& input) {
  try {
    return fit(demo, options, &report);
  } catch (const DataError& e) {
    std::string what = e.what();
    if (!e.where().empty() && what.rfind(e.where() + ": ", 0) == 0) {
      what = what.substr(e.where().size() + 2);
    }
    const std::string demo_part = demo.name.empty() ? "" : fmt::format("demo '{}': ", demo.name);
    throw DataError(cli::display_name(input), demo_part + what);
  }
}

void configure(CLI::App& app, FitArgs& a) {
  app.add_option("input", a.input,
                 "Demonstrations: a trajectory file (CSV or HDF5, detected from the content) "
                 "holding one demo or a database of many; - reads stdin")
      ->capture_default_str();
  cli::add_output_option(app, a.output, "DMP parameter file (JSON)");
  app.add_option("-N,--basis", a.fit.n_basis, "Number of Gaussian basis functions (Eq. 5), >= 2")
      ->capture_default_str()
      ->check(CLI::Range(2, 100000));
  app.add_option("--alpha-z", a.fit.constants.alpha_z, "Damping alpha_z of both systems")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  a.beta_z_option = app.add_option("--beta-z", a.fit.constants.beta_z,
                                   "Stiffness beta_z (default alpha_z/4, critical damping)")
                        ->check(CLI::PositiveNumber);
  app.add_option("--alpha-x", a.fit.constants.alpha_x, "Phase decay alpha_x (Eq. 3)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--ridge", a.fit.ridge,
                 "Ridge regularization of the weights, relative to the mean diagonal of the "
                 "normal matrix; 0 = plain least squares")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--smooth", a.smooth_sigma,
                 "Smoothing bandwidth sigma in seconds, applied to the poses before their "
                 "derivatives are estimated (positions in time, orientations on S^3); the "
                 "default suits the Franka recordings; 0 = no smoothing")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--no-smooth", a.no_smooth, "No smoothing (same as --smooth 0)");
  app.add_option("--smooth-degree", a.fit.smoothing.degree,
                 "Degree of the local polynomial of the smoothing, 0..4")
      ->capture_default_str()
      ->check(CLI::Range(0, 4));
  app.add_flag("--no-recorded-derivatives", a.no_recorded_derivatives,
               "Estimate velocities and accelerations from the poses even when the file "
               "records them");
  app.add_option("--demo", a.demos,
                 "Fit only this demo (repeatable; default: every demo of the input)")
      ->allow_extra_args(false)
      ->type_name("NAME");
  app.add_option("--position-scale", a.position_scale,
                 "Multiply positions (and recorded linear velocities and accelerations) by this "
                 "on input, e.g. 0.01 for a file in centimetres; DMPs are in metres")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cli::add_quat_order_option(app, a.quat_order);
  app.add_flag("--residuals", a.residuals,
               "Report per-demo fit residuals on stderr: the fitted DMP run from the recorded "
               "start (RK4, steps <= 1 ms) against the recording, and the forcing-term "
               "residuals");
  app.add_option("--residuals-file", a.residuals_file,
                 "Write the per-demo residuals as CSV to this file instead of stderr")
      ->type_name("FILE");
  app.add_option("-j,--jobs", a.jobs,
                 "Fit this many demos at the same time (threads); the output does not depend on "
                 "it")
      ->capture_default_str()
      ->check(CLI::Range(1, kMaxJobs));
}

int run(const FitArgs& a, const cli::Invocation& inv) {
  FitOptions options = a.fit;
  if (!*a.beta_z_option) options.constants.beta_z = options.constants.alpha_z / 4.0;
  options.smoothing.enabled = !a.no_smooth && a.smooth_sigma > 0.0;
  if (options.smoothing.enabled) options.smoothing.bandwidth_s = a.smooth_sigma;
  options.use_recorded_derivatives = !a.no_recorded_derivatives;

  if (a.residuals_file == "-" && a.output == "-") {
    throw UsageError("--residuals-file - and the DMP file cannot both go to stdout; use -o");
  }
  io::ReadOptions read;
  read.quat_order = a.quat_order;
  Database db = select_demos(io::read_trajectories(a.input, read), a.demos, a.input);
  if (a.position_scale != 1.0) {
    for (Trajectory& demo : db) scale_positions(demo, a.position_scale);
  }

  const bool want_residuals = a.residuals || !a.residuals_file.empty();
  io::DmpFile file;
  std::string csv =
      "demo,samples,tau,rms_position_m,max_position_m,rms_orientation_rad,max_orientation_rad,"
      "rms_forcing_position,max_forcing_position,rms_forcing_orientation,"
      "max_forcing_orientation\n";
  // Each demo is fitted on its own (fit() shares nothing), by `jobs` threads taking the next
  // index; results are stored by index, so the file is the same for any number of jobs. After a
  // failure no new demo is started, but the ones already taken (all before it) finish, so the
  // error reported is the first failing demo's in input order, as with one job.
  struct Fitted {
    std::optional<CartesianDmp> dmp;
    FitReport report;
    Reproduction reproduction;
    std::exception_ptr error;
  };
  std::vector<Fitted> fitted(db.size());
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  // Progress is drawn by the main thread only (it owns stderr's line): with one job after each
  // demo, with more while it waits for the workers, woken by each finished demo.
  cli::Progress progress = cli::Progress::on_stderr(kTool, "demo", db.size());
  std::mutex mutex;
  std::condition_variable changed;
  std::size_t finished_demos = 0;  // guarded by mutex
  const auto work = [&](bool report) {
    for (;;) {
      if (failed.load()) return;
      const std::size_t i = next.fetch_add(1);
      if (i >= db.size()) return;
      Fitted& out = fitted[i];
      try {
        out.dmp = fit_with_place(db[i], options, out.report, a.input);
        if (want_residuals) out.reproduction = reproduction_error(*out.dmp, db[i]);
      } catch (...) {
        out.error = std::current_exception();
        failed.store(true);
      }
      {
        const std::lock_guard<std::mutex> lock(mutex);
        ++finished_demos;
      }
      if (report) progress.update(finished_demos);
      changed.notify_one();
    }
  };
  const std::size_t threads = std::min<std::size_t>(static_cast<std::size_t>(a.jobs), db.size());
  if (threads <= 1) {
    work(true);
  } else {
    std::vector<std::thread> pool;
    pool.reserve(threads);
    try {
      for (std::size_t t = 0; t < threads; ++t) pool.emplace_back(work, false);
    } catch (...) {  // no thread could be made: stop the running ones before reporting it
      failed.store(true);
      for (std::thread& thread : pool) thread.join();
      throw;
    }
    // Redraw on every finished demo until all are done or one failed (the join then waits for
    // the demos already taken); the last redraw is always N/N when all succeeded.
    std::unique_lock<std::mutex> lock(mutex);
    for (std::size_t done = 0;;) {
      changed.wait(lock, [&] { return finished_demos != done || failed.load(); });
      done = finished_demos;
      lock.unlock();
      progress.update(done);
      lock.lock();
      if (done == db.size() || failed.load()) break;
    }
    lock.unlock();
    for (std::thread& thread : pool) thread.join();
  }
  for (const Fitted& f : fitted) {
    if (f.error) std::rethrow_exception(f.error);
  }

  std::vector<std::string> lines;
  for (std::size_t i = 0; i < db.size(); ++i) {
    const Trajectory& demo = db[i];
    const FitReport& report = fitted[i].report;
    file.dmps.push_back(std::move(*fitted[i].dmp));
    if (!want_residuals) continue;
    const Reproduction& r = fitted[i].reproduction;
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", demo.name, demo.size(),
                       file.dmps.back().tau, r.rms_position, r.max_position, r.rms_orientation,
                       r.max_orientation, report.rms_position, report.max_position,
                       report.rms_orientation, report.max_orientation);
    constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;
    lines.push_back(fmt::format(
        "{}: demo {}: {} samples, tau {:.6g} s: position RMS {:.4g} mm max {:.4g} mm, "
        "orientation RMS {:.4g} deg max {:.4g} deg; forcing residual RMS {:.4g} (position), "
        "{:.4g} (orientation)",
        kTool, demo.name, demo.size(), file.dmps.back().tau, 1e3 * r.rms_position,
        1e3 * r.max_position, kDegPerRad * r.rms_orientation, kDegPerRad * r.max_orientation,
        report.rms_position, report.rms_orientation));
  }

  if (inv.provenance) {
    io::DmpProvenance p;
    p.tool = kTool;
    p.version = kVersion;
    p.command_line = inv.command_line;
    p.settings["input"] = cli::display_name(a.input);
    p.settings["position_scale"] = a.position_scale;
    p.settings["basis"] = std::int64_t{options.n_basis};
    p.settings["ridge"] = options.ridge;
    p.settings["smoothing_sigma_s"] =
        options.smoothing.enabled ? options.smoothing.bandwidth_s : 0.0;
    p.settings["smoothing_degree"] = std::int64_t{options.smoothing.degree};
    p.settings["recorded_derivatives"] = options.use_recorded_derivatives;
    file.provenance = p;
  }
  // The residuals file first: the DMP file on stdout may feed a pipe that should only see it
  // complete, and neither appears when the other could not be made.
  if (!a.residuals_file.empty()) cli::write_file_atomically(a.residuals_file, csv);
  io::write_dmp_json(a.output, file);
  if (a.residuals && a.residuals_file.empty()) {
    for (const std::string& line : lines) fmt::print(stderr, "{}\n", line);
  }
  return cli::kExitOk;
}

}  // namespace

int cdmp_fit_main(int argc, char** argv) {
  FitArgs args;
  return cli::run_main(
      kTool,
      "Fit Cartesian DMPs (position, and unit-quaternion orientation: Kramberger et al. 2016, "
      "Eqs. 1-5) to each demonstration of a trajectory file and write their parameters as JSON.",
      argc, argv, [&](CLI::App& app, cli::Invocation&) { configure(app, args); },
      [&](const cli::Invocation& inv) { return run(args, inv); });
}

}  // namespace cdmp::tools
