// lwr-generalize: DMP parameters for unseen queries from a database of demonstrations, by the
// generalization of Kramberger et al. 2016, Sec. IV (man/lwr-generalize.1).
#include "lwr-generalize/lwr_generalize.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <initializer_list>
#include <optional>
#include <tuple>
#include <utility>
#include <vector>

#include "cdmp/detail/printable.hpp"
#include "cdmp/error.hpp"
#include "cdmp/evaluate.hpp"
#include "cdmp/generalize.hpp"
#include "cdmp/io/dmp_json.hpp"
#include "cdmp/io/trajectory_io.hpp"
#include "cdmp/rollout.hpp"
#include "cdmp/version.hpp"
#include "common/input_notes.hpp"
#include "common/numbers.hpp"
#include "common/output_safety.hpp"

namespace cdmp::tools::lwr_generalize {

namespace {

struct NamedQuery {
  std::string name;
  Eigen::VectorXd query;
  std::string place;  // file:line of a query from --queries, for errors that concern it
  std::optional<Eigen::Vector3d> start_position;  // input units, from the queries file
  std::optional<Quat> start_orientation;
};

// The start-pose columns a queries file may have (issue 15): they are not query dimensions.
constexpr std::array<const char*, 3> kStartPositionColumns{"start_px", "start_py", "start_pz"};
constexpr std::array<const char*, 4> kStartOrientationColumns{"start_qw", "start_qx", "start_qy",
                                                              "start_qz"};

// The positions in `columns` of the names `wanted`: all of them, or none (empty); some but not
// all is an error naming the file.
template <std::size_t N>
std::vector<std::size_t> columns_of(const std::vector<std::string>& columns,
                                    const std::array<const char*, N>& wanted,
                                    const std::string& file) {
  std::vector<std::size_t> at;
  for (const char* name : wanted) {
    const auto it = std::find(columns.begin(), columns.end(), name);
    if (it != columns.end()) at.push_back(static_cast<std::size_t>(it - columns.begin()));
  }
  if (!at.empty() && at.size() != N) {
    throw DataError(file, fmt::format("a start pose needs all of the columns {}, found {} of them",
                                      fmt::join(wanted, ","), at.size()));
  }
  return at;
}

// The --queries file: a query table (man/cdmp-formats.5) whose key column, `name` or `demo`,
// may be left out; a row without a key is named query_00, query_01, ... Columns start_px,
// start_py, start_pz and start_qw, start_qx, start_qy, start_qz give the row's start pose.
std::vector<NamedQuery> read_queries(const std::string& path) {
  const io::QueryTable table = io::read_query_table(path, io::QueryKey::optional);
  const std::string file = io::display_name(path);
  const std::vector<std::size_t> pos = columns_of(table.columns, kStartPositionColumns, file);
  const std::vector<std::size_t> ori = columns_of(table.columns, kStartOrientationColumns, file);
  std::vector<Eigen::Index> dims;
  for (std::size_t c = 0; c < table.columns.size(); ++c) {
    if (std::find(pos.begin(), pos.end(), c) == pos.end() &&
        std::find(ori.begin(), ori.end(), c) == ori.end()) {
      dims.push_back(static_cast<Eigen::Index>(c));
    }
  }
  if (dims.empty()) throw DataError(file, "no query column beside the start pose");
  std::vector<NamedQuery> out;
  for (const io::QueryRow& row : table.rows) {
    NamedQuery q;
    q.name =
        row.name.empty() ? fmt::format("query_{:02d}", out.size()) : detail::printable(row.name);
    q.query = row.query(dims);
    q.place = fmt::format("{}:{}", file, row.line);
    const auto at = [&](std::size_t c) { return row.query(static_cast<Eigen::Index>(c)); };
    if (!pos.empty()) q.start_position = Eigen::Vector3d(at(pos[0]), at(pos[1]), at(pos[2]));
    if (!ori.empty()) {
      q.start_orientation = start_orientation_of(
          Eigen::Vector4d(at(ori[0]), at(ori[1]), at(ori[2]), at(ori[3])), q.place);
    }
    out.push_back(std::move(q));
  }
  return out;
}

void add_query_options(CLI::App& app, Args& a) {
  cli::add_input_options(app, a.database, "database",
                         "Demonstrations with a query each: HDF5 with a query attribute per "
                         "demo, CSV with a demo column and query columns s0,s1,... (or "
                         "--query-table), or several files read as one database (a manifest "
                         "gives their queries); - is stdin",
                         true, true);
  auto* one = app.add_option("--query", a.query,
                             "One query: its values separated by commas, e.g. 0.35 or 35,10")
                  ->type_name("S0[,S1...]");
  auto* many = app.add_option("--queries", a.queries_file,
                              "Query table of queries (cdmp-formats(5)): a header naming the "
                              "query dimensions and optionally a 'name' column; one DMP per row")
                   ->type_name("FILE");
  one->excludes(many);
  app.add_option("--query-table", a.query_table,
                 "Query table (cdmp-formats(5)) with a 'demo' column and one column per query "
                 "dimension, giving each demo of a CSV database its query")
      ->type_name("FILE")
      ->excludes("--manifest");
}

void add_output_options(CLI::App& app, Args& a) {
  cli::add_output_option(app, a.output,
                         "DMP parameter file (JSON) of all queries; with --leave-one-out the "
                         "CSV report");
  app.add_option("--trajectory", a.trajectory,
                 "Also write the rollout of every generalized DMP (at --dt) to this file")
      ->type_name("FILE");
  app.add_option("--difference-vectors", a.difference_vectors,
                 "Also write, per query, the difference vectors of Eq. 19 of every demo in the "
                 "kernel to the nearest demo's DMP and the fitted r(x) of Eq. 21 (half-angle "
                 "quaternion logs) to this CSV file (--method paper)")
      ->type_name("FILE");
  cli::add_format_option(app, a.format);
  app.add_option("--dt", a.dt, "Time step of --trajectory and of the leave-one-out rollouts, s")
      ->capture_default_str()
      ->check(cli::kPositiveNumber);
  cli::add_choice_option(app, "--integrator", a.integrator,
                         {{"euler", Integrator::euler}, {"rk4", Integrator::rk4}},
                         "Integrator of --trajectory and of the leave-one-out rollouts (as "
                         "cdmp-run's): euler, the paper's scheme (Eq. 11), or rk4")
      ->type_name("INTEGRATOR");
}

void add_method_options(CLI::App& app, Args& a, std::string& scale) {
  cli::add_choice_option<GeneralizeMethod>(
      app, "--method", a.method,
      {{"paper", GeneralizeMethod::paper}, {"naive", GeneralizeMethod::naive}},
      "Orientation shape: paper (difference vectors to the nearest demo, Eqs. 18-26) or "
      "naive (weighted quaternion components, normalized)");
  cli::add_choice_option<lwr::LocalModel>(
      app, "--local-model", a.model,
      {{"constant", lwr::LocalModel::constant},
       {"linear", lwr::LocalModel::linear},
       {"gpr", lwr::LocalModel::gpr}},
      "Model of every regression in the query: constant (the paper, Eqs. 28-29), linear "
      "(needs dim+1 demos in the kernel; no bias at the edges) or gpr (a Gaussian process over "
      "all the demos, Forte et al. 2012; --bandwidth does not apply)");
  cli::add_choice_option<lwr::SphereMean>(
      app, "--mean", a.mean,
      {{"karcher", lwr::SphereMean::karcher}, {"median", lwr::SphereMean::median}},
      "Mean on S^3 of start and goal orientations: karcher (squared Eq. 9 distance) or "
      "median (the literal Eq. 30)");
  app.add_option("--bandwidth", a.bandwidth,
                 "Kernel bandwidth h of Eq. 17 in scaled query units, or 'auto' (chosen by "
                 "leave-one-out); default 2 times the median query spacing")
      ->type_name("H|auto");
  app.add_option("--scale", scale,
                 "Per-dimension query scale, comma separated: distances are |(s - s_i) / scale| "
                 "(e.g. 10,0.05 for degrees and metres); default 1 for every dimension")
      ->type_name("S0[,S1...]");
  cli::add_choice_option<SampleWeighting>(
      app, "--weighting", a.weighting,
      {{"duration", SampleWeighting::duration}, {"per-sample", SampleWeighting::per_sample}},
      "Sample weights in Eq. 22: duration (each demo weighs its kernel weight whatever its "
      "sample rate) or per-sample (Eq. 22 literally)");
  app.add_option("--servo-dt", a.servo_dt,
                 "Step at which the generalized orientation (Eq. 26) is sampled for the re-fit, s")
      ->capture_default_str()
      ->check(cli::kPositiveNumber);
  app.add_option("--blend", a.blend,
                 "Fraction of tau over which the sampled orientation is blended into the "
                 "generalized start and goal before the re-fit, in (0, 0.5]")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 0.5));
}

constexpr double kPi = 3.141592653589793;

// The start options (issue 15, item 3).
void add_start_options(CLI::App& app, Args& a) {
  app.add_option("--start-position", a.start_position,
                 "Generalize for this start position (units of the database, see "
                 "--position-scale): the offset from the generalized start fades out over the "
                 "movement; also columns start_px,start_py,start_pz of --queries")
      ->type_name("X,Y,Z");
  app.add_option(
         "--start-orientation", a.start_orientation,
         "Generalize for this start orientation (unit quaternion, w,x,y,z or in the order of "
         "--quat-order): the "
         "offset fades out over the movement; also columns start_qw,...,start_qz of "
         "--queries")
      ->type_name("W,X,Y,Z");
  app.add_option("--start-fade", a.start_fade,
                 "Share of tau over which the start offset fades out (minimum-jerk weight), in "
                 "(0, 1]")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 1.0));
  cli::add_choice_option<LooStart>(
      app, "--loo-start", a.loo_start,
      {{"generalized", LooStart::generalized}, {"recorded", LooStart::recorded}},
      "With --leave-one-out: generalize each demo for its own recorded start pose (start "
      "adaptation, as a robot that knows its pose is served) or for the generalized start (the "
      "paper's Eqs. 28-31)");
  app.add_flag("--loo-timed", a.loo_full,
               "With --leave-one-out: add the timed errors (RMS and max on the demo's own time "
               "stamps) of the generalization, the nearest demo, the kernel-weighted mean and "
               "the plain mean of the other demos, and of the demo's own recording re-timed to "
               "the kernel-weighted mean duration (what timing alone costs)");
  app.add_flag("--loo-shape", a.loo_shape,
               "With --leave-one-out: add the shape-only errors of the same five: the left-out "
               "demo aligned to each by dynamic time warping (see --align-scale), each of its "
               "samples compared with the prediction at the time it matches");
}

// The mean on S^3 (issue 15, item 1): no limit on the spread unless asked for.
void add_spread_options(CLI::App& app, Args& a) {
  app.add_option("--max-spread", a.max_spread,
                 "Refuse a query whose neighbours' start or goal orientations lie further than "
                 "this rotation angle (rad) from the reference of their mean on S^3; default pi "
                 "(no limit: the weighted Karcher mean exists for any spread below pi)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, kPi));
}

// A spread of the averaged orientations above this (rad, the limit before issue 15) is noted on
// stderr: the mean exists, but the demos differ by more than a quarter turn.
constexpr double kLargeSpread = kPi / 2.0;

// Every option is checked before the database is read, so a usage error never follows a long
// read; the values that depend on the database (--query, --bandwidth) are read once it is ready.
void check_usage(const Args& a) {
  if (!a.leave_one_out && a.query.empty() && a.queries_file.empty()) {
    throw UsageError("give --query, --queries FILE or --leave-one-out");
  }
  if (!a.difference_vectors.empty() && a.leave_one_out) {
    throw UsageError(
        "--difference-vectors is written for --query or --queries, not with "
        "--leave-one-out");
  }
  for (const auto& [option, file] :
       {std::pair<const char*, const std::string*>{"--difference-vectors", &a.difference_vectors},
        {"--trajectory", &a.trajectory}}) {
    if (*file == "-" && a.output == "-") {
      throw UsageError(
          fmt::format("{} - and the DMP file cannot both go to stdout; use -o", option));
    }
  }
  if (a.leave_one_out && (!a.start_position.empty() || !a.start_orientation.empty())) {
    throw UsageError(
        "--start-position and --start-orientation are for --query or --queries; with "
        "--leave-one-out each demo starts from its own recorded pose (--loo-start recorded, "
        "the default)");
  }
  if (!a.leave_one_out && (a.loo_full || a.loo_shape || a.loo_start_given)) {
    throw UsageError("--loo-start, --loo-timed and --loo-shape need --leave-one-out");
  }
  if (!a.loo_shape && a.align != TimeAlignment::dtw && a.align_scale != DtwOptions{}.length_scale) {
    throw UsageError("--align-scale needs --align dtw or --loo-shape");
  }
  if (!a.difference_vectors.empty() && a.method != GeneralizeMethod::paper) {
    throw UsageError("--difference-vectors needs --method paper (the naive method has none)");
  }
  std::vector<cli::NamedFile> inputs = a.database.named("");
  inputs.push_back({"--queries", a.queries_file});
  inputs.push_back({"--query-table", a.query_table});
  cli::check_outputs(inputs, {{"-o", a.output},
                              {"--trajectory", a.trajectory},
                              {"--difference-vectors", a.difference_vectors}});
}

// The demos of the database, each with its query from --query-table when given and in metres,
// the first checked against --scale, measured for the notes on the first read only. Read again
// on each call: with `replay`, stdin and pipes are copied once to temporary files for that.
class DatabaseReader {
 public:
  DatabaseReader(const Args& a, const FitOptions& fit, cli::InputNotes& notes, bool replay)
      : a_(a), fit_(fit), notes_(notes) {
    if (!a.query_table.empty()) table_ = io::read_query_table(a.query_table);
    if (replay) replay_.emplace(a.database.inputs, a.read.layout);
  }

  // Each demo to `use`, which may move from it.
  void read(const std::function<void(Trajectory&)>& use) {
    const bool first = reads_++ == 0;
    const io::ReadOptions options =
        first ? a_.read.options(notes_.normalized(), notes_.skipped()) : a_.read.options(nullptr);
    std::size_t count = 0;
    const auto sink = [&](std::size_t, std::size_t, Trajectory&& demo) {
      ready(demo, count++ == 0);
      if (first) notes_.inspect(demo);
      use(demo);
    };
    if (replay_) {
      replay_->for_each_trajectory(options, sink);
    } else {
      io::for_each_trajectory(a_.database.inputs, options, sink);
    }
  }

 private:
  void ready(Trajectory& demo, bool first) const {
    if (table_) {
      const io::QueryRow* row = table_->find(demo.name);
      if (row == nullptr) {
        throw DataError(io::display_name(a_.query_table),
                        fmt::format("no row for demo '{}' of {}", detail::printable(demo.name),
                                    a_.database.display()));
      }
      demo.query = row->query;
    }
    cli::scale_positions(demo, a_.position_scale);
    // With --align dtw each demo is fitted at the reference's samples, known once all are read.
    if (a_.align != TimeAlignment::dtw) cli::check_basis_for(fit_, demo, a_.database.display());
    if (first && a_.query_scale.size() && a_.query_scale.size() != demo.query.size()) {
      throw UsageError(fmt::format("--scale has {} values but the queries have {} dimensions",
                                   a_.query_scale.size(), demo.query.size()));
    }
  }

  const Args& a_;
  const FitOptions& fit_;
  cli::InputNotes& notes_;
  std::optional<io::QueryTable> table_;
  std::optional<io::ReplayableInputs> replay_;
  int reads_ = 0;
};

// The prepared database. The raw demos go to `held` when given (to compare with); else each is
// prepared as it is read and dropped, read again for a basis search (each demo's N, then the
// fits) and for the alignment (the reference first: PreparedDatabase's DemoSource constructor),
// so that the memory is the prepared database's and one demo's (and the reference's).
PreparedDatabase prepare(const Args& a, const PrepareOptions& prep, cli::InputNotes& notes,
                         Database* held) {
  const bool again = prep.fit.basis_search.has_value() || prep.align == TimeAlignment::dtw;
  DatabaseReader reader(a, prep.fit, notes, held == nullptr && again);
  if (held != nullptr) {
    reader.read([held](Trajectory& demo) { held->push_back(std::move(demo)); });
    return PreparedDatabase(*held, prep, a.database.display());
  }
  return PreparedDatabase(
      [&reader](const PreparedDatabase::DemoVisitor& visit) {
        reader.read([&visit](Trajectory& demo) { visit(demo); });
      },
      prep, a.database.display());
}

GeneralizeOptions generalize_options(const Args& a) {
  GeneralizeOptions options;
  options.method = a.method;
  options.local_model = a.model;
  options.mean.kind = a.mean;
  options.mean.max_spread = a.max_spread;
  if (a.mean == lwr::SphereMean::median) options.mean.max_iterations = 10000;
  options.servo_dt = a.servo_dt;
  options.blend_fraction = a.blend;
  options.start_fade = a.start_fade;
  if (a.start_p) options.start_position = *a.start_p * a.position_scale;
  options.start_orientation = a.start_q;
  return options;
}

// --start-position and --start-orientation read into a.start_p and a.start_q.
void read_start_options(Args& a) {
  if (!a.start_position.empty()) {
    const Eigen::VectorXd p = cli::parse_numbers(a.start_position, "--start-position");
    if (p.size() != 3) throw UsageError("--start-position: expected 3 numbers X,Y,Z");
    a.start_p = Eigen::Vector3d(p);
  }
  if (!a.start_orientation.empty()) {
    const Quat given =
        cli::parse_quaternion(a.start_orientation, "--start-orientation", a.read.quat_order);
    try {
      a.start_q = start_orientation_of(to_wxyz(given), "--start-orientation");
    } catch (const DataError& e) {
      throw UsageError(e.what());
    }
  }
}

// The options of one query: the start pose of its row in the queries file, if any, over the
// command line's.
GeneralizeOptions query_options(const Args& a, const NamedQuery& q, GeneralizeOptions options) {
  if (q.start_position) options.start_position = *q.start_position * a.position_scale;
  if (q.start_orientation) options.start_orientation = q.start_orientation;
  return options;
}

// The bandwidth of --bandwidth (default, auto or given) into `options`; returns how it was
// chosen, for the line on stderr.
std::string choose(const Args& a, const PreparedDatabase& prepared, const Database& db,
                   GeneralizeOptions& options) {
  if (a.bandwidth.empty()) {
    options.bandwidth = prepared.default_bandwidth();
    return fmt::format("default: {:g} x median query spacing {:g}",
                       PreparedDatabase::kDefaultBandwidthFactor, prepared.median_spacing());
  }
  if (a.bandwidth == "auto") {
    options.bandwidth = choose_bandwidth(prepared, db, options, kBandwidthFactors,
                                         a.leave_one_out ? a.loo_start : LooStart::generalized);
    return fmt::format("auto: leave-one-out, {:g} x median query spacing {:g}",
                       options.bandwidth / prepared.median_spacing(), prepared.median_spacing());
  }
  const Eigen::VectorXd h = cli::parse_numbers(a.bandwidth, "--bandwidth");
  if (h.size() != 1 || !(h(0) > 0.0)) {
    throw UsageError(fmt::format("--bandwidth {}: expected one number > 0 or 'auto'", a.bandwidth));
  }
  options.bandwidth = h(0);
  return "given";
}

// The --loo-timed or --loo-shape columns of one row: RMS and max of each error.
std::string error_columns(std::initializer_list<const TimedError*> errors) {
  std::string out;
  for (const TimedError* e : errors) {
    out += fmt::format(",{},{},{},{}", e->rms_orientation_rad, e->rms_position_m,
                       e->max_orientation_rad, e->max_position_m);
  }
  return out;
}

// Their header: the four errors' columns, named after `kind` (timed or shape).
std::string error_header(const char* kind) {
  std::string out;
  for (const char* who : {"", "nearest_", "kernel_mean_", "mean_", "own_path_"}) {
    out += fmt::format(
        ",{0}{1}_rms_orientation_rad,{0}{1}_rms_position_m,{0}{1}_max_orientation_rad,"
        "{0}{1}_max_position_m",
        who, kind);
  }
  return out;
}

// The DTW options of --loo-shape, if given.
std::optional<DtwOptions> shape_options(const Args& a) {
  if (!a.loo_shape) return std::nullopt;
  DtwOptions dtw;
  dtw.length_scale = a.align_scale;
  return dtw;
}

// The --leave-one-out report (CSV): one row per demo generalized from the others.
std::string leave_one_out_table(const Args& a, const PreparedDatabase& prepared, const Database& db,
                                const GeneralizeOptions& options) {
  std::string csv = "demo";
  for (Eigen::Index d = 0; d < prepared.dim(); ++d) csv += fmt::format(",s{}", d);
  csv +=
      ",ok,max_orientation_rad,max_position_m,nearest,nearest_max_orientation_rad,"
      "nearest_max_position_m";
  if (a.loo_full) csv += error_header("timed");
  if (a.loo_shape) csv += error_header("shape");
  csv += ",error\n";
  for (const LeaveOneOutResult& r :
       leave_one_out(prepared, db, options, a.loo_start, a.integrator, shape_options(a))) {
    csv += io::csv_field(r.name);
    for (Eigen::Index d = 0; d < r.query.size(); ++d) csv += fmt::format(",{}", r.query(d));
    csv += fmt::format(",{},{},{},{},{},{}", r.ok ? 1 : 0, r.max_orientation_rad, r.max_position_m,
                       io::csv_field(r.nearest), r.nearest_max_orientation_rad,
                       r.nearest_max_position_m);
    if (a.loo_full) {
      csv += error_columns(
          {&r.timed, &r.nearest_timed, &r.kernel_mean_timed, &r.mean_timed, &r.own_path_timed});
    }
    if (a.loo_shape) {
      csv += error_columns(
          {&r.shape, &r.nearest_shape, &r.kernel_mean_shape, &r.mean_shape, &r.own_path_shape});
    }
    csv += fmt::format(",{}\n", r.ok ? "" : io::csv_field(r.error));
  }
  return csv;
}

// The rows of --difference-vectors for one query: kind "demo" for r_ij of Eq. 19 of each demo in
// the kernel (name = the demo, t its own time stamps, phase Eq. 20), kind "model" for r(x) of
// Eq. 21 at the servo samples of the generalized movement (name = the query); both half-angle
// logs (Eq. 8) relative to the nearest demo's DMP q_k.
void append_differences(std::string& csv, const std::string& query,
                        const PreparedDatabase& prepared, const GeneralizeDiagnostics& diagnostics,
                        const CartesianDmp& generalized) {
  using io::csv_field;
  const std::string head =
      csv_field(query) + "," + csv_field(prepared.demo_name(diagnostics.nearest));
  const auto row = [&](const char* kind, const std::string& name, double t, double x,
                       const auto& r) {
    csv += fmt::format("{},{},{},{},{},{},{},{}\n", head, kind, csv_field(name), t, x, r(0), r(1),
                       r(2));
  };
  for (std::size_t i = 0; i < diagnostics.differences.size(); ++i) {
    const GeneralizeDiagnostics::DemoDifferences& d = diagnostics.differences[i];
    const std::string& name = prepared.demo_name(diagnostics.neighbours[i].index);
    for (Eigen::Index j = 0; j < d.ts.size(); ++j) row("demo", name, d.ts(j), d.xs(j), d.rs.row(j));
  }
  const double alpha_x = generalized.constants.alpha_x;
  for (Eigen::Index j = 0; j < diagnostics.ts.size(); ++j) {
    const double t = diagnostics.ts(j);
    row("model", query, t, phase(t, generalized.tau, alpha_x), diagnostics.rs.row(j));
  }
}

const char* local_model_name(lwr::LocalModel model) {
  switch (model) {
    case lwr::LocalModel::constant:
      return "constant";
    case lwr::LocalModel::linear:
      return "linear";
    case lwr::LocalModel::gpr:
      return "gpr";
  }
  return "?";
}

io::DmpProvenance provenance_of(const Args& a, const cli::Invocation& inv,
                                const GeneralizeOptions& options, int n_basis) {
  io::DmpProvenance p;
  p.tool = kTool.name;
  p.version = kVersion;
  p.command_line = inv.command_line;
  p.settings["database"] = a.database.display();
  p.settings["bandwidth"] = options.bandwidth;
  p.settings["method"] = std::string(a.method == GeneralizeMethod::paper ? "paper" : "naive");
  p.settings["local_model"] = std::string(local_model_name(a.model));
  p.settings["mean"] = std::string(a.mean == lwr::SphereMean::karcher ? "karcher" : "median");
  if (a.max_spread < lwr::MeanOptions{}.max_spread) p.settings["max_spread_rad"] = a.max_spread;
  if (a.align == TimeAlignment::dtw) {
    p.settings["align"] = std::string("dtw");
    p.settings["align_scale_m"] = a.align_scale;
  }
  p.settings["weighting"] =
      std::string(a.weighting == SampleWeighting::duration ? "duration" : "per-sample");
  p.settings["basis"] = std::int64_t{n_basis};
  if (a.fit.basis == "auto") p.settings["basis_choice"] = std::string("auto");
  p.settings["servo_dt_s"] = a.servo_dt;
  p.settings["blend_fraction"] = a.blend;
  if (!a.start_position.empty()) p.settings["start_position"] = a.start_position;
  if (!a.start_orientation.empty()) p.settings["start_orientation"] = a.start_orientation;
  if (!a.start_position.empty() || !a.start_orientation.empty()) {
    p.settings["start_fade"] = a.start_fade;
  }
  p.settings["position_scale"] = a.position_scale;
  return p;
}

/// What the queries give: their DMPs, and the rollouts and difference vectors when asked for.
struct Answers {
  io::DmpFile file;
  Database rollouts;
  std::string differences;  // --difference-vectors: the CSV text
  std::string notes;        // lines for stderr, printed once the work succeeded
  /// Per query with a predictive variance (gpr): its name and goal std (m, rad).
  std::vector<std::tuple<std::string, double, double>> goal_stds;
};

// The line of the goal's predictive standard deviation of one query (gpr).
std::string goal_std_note(const std::string& name, double position_m, double orientation_rad) {
  return fmt::format("{}: query '{}': goal predictive std {:.3g} m, {:.3g} rad\n", kTool.name, name,
                     position_m, orientation_rad);
}

// The note of a query outside the range of the demos' queries (issue 13, item 8): each
// dimension it leaves, by how much, and the range; empty inside. The generalization then
// extrapolates, which the kernel of Eq. 17 does not foresee.
std::string range_note(const std::string& name, const Eigen::VectorXd& query,
                       const Eigen::MatrixXd& queries) {
  std::string out;
  for (Eigen::Index d = 0; d < query.size() && d < queries.rows(); ++d) {
    const double lo = queries.row(d).minCoeff(), hi = queries.row(d).maxCoeff();
    if (query(d) >= lo && query(d) <= hi) continue;
    const double by = query(d) < lo ? lo - query(d) : query(d) - hi;
    out += fmt::format(
        "{}: note: query '{}': s{} = {:g} is {:g} {} the demos' range [{:g}, {:g}]: "
        "the generalization extrapolates\n",
        kTool.name, name, d, query(d), by, query(d) < lo ? "below" : "above", lo, hi);
  }
  return out;
}

// The note of a large spread of the orientations averaged for query `name`.
std::string spread_note(const std::string& name, const GeneralizeDiagnostics& diagnostics) {
  if (!(diagnostics.orientation_spread > kLargeSpread)) return "";
  return fmt::format(
      "{}: note: query '{}': the start or goal orientations averaged lie up to {:.3g} rad apart "
      "(more than pi/2); their mean on S^3 is used (--max-spread sets a limit)\n",
      kTool.name, name, diagnostics.orientation_spread);
}

Answers answer(const Args& a, const std::vector<NamedQuery>& queries,
               const PreparedDatabase& prepared, const GeneralizeOptions& options,
               const cli::Streams& streams, cli::Progress& progress) {
  Answers out;
  const bool differences = !a.difference_vectors.empty();
  if (differences) {
    for (const std::string& line : cli::provenance_lines(streams.invocation)) {
      out.differences += "# " + line + "\n";
    }
    out.differences += "query,nearest,kind,name,t,phase,qlog_x,qlog_y,qlog_z\n";
  }
  for (const NamedQuery& q : queries) {
    GeneralizeDiagnostics diagnostics;
    try {
      out.file.dmps.push_back(
          generalize(prepared, q.query, query_options(a, q, options), q.name, -1, &diagnostics));
    } catch (const DataError& e) {
      if (q.place.empty()) throw;
      throw DataError(q.place, fmt::format("query '{}': {}", q.name, e.what()));
    }
    out.notes += range_note(q.name, q.query, prepared.queries());
    out.notes += spread_note(q.name, diagnostics);
    if (diagnostics.goal_std_position_m) {
      out.goal_stds.emplace_back(q.name, *diagnostics.goal_std_position_m,
                                 *diagnostics.goal_std_orientation_rad);
      out.notes += goal_std_note(q.name, *diagnostics.goal_std_position_m,
                                 *diagnostics.goal_std_orientation_rad);
    }
    if (differences) {
      append_differences(out.differences, q.name, prepared, diagnostics, out.file.dmps.back());
    }
    progress.update(out.file.dmps.size());
    if (!a.trajectory.empty()) {
      RunOptions run;
      run.dt = a.dt;
      run.integrator = a.integrator;
      out.rollouts.push_back(rollout(out.file.dmps.back(), run));
    }
  }
  return out;
}

}  // namespace

Args parse(CLI::App& app, int argc, const char* const* argv) {
  Args a;
  std::string scale;
  add_query_options(app, a);
  add_output_options(app, a);
  add_method_options(app, a, scale);
  add_spread_options(app, a);
  add_start_options(app, a);
  cli::add_align_options(app, a.align, a.align_scale,
                         "the demos' phases to a reference demo before the regression, and "
                         "generalize their time warp over the query like the shapes (the "
                         "scale is also that of --loo-shape)");
  cli::add_fit_options(app, a.fit);
  cli::add_input_scale_option(app, a.position_scale);
  cli::add_read_options(app, a.read,
                        "--start-orientation and the --trajectory output (w,x,y,z when not "
                        "given)");
  app.add_flag("--leave-one-out", a.leave_one_out,
               "Instead of generalizing queries, report for every demo the error of "
               "generalizing it from the others (CSV)");
  app.add_flag("-q,--quiet", a.quiet,
               "Do not print the bandwidth used, nor the notes on stderr (normalized "
               "quaternions, positions beyond 10 m, recorded derivatives that disagree with the "
               "samples, a large spread)");
  cli::parse_command_line(app, argc, argv);
  a.loo_start_given = app.count("--loo-start") > 0;
  a.database.resolve();
  check_usage(a);
  if (!scale.empty()) a.query_scale = cli::parse_numbers(scale, "--scale");
  read_start_options(a);
  return a;
}

int run(const Args& a, cli::Streams& streams) {
  PrepareOptions prep;
  prep.fit = a.fit.resolve();
  prep.weighting = a.weighting;
  prep.query_scale = a.query_scale;
  prep.align = a.align;
  prep.dtw.length_scale = a.align_scale;
  cli::InputNotes notes;
  // The prepared database holds what queries need; the demos themselves are needed only to
  // compare with them (leave-one-out, the automatic bandwidth). Otherwise they are never held
  // together, aligned or not (bench/memory.sh).
  const bool compares = a.leave_one_out || a.bandwidth == "auto";
  Database db;
  const PreparedDatabase prepared = prepare(a, prep, notes, compares ? &db : nullptr);

  GeneralizeOptions options = generalize_options(a);
  const std::string how = choose(a, prepared, db, options);
  // Printed once the work succeeded, so that a failure is a single line on stderr.
  const auto print_notes = [&] {
    if (!a.quiet) {
      notes.print(streams.err, kTool.name, a.database.display(), "--position-scale 0.001");
      streams.err << fmt::format("{}: bandwidth {:g} ({})\n", kTool.name, options.bandwidth, how);
    }
  };
  if (a.leave_one_out) {
    const std::string csv = leave_one_out_table(a, prepared, db, options);
    print_notes();
    io::write_file_atomically(a.output, csv);
    return cli::kExitOk;
  }

  const std::vector<NamedQuery> queries =
      a.query.empty()
          ? read_queries(a.queries_file)
          : std::vector<NamedQuery>{NamedQuery{"query", cli::parse_numbers(a.query, "--query"), "",
                                               std::nullopt, std::nullopt}};
  // The progress line stays until the outputs are written (or an error unwinds), as it always
  // did: what the terminal shows is unchanged.
  cli::Progress progress = streams.progress("query", queries.size(), !a.quiet);
  Answers answers = answer(a, queries, prepared, options, streams, progress);
  if (streams.invocation.provenance) {
    answers.file.provenance =
        provenance_of(a, streams.invocation, options, prepared.options().fit.n_basis);
    for (const auto& [name, position, orientation] : answers.goal_stds) {
      answers.file.provenance->settings["goal_std_position_m." + name] = position;
      answers.file.provenance->settings["goal_std_orientation_rad." + name] = orientation;
    }
  }
  print_notes();
  if (!a.quiet) streams.err << answers.notes;
  if (!a.difference_vectors.empty()) {
    io::write_file_atomically(a.difference_vectors, answers.differences);
  }
  if (!a.trajectory.empty()) {
    io::WriteOptions w;
    w.format = io::resolve_format(a.format, a.trajectory);
    w.provenance = cli::provenance_lines(streams.invocation);
    w.quat_order = a.read.quat_order;
    io::write_trajectories(a.trajectory, answers.rollouts, w);
  }
  io::write_dmp_json(a.output, answers.file);
  return cli::kExitOk;
}

const cli::Tool<Args> kTool{
    "lwr-generalize",
    "Generalize Cartesian DMPs to unseen queries by locally weighted regression over a "
    "database of demonstrations (Kramberger et al. 2016, Sec. IV), writing DMP parameters "
    "(JSON) that cdmp-run runs.",
    parse, run};

}  // namespace cdmp::tools::lwr_generalize
