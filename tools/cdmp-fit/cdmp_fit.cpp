// cdmp-fit: learn Cartesian DMPs from demonstrations (man/cdmp-fit.1).
#include "cdmp-fit/cdmp_fit.hpp"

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

#include "cdmp/detail/printable.hpp"
#include "cdmp/error.hpp"
#include "cdmp/fit.hpp"
#include "cdmp/io/dmp_json.hpp"
#include "cdmp/io/trajectory_io.hpp"
#include "cdmp/rollout.hpp"
#include "cdmp/version.hpp"
#include "common/input_notes.hpp"
#include "common/output_safety.hpp"

namespace cdmp::tools::cdmp_fit {

namespace {

// More threads than this is a typo, not a machine.
constexpr int kMaxJobs = 1024;

// --residuals: the fitted DMP against the recording (cdmp::reproduction_error, RK4 in steps of
// about tau / max(500, 10 N), one per sample interval or more: its integration error is far below
// any fit error worth reporting).
Reproduction reproduction_error(const CartesianDmp& dmp, const Trajectory& demo) {
  return cdmp::reproduction_error(dmp, demo.ts, demo.ps, demo.qs);
}

// fit(), with the input file (and the demo, when it has a name) as the place of a DataError;
// the library knows only the demo.
// `report` may be null: the forcing residuals then cost nothing (a second pass over the demo).
CartesianDmp fit_with_place(const Trajectory& demo, const FitOptions& options, FitReport* report,
                            FitRecord* record, const std::string& input) {
  cli::check_basis_for(options, demo, io::display_name(input));
  try {
    return fit(demo, options, report, record);
  } catch (const DataError& e) {
    std::string what = e.what();
    if (!e.where().empty() && what.rfind(e.where() + ": ", 0) == 0) {
      what = what.substr(e.where().size() + 2);
    }
    const std::string demo_part =
        demo.name.empty() ? "" : fmt::format("demo '{}': ", detail::printable(demo.name));
    throw DataError(io::display_name(input), demo_part + what);
  }
}

void add_options(CLI::App& app, Args& a) {
  cli::add_input_options(app, a.input, "input",
                         "Demonstrations: trajectory files (CSV, HDF5, robomimic, .npy; the "
                         "layout detected from the content), each holding one demo or a "
                         "database of many, read as one database; - (the default) reads stdin",
                         false, true);
  cli::add_output_option(app, a.output, "DMP parameter file (JSON)");
  cli::add_fit_options(app, a.fit);
  cli::add_recorded_derivatives_option(app, a.fit);
  app.add_option("--demo", a.demos,
                 "Fit only this demo (repeatable; default: every demo of the input)")
      ->allow_extra_args(false)
      ->type_name("NAME");
  cli::add_input_scale_option(app, a.position_scale);
  cli::add_read_options(app, a.read);
  app.add_flag("-q,--quiet", a.quiet,
               "Do not print notes on stderr (normalized quaternions, positions beyond 10 m, "
               "recorded derivatives that disagree with the samples)");
  app.add_flag("--residuals", a.residuals,
               "Report per-demo fit residuals on stderr: the fitted DMP run from the recorded "
               "start (RK4, steps of about tau / max(500, 10 N)) against the recording, and the "
               "forcing-term "
               "residuals");
  app.add_option("--residuals-file", a.residuals_file,
                 "Write the per-demo residuals as CSV to this file instead of stderr")
      ->type_name("FILE");
  app.add_flag("-v,--verbose", a.verbose,
               "Say on stderr, per demo, what the fit used: N, the smoothing bandwidths chosen "
               "and the noise estimated, recorded derivatives");
  app.add_option("-j,--jobs", a.jobs,
                 "Fit this many demos at the same time (threads); the output does not depend on "
                 "it")
      ->capture_default_str()
      ->check(CLI::Range(1, kMaxJobs));
}

/// What is known of one demo of the output: read, fitted, its DMP's text until written.
struct Fitted {
  Eigen::Index samples = 0;
  bool read = false;
  bool finished = false;  // fit_one is done with it (guarded by the batch's mutex with --jobs)
  std::string name;       // of the fitted DMP
  double tau = 0.0;
  std::string entry;  // the DMP's JSON text (io::format_dmp_entry), made where it was fitted
  FitReport report;
  FitRecord record;
  Reproduction reproduction;
  std::exception_ptr error;
};

// Each demo is fitted on its own (fit() shares nothing) as soon as it has been read, while the
// next is read (io::for_each_trajectory): with --jobs N by N - 1 worker threads fed through a
// short queue and by the reading thread itself when the queue is long; with one job by the
// reading thread alone. A demo is dropped once fitted, so memory holds a few demos, not the
// file. Results are stored by output place, so the file is the same for any number of jobs, and
// so are the errors: a read error first (the reading goes on after a failed fit), then a missing
// --demo, then the failed fit that comes first in the output (after a failure, only demos placed
// before it are still fitted), then a DMP file that cannot be made.
//
// The DMP file is written entry by entry, in output order, as soon as the fits before it are
// done, when its target is a file that commit() replaces (io::AtomicOutput::replaces): the text
// then never waits whole in memory, and writing it overlaps the fitting. Stdout and devices get
// it all at once at the end. The target is opened at the first entry; when that fails the text
// is held and the error comes at the end, after the read and fit errors.
class FitBatch {
 public:
  FitBatch(const Args& a, const std::optional<io::DmpProvenance>& provenance, cli::Streams& s)
      : a_(a),
        streams_(s),
        options_(a.fit.resolve()),
        want_residuals_(a.residuals || !a.residuals_file.empty()),
        jobs_(static_cast<std::size_t>(a.jobs)),
        queue_limit_(2 * jobs_),
        notes_(a.position_scale),
        writer_(provenance) {
    for (const std::string& name : a.demos) wanted_.emplace(name, wanted_.size());
    writer_.begin(held_);
  }

  /// Reads the input, fitting each demo as it comes; returns when every demo is fitted.
  void read_and_fit();
  /// Throws the outcome's error, if any: a missing --demo, then the first failed fit.
  void check() const;
  /// The residual table (--residuals-file) and the lines of --residuals.
  void residuals(std::string& csv, std::vector<std::string>& lines) const;
  /// Writes the DMP file and the residuals file.
  void write(const std::string& residuals_csv);
  /// The --verbose lines, one per demo fitted.
  void describe(std::ostream& err) const {
    for (const Fitted& f : fitted_) {
      if (f.read) err << kTool.name << ": " << cli::describe_fit(f.name, f.record) << '\n';
    }
  }
  /// What the reading normalized and found implausible.
  const cli::InputNotes& notes() const { return notes_; }

 private:
  struct Job {
    std::size_t place;
    Fitted* out;  // fitted_[place], whose address stays while fitted_ grows
    Trajectory demo;
  };
  static constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();

  void fit_one(Job& job);
  void start(std::size_t count);
  Fitted& slot(std::size_t place);
  void write_ready(std::unique_lock<std::mutex>* lock);
  void open_output();
  void fit_next(std::unique_lock<std::mutex>& lock);
  void worker();
  void stop_workers();
  void take(std::size_t count, Trajectory&& demo);
  void drain();

  const Args& a_;
  cli::Streams& streams_;
  const FitOptions options_;
  const bool want_residuals_;
  // The reading thread is one of the --jobs: it starts jobs - 1 workers and fits a demo itself
  // whenever more than queue_limit_ wait, so that neither the reading (which HDF5 allows one
  // thread only) nor the fitting leaves a core idle.
  const std::size_t jobs_;
  const std::size_t queue_limit_;
  std::map<std::string, std::size_t> wanted_;  // --demo: name -> its place in the output
  std::deque<Fitted> fitted_;  // by output place; grows as demos come when their count is unknown
  std::vector<std::string> names_;  // every demo of the input, for a missing --demo
  std::optional<cli::Progress> progress_;
  std::size_t queued_ = 0;                        // demos handed to fitting
  std::atomic<std::size_t> first_failed_{kNone};  // the smallest output place whose fit failed
  cli::InputNotes notes_;                         // filled by the reading thread

  // Writing (write_ready).
  io::DmpJsonWriter writer_;
  std::optional<io::AtomicOutput> output_;
  bool output_tried_ = false;
  std::ostringstream held_;         // the text while it is not streamed
  std::ostream* text_ = &held_;     // where the writer writes
  std::size_t next_entry_ = 0;      // the first output place not yet written
  bool writing_ = false;            // a thread is writing: the others leave the ready entries
  std::exception_ptr write_error_;  // what stopped the writing (rethrown after the other errors)

  // The workers (--jobs > 1) and what they share with the reading thread, guarded by mutex_.
  std::mutex mutex_;
  std::condition_variable work_ready_;  // a job was queued, or the reading ended
  std::condition_variable changed_;     // a job was taken or finished
  std::deque<Job> queue_;
  bool reading_ended_ = false;
  std::size_t finished_ = 0;
  std::vector<std::thread> pool_;
};

void FitBatch::fit_one(Job& job) {
  Fitted& out = *job.out;
  if (job.place > first_failed_.load()) return;  // a failure before it decides the outcome
  try {
    const CartesianDmp dmp =
        fit_with_place(job.demo, options_, want_residuals_ ? &out.report : nullptr, &out.record,
                       a_.input.display());
    if (want_residuals_) out.reproduction = reproduction_error(dmp, job.demo);
    const io::DmpSettings settings = cli::fit_settings(out.record);
    out.entry = io::format_dmp_entry(dmp, streams_.invocation.provenance ? &settings : nullptr);
    out.name = dmp.name;
    out.tau = dmp.tau;
  } catch (...) {
    out.error = std::current_exception();
    std::size_t seen = first_failed_.load();
    while (job.place < seen && !first_failed_.compare_exchange_weak(seen, job.place)) {
    }
  }
}

// Opens the target at the first entry; what was held goes to it when it is replaced at commit().
void FitBatch::open_output() {
  output_tried_ = true;
  try {
    output_.emplace(a_.output);
  } catch (const IoError&) {
    // Tried again at the end, where this error takes its place after the others.
  }
  if (output_ && output_->replaces()) {
    text_ = &output_->stream();
    const std::string head = held_.str();
    text_->write(head.data(), static_cast<std::streamsize>(head.size()));
    held_.str("");
  }
}

// Writes the finished entries from next_entry_ on, up to one not fitted (yet). With --jobs it is
// called with `lock` holding mutex_ and writes without it. An error while writing (no memory) is
// kept, not thrown in a worker thread, and ends the writing; the DMP file is then not made.
void FitBatch::write_ready(std::unique_lock<std::mutex>* lock) {
  if (writing_ || write_error_) return;
  writing_ = true;
  while (next_entry_ < fitted_.size() && fitted_[next_entry_].finished &&
         !fitted_[next_entry_].entry.empty()) {
    Fitted& f = fitted_[next_entry_++];
    if (lock != nullptr) lock->unlock();
    try {
      if (!output_tried_) open_output();
      writer_.add(*text_, f.name, f.entry);
      std::string().swap(f.entry);  // written: its memory goes back
    } catch (...) {
      write_error_ = std::current_exception();
    }
    if (lock != nullptr) lock->lock();
    if (write_error_) break;
  }
  writing_ = false;
}

// Takes the first queued job and fits it; `lock` holds mutex_ before and after.
void FitBatch::fit_next(std::unique_lock<std::mutex>& lock) {
  Job job = std::move(queue_.front());
  queue_.pop_front();
  lock.unlock();
  fit_one(job);
  job.demo = Trajectory();  // freed before the lock is taken again
  lock.lock();
  job.out->finished = true;
  ++finished_;
  changed_.notify_all();
  write_ready(&lock);
}

void FitBatch::worker() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    work_ready_.wait(lock, [&] { return !queue_.empty() || reading_ended_; });
    if (queue_.empty()) return;
    fit_next(lock);
  }
}

void FitBatch::stop_workers() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    reading_ended_ = true;
  }
  work_ready_.notify_all();
  for (std::thread& thread : pool_) thread.join();
  pool_.clear();
}

// At the first demo: the places of the output (all of them when `count`, the file's number of
// demos, is known, else made as demos come), the progress line and the workers.
void FitBatch::start(std::size_t count) {
  const std::size_t total = wanted_.empty() ? count : wanted_.size();
  fitted_.resize(total);
  progress_.emplace(streams_.progress("demo", total));
  const std::size_t threads = total == 0 ? jobs_ : std::min(jobs_, total);
  for (std::size_t t = 1; t < threads; ++t) pool_.emplace_back([this] { worker(); });
}

// The output place `place`, made if the count of demos was not known; under mutex_ while workers
// read fitted_.
Fitted& FitBatch::slot(std::size_t place) {
  std::unique_lock<std::mutex> lock(mutex_, std::defer_lock);
  if (!pool_.empty()) lock.lock();
  while (fitted_.size() <= place) fitted_.emplace_back();
  return fitted_[place];
}

// The sink of the reading: one demo (of `count`, or 0: not known), fitted here or queued for a
// worker.
void FitBatch::take(std::size_t count, Trajectory&& demo) {
  names_.push_back(demo.name);
  if (!progress_) start(count);
  std::size_t place = names_.size() - 1;
  if (!wanted_.empty()) {
    const auto it = wanted_.find(demo.name);
    if (it == wanted_.end()) return;  // not asked for
    place = it->second;
  }
  if (a_.position_scale != 1.0) cli::scale_positions(demo, a_.position_scale);
  Fitted& out = slot(place);
  out.samples = demo.size();
  out.read = true;
  ++queued_;
  Job job{place, &out, std::move(demo)};
  if (pool_.empty()) {
    fit_one(job);
    out.finished = true;
    write_ready(nullptr);
    progress_->update(queued_);
    return;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  queue_.push_back(std::move(job));
  work_ready_.notify_one();
  while (queue_.size() > queue_limit_) fit_next(lock);
  const std::size_t done = finished_;
  lock.unlock();
  progress_->update(done);  // this thread owns stderr's line
}

// After the reading: what is still queued is fitted here too; the last redraw is always N/N
// when every demo was fitted.
void FitBatch::drain() {
  if (pool_.empty()) return;
  std::unique_lock<std::mutex> lock(mutex_);
  for (std::size_t done = kNone; done != queued_;) {
    while (!queue_.empty()) fit_next(lock);
    changed_.wait(lock, [&] { return finished_ != done; });
    done = finished_;
    lock.unlock();
    progress_->update(done);
    lock.lock();
  }
  lock.unlock();
  stop_workers();
}

void FitBatch::read_and_fit() {
  const io::ReadOptions read = a_.read.options(notes_.normalized(), notes_.skipped());
  try {
    io::for_each_trajectory(a_.input.inputs, read,
                            [this](std::size_t, std::size_t count, Trajectory&& demo) {
                              notes_.inspect(demo);
                              take(count, std::move(demo));
                            });
  } catch (...) {
    stop_workers();  // the read error is the outcome; nothing fitted matters now
    throw;
  }
  drain();
}

void FitBatch::check() const {
  for (const std::string& name : a_.demos) {
    if (!fitted_[wanted_.at(name)].read) {
      throw UsageError(fmt::format("--demo {}: {} has no such demo (it has {})", name,
                                   a_.input.display(), io::name_list(names_)));
    }
  }
  if (first_failed_.load() != kNone) std::rethrow_exception(fitted_[first_failed_.load()].error);
}

void FitBatch::residuals(std::string& csv, std::vector<std::string>& lines) const {
  csv =
      "demo,samples,tau,rms_position_m,max_position_m,rms_orientation_rad,max_orientation_rad,"
      "rms_forcing_position,max_forcing_position,rms_forcing_orientation,"
      "max_forcing_orientation\n";
  for (const Fitted& f : fitted_) {
    if (!want_residuals_) break;
    const FitReport& report = f.report;
    const Reproduction& r = f.reproduction;
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", io::csv_field(f.name), f.samples,
                       f.tau, r.rms_position, r.max_position, r.rms_orientation, r.max_orientation,
                       report.rms_position, report.max_position, report.rms_orientation,
                       report.max_orientation);
    constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;
    lines.push_back(fmt::format(
        "{}: demo {}: {} samples, tau {:.6g} s: position RMS {:.4g} mm max {:.4g} mm, "
        "orientation RMS {:.4g} deg max {:.4g} deg; forcing residual RMS {:.4g} (position), "
        "{:.4g} (orientation)",
        kTool.name, f.name, f.samples, f.tau, 1e3 * r.rms_position, 1e3 * r.max_position,
        kDegPerRad * r.rms_orientation, kDegPerRad * r.max_orientation, report.rms_position,
        report.rms_orientation));
  }
}

void FitBatch::write(const std::string& residuals_csv) {
  // Every demo is fitted and the workers are gone: what is not written yet (--demo places
  // before the reading reached them) is written now, by this thread alone.
  write_ready(nullptr);
  if (write_error_) std::rethrow_exception(write_error_);
  writer_.finish(*text_);
  // The residuals file is committed first, the DMP file on stdout may feed a pipe that should
  // only see it complete, and neither appears when the other could not be made: the DMP file's
  // target is made before the residuals are written.
  if (!output_) output_.emplace(a_.output);  // the error of a target that cannot be made, if so
  if (!a_.residuals_file.empty()) io::write_file_atomically(a_.residuals_file, residuals_csv);
  if (text_ == &held_) {
    const std::string whole = held_.str();
    output_->stream().write(whole.data(), static_cast<std::streamsize>(whole.size()));
  }
  output_->commit();
}

std::optional<io::DmpProvenance> provenance_of(const Args& a, const cli::Invocation& inv) {
  std::optional<io::DmpProvenance> provenance;
  if (!inv.provenance) return provenance;
  const FitOptions options = a.fit.resolve();
  io::DmpProvenance& p = provenance.emplace();
  p.tool = kTool.name;
  p.version = kVersion;
  p.command_line = inv.command_line;
  p.settings["input"] = a.input.display();
  p.settings["position_scale"] = a.position_scale;
  // What was asked; what each DMP's fit used is in its own "fit" settings (cli::fit_settings).
  if (options.basis_search) {
    p.settings["basis"] = std::string("auto");
    p.settings["fit_tolerance_rad"] = options.basis_search->tolerance_rad;
    p.settings["fit_tolerance_m"] = options.basis_search->tolerance_m;
  } else {
    p.settings["basis"] = std::int64_t{options.n_basis};
  }
  p.settings["ridge"] = options.ridge;
  if (options.smoothing.enabled && options.smoothing.automatic) {
    p.settings["smoothing"] = std::string("auto");
  } else {
    p.settings["smoothing"] = options.smoothing.enabled ? options.smoothing.bandwidth_s : 0.0;
  }
  p.settings["smoothing_degree"] = std::int64_t{options.smoothing.degree};
  return provenance;
}

}  // namespace

Args parse(CLI::App& app, int argc, const char* const* argv) {
  Args a;
  add_options(app, a);
  cli::parse_command_line(app, argc, argv);
  if (a.residuals_file == "-" && a.output == "-") {
    throw UsageError("--residuals-file - and the DMP file cannot both go to stdout; use -o");
  }
  a.input.resolve();
  cli::check_outputs(a.input.named(""), {{"-o", a.output}, {"--residuals-file", a.residuals_file}});
  // --demo: each name once; its place in the list is the DMP's place in the output.
  std::map<std::string, std::size_t> wanted;
  for (const std::string& name : a.demos) {
    if (!wanted.emplace(name, wanted.size()).second) {
      throw UsageError(fmt::format("--demo {} is given more than once", name));
    }
  }
  return a;
}

int run(const Args& a, cli::Streams& streams) {
  FitBatch batch(a, provenance_of(a, streams.invocation), streams);
  batch.read_and_fit();
  batch.check();
  std::string csv;
  std::vector<std::string> lines;
  batch.residuals(csv, lines);
  batch.write(csv);
  if (a.residuals && a.residuals_file.empty()) {
    for (const std::string& line : lines) streams.err << line << '\n';
  }
  if (a.verbose) batch.describe(streams.err);
  // After the work, so that a failure stays one line on stderr.
  if (!a.quiet) {
    batch.notes().print(streams.err, kTool.name, a.input.display(), "--position-scale 0.001");
  }
  return cli::kExitOk;
}

const cli::Tool<Args> kTool{
    "cdmp-fit",
    "Fit Cartesian DMPs (position, and unit-quaternion orientation: Kramberger et al. 2016, "
    "Eqs. 1-5) to each demonstration of a trajectory file and write their parameters as JSON.",
    parse, run};

}  // namespace cdmp::tools::cdmp_fit
