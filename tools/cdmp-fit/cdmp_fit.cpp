// cdmp-fit: learn Cartesian DMPs from demonstrations (man/cdmp-fit.1).
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>
#include <vector>

#include "common/cli.hpp"
#include "cdmp/error.hpp"
#include "cdmp/fit.hpp"
#include "cdmp/io/dmp_json.hpp"
#include "cdmp/io/trajectory_io.hpp"
#include "cdmp/rollout.hpp"
#include "common/tools.hpp"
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

// fit(), with the input file (and the demo, when it has a name) as the place of a DataError;
// the library knows only the demo.
// `report` may be null: the forcing residuals then cost nothing (a second pass over the demo).
CartesianDmp fit_with_place(const Trajectory& demo, const FitOptions& options, FitReport* report,
                            const std::string& input) {
  try {
    return fit(demo, options, report);
  } catch (const DataError& e) {
    std::string what = e.what();
    if (!e.where().empty() && what.rfind(e.where() + ": ", 0) == 0) {
      what = what.substr(e.where().size() + 2);
    }
    const std::string demo_part = demo.name.empty() ? "" : fmt::format("demo '{}': ", demo.name);
    throw DataError(io::display_name(input), demo_part + what);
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
  // --demo: each name once; its place in the list is the DMP's place in the output.
  std::map<std::string, std::size_t> wanted;
  for (const std::string& name : a.demos) {
    if (!wanted.emplace(name, wanted.size()).second) {
      throw UsageError(fmt::format("--demo {} is given more than once", name));
    }
  }
  const bool want_residuals = a.residuals || !a.residuals_file.empty();
  std::optional<io::DmpProvenance> provenance;
  if (inv.provenance) {
    io::DmpProvenance& p = provenance.emplace();
    p.tool = kTool;
    p.version = kVersion;
    p.command_line = inv.command_line;
    p.settings["input"] = io::display_name(a.input);
    p.settings["position_scale"] = a.position_scale;
    p.settings["basis"] = std::int64_t{options.n_basis};
    p.settings["ridge"] = options.ridge;
    p.settings["smoothing_sigma_s"] =
        options.smoothing.enabled ? options.smoothing.bandwidth_s : 0.0;
    p.settings["smoothing_degree"] = std::int64_t{options.smoothing.degree};
    p.settings["recorded_derivatives"] = options.use_recorded_derivatives;
  }
  io::DmpJsonWriter writer(provenance);

  // Each demo is fitted on its own (fit() shares nothing) as soon as it has been read, while
  // the next is read (io::for_each_trajectory): with --jobs N by N - 1 worker threads fed through
  // a short queue and by the reading thread itself when the queue is long; with one job by the
  // reading thread alone. A demo is dropped once fitted, so memory holds a few demos, not the
  // file. Results are stored by output place, so the file is the same for any number of jobs,
  // and so are the errors: a read error first (the reading goes on after a failed fit), then a
  // missing --demo, then the failed fit that comes first in the output (after a failure, only
  // demos placed before it are still fitted), then a DMP file that cannot be made.
  struct Fitted {
    Eigen::Index samples = 0;
    bool read = false;
    bool finished = false;  // fit_one is done with it (guarded by `mutex` with --jobs)
    std::string name;       // of the fitted DMP
    double tau = 0.0;
    std::string entry;  // the DMP's JSON text (io::format_dmp_entry), made where it was fitted
    FitReport report;
    Reproduction reproduction;
    std::exception_ptr error;
  };
  struct Job {
    std::size_t place;
    Trajectory demo;
  };
  std::vector<Fitted> fitted;
  std::vector<std::string> names;  // every demo of the input, for a missing --demo
  std::optional<cli::Progress> progress;
  std::size_t queued = 0;  // demos handed to fitting
  constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  std::atomic<std::size_t> first_failed{kNone};  // the smallest output place whose fit failed
  const auto fit_one = [&](Job& job) {
    Fitted& out = fitted[job.place];
    if (job.place > first_failed.load()) return;  // a failure before it decides the outcome
    try {
      const CartesianDmp dmp =
          fit_with_place(job.demo, options, want_residuals ? &out.report : nullptr, a.input);
      if (want_residuals) out.reproduction = reproduction_error(dmp, job.demo);
      out.entry = io::format_dmp_entry(dmp);
      out.name = dmp.name;
      out.tau = dmp.tau;
    } catch (...) {
      out.error = std::current_exception();
      std::size_t seen = first_failed.load();
      while (job.place < seen && !first_failed.compare_exchange_weak(seen, job.place)) {
      }
    }
  };

  // The DMP file is written entry by entry, in output order, as soon as the fits before it are
  // done, when its target is a file that commit() replaces (io::AtomicOutput::replaces): the
  // text then never waits whole in memory, and writing it overlaps the fitting. Stdout and
  // devices get it all at once at the end. The target is opened at the first entry; when that
  // fails the text is held and the error comes at the end, after the read and fit errors.
  std::optional<io::AtomicOutput> output;
  bool output_tried = false;
  std::ostringstream held;         // the text while it is not streamed
  std::ostream* text = &held;      // where the writer writes
  std::size_t next_entry = 0;      // the first output place not yet written
  bool writing = false;            // a thread is writing: the others leave the ready entries to it
  std::exception_ptr write_error;  // what stopped the writing (rethrown after the other errors)
  writer.begin(held);
  // Writes the finished entries from next_entry on, up to one not fitted (yet). With --jobs it
  // is called with `lock` holding `mutex` and writes without it.
  // An error while writing (no memory) is kept, not thrown in a worker thread, and ends the
  // writing; the DMP file is then not made.
  const auto write_ready = [&](std::unique_lock<std::mutex>* lock) {
    if (writing || write_error) return;
    writing = true;
    while (next_entry < fitted.size() && fitted[next_entry].finished &&
           !fitted[next_entry].entry.empty()) {
      Fitted& f = fitted[next_entry++];
      if (lock != nullptr) lock->unlock();
      try {
        if (!output_tried) {
          output_tried = true;
          try {
            output.emplace(a.output);
          } catch (const IoError&) {
            // Tried again at the end, where this error takes its place after the others.
          }
          if (output && output->replaces()) {
            text = &output->stream();
            const std::string head = held.str();
            text->write(head.data(), static_cast<std::streamsize>(head.size()));
            held.str("");
          }
        }
        writer.add(*text, f.name, f.entry);
        std::string().swap(f.entry);  // written: its memory goes back
      } catch (...) {
        write_error = std::current_exception();
      }
      if (lock != nullptr) lock->lock();
      if (write_error) break;
    }
    writing = false;
  };

  // The workers (--jobs > 1) and what they share with the reading thread, guarded by `mutex`.
  const std::size_t jobs = static_cast<std::size_t>(a.jobs);
  std::mutex mutex;
  std::condition_variable work_ready;  // a job was queued, or the reading ended
  std::condition_variable changed;     // a job was taken or finished
  std::deque<Job> queue;
  bool reading_ended = false;
  std::size_t finished = 0;
  std::vector<std::thread> pool;
  // Takes the first queued job and fits it; `lock` holds `mutex` before and after.
  const auto fit_next = [&](std::unique_lock<std::mutex>& lock) {
    Job job = std::move(queue.front());
    queue.pop_front();
    lock.unlock();
    fit_one(job);
    job.demo = Trajectory();  // freed before the lock is taken again
    lock.lock();
    fitted[job.place].finished = true;
    ++finished;
    changed.notify_all();
    write_ready(&lock);
  };
  const auto worker = [&] {
    std::unique_lock<std::mutex> lock(mutex);
    for (;;) {
      work_ready.wait(lock, [&] { return !queue.empty() || reading_ended; });
      if (queue.empty()) return;
      fit_next(lock);
    }
  };
  const auto stop_workers = [&] {
    {
      const std::lock_guard<std::mutex> lock(mutex);
      reading_ended = true;
    }
    work_ready.notify_all();
    for (std::thread& thread : pool) thread.join();
    pool.clear();
  };
  // The reading thread is one of the --jobs: it starts jobs - 1 workers and fits a demo itself
  // whenever more than this many wait, so that neither the reading (which HDF5 allows one
  // thread only) nor the fitting leaves a core idle.
  const std::size_t queue_limit = 2 * jobs;

  io::ReadOptions read;
  read.quat_order = a.quat_order;
  const auto sink = [&](std::size_t, std::size_t count, Trajectory&& demo) {
    names.push_back(demo.name);
    if (!progress) {
      fitted.resize(wanted.empty() ? count : wanted.size());
      progress.emplace(cli::Progress::on_stderr(kTool, "demo", fitted.size()));
      const std::size_t threads = std::min(jobs, fitted.size());
      if (threads > 1) {
        for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(worker);
      }
    }
    std::size_t place = names.size() - 1;
    if (!wanted.empty()) {
      const auto it = wanted.find(demo.name);
      if (it == wanted.end()) return;  // not asked for
      place = it->second;
    }
    if (a.position_scale != 1.0) scale_positions(demo, a.position_scale);
    Fitted& out = fitted[place];
    out.samples = demo.size();
    out.read = true;
    ++queued;
    Job job{place, std::move(demo)};
    if (pool.empty()) {
      fit_one(job);
      out.finished = true;
      write_ready(nullptr);
      progress->update(queued);
      return;
    }
    std::unique_lock<std::mutex> lock(mutex);
    queue.push_back(std::move(job));
    work_ready.notify_one();
    while (queue.size() > queue_limit) fit_next(lock);
    const std::size_t done = finished;
    lock.unlock();
    progress->update(done);  // this thread owns stderr's line
  };
  try {
    io::for_each_trajectory(a.input, read, sink);
  } catch (...) {
    stop_workers();  // the read error is the outcome; nothing fitted matters now
    throw;
  }
  if (!pool.empty()) {
    // What is still queued is fitted here too; the last redraw is always N/N when every demo
    // was fitted.
    std::unique_lock<std::mutex> lock(mutex);
    for (std::size_t done = kNone; done != queued;) {
      while (!queue.empty()) fit_next(lock);
      changed.wait(lock, [&] { return finished != done; });
      done = finished;
      lock.unlock();
      progress->update(done);
      lock.lock();
    }
    lock.unlock();
    stop_workers();
  }
  for (const std::string& name : a.demos) {
    if (!fitted[wanted[name]].read) {
      throw UsageError(fmt::format("--demo {}: {} has no such demo (it has {})", name,
                                   io::display_name(a.input), io::name_list(names)));
    }
  }
  if (first_failed.load() != kNone) std::rethrow_exception(fitted[first_failed.load()].error);

  std::string csv =
      "demo,samples,tau,rms_position_m,max_position_m,rms_orientation_rad,max_orientation_rad,"
      "rms_forcing_position,max_forcing_position,rms_forcing_orientation,"
      "max_forcing_orientation\n";
  std::vector<std::string> lines;
  for (const Fitted& f : fitted) {
    if (!want_residuals) break;
    const FitReport& report = f.report;
    const Reproduction& r = f.reproduction;
    csv +=
        fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", f.name, f.samples, f.tau, r.rms_position,
                    r.max_position, r.rms_orientation, r.max_orientation, report.rms_position,
                    report.max_position, report.rms_orientation, report.max_orientation);
    constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;
    lines.push_back(fmt::format(
        "{}: demo {}: {} samples, tau {:.6g} s: position RMS {:.4g} mm max {:.4g} mm, "
        "orientation RMS {:.4g} deg max {:.4g} deg; forcing residual RMS {:.4g} (position), "
        "{:.4g} (orientation)",
        kTool, f.name, f.samples, f.tau, 1e3 * r.rms_position, 1e3 * r.max_position,
        kDegPerRad * r.rms_orientation, kDegPerRad * r.max_orientation, report.rms_position,
        report.rms_orientation));
  }

  // Every demo is fitted and the workers are gone: what is not written yet (--demo places
  // before the reading reached them) is written now, by this thread alone.
  write_ready(nullptr);
  if (write_error) std::rethrow_exception(write_error);
  writer.finish(*text);
  // The residuals file is committed first, the DMP file on stdout may feed a pipe that should
  // only see it complete, and neither appears when the other could not be made: the DMP file's
  // target is made before the residuals are written.
  if (!output) output.emplace(a.output);  // the error of a target that cannot be made, if so
  if (!a.residuals_file.empty()) io::write_file_atomically(a.residuals_file, csv);
  if (text == &held) {
    const std::string whole = held.str();
    output->stream().write(whole.data(), static_cast<std::streamsize>(whole.size()));
  }
  output->commit();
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
