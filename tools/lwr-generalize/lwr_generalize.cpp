// lwr-generalize: DMP parameters for unseen queries from a database of demonstrations, by the
// generalization of Kramberger et al. 2016, Sec. IV (man/lwr-generalize.1).
#include <fmt/format.h>

#include <cerrno>
#include <cstdlib>
#include <map>
#include <set>
#include <utility>

#include "cdmp/io/printable.hpp"
#include "common/cli.hpp"
#include "cdmp/error.hpp"
#include "cdmp/evaluate.hpp"
#include "cdmp/generalize.hpp"
#include "cdmp/io/dmp_json.hpp"
#include "cdmp/io/trajectory_io.hpp"
#include "cdmp/rollout.hpp"
#include "common/tools.hpp"
#include "cdmp/version.hpp"

namespace cdmp::tools {

namespace {

constexpr const char* kTool = "lwr-generalize";

struct Args {
  std::string database = "-";
  std::string query;
  std::string queries_file;
  std::string query_table;
  std::string output = "-";
  std::string trajectory;
  std::string difference_vectors;
  io::TrajectoryFormat format = io::TrajectoryFormat::automatic;
  double dt = 0.001;
  GeneralizeMethod method = GeneralizeMethod::paper;
  lwr::LocalModel model = lwr::LocalModel::constant;
  lwr::SphereMean mean = lwr::SphereMean::karcher;
  std::string bandwidth;
  std::string scale;
  SampleWeighting weighting = SampleWeighting::duration;
  double servo_dt = 0.001;
  double blend = GeneralizeOptions{}.blend_fraction;
  FitOptions fit;
  CLI::Option* beta_z_option = nullptr;
  double smooth_sigma = SmoothingOptions{}.bandwidth_s;
  bool no_smooth = false;
  double position_scale = 1.0;
  io::QuatOrder quat_order = io::QuatOrder::unstated;
  bool leave_one_out = false;
  bool quiet = false;
};

// "35,10" -> (35, 10). `what` names the value in messages.
Eigen::VectorXd parse_numbers(const std::string& text, const std::string& what, bool usage = true) {
  std::vector<double> values;
  std::size_t begin = 0;
  while (true) {
    const std::size_t end = text.find(',', begin);
    const std::string field = text.substr(begin, end == std::string::npos ? end : end - begin);
    char* stop = nullptr;
    errno = 0;
    const double v = std::strtod(field.c_str(), &stop);
    if (field.empty() || stop != field.c_str() + field.size() || errno == ERANGE ||
        !std::isfinite(v)) {
      const std::string msg =
          fmt::format("{}: '{}' is not a finite number (expected e.g. 0.35 or 35,10)", what, field);
      if (usage) throw UsageError(msg);
      throw DataError("", msg);
    }
    values.push_back(v);
    if (end == std::string::npos) break;
    begin = end + 1;
  }
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

struct NamedQuery {
  std::string name;
  Eigen::VectorXd query;
  std::string place;  // file:line of a query from --queries, for errors that concern it
};

// The --queries file: a header naming the query dimensions (any names, in order) and
// optionally a `name` column; '#' lines are comments.
std::vector<NamedQuery> read_queries(const std::string& path) {
  const std::string file = io::display_name(path);
  const std::string text = io::read_all(path);
  std::vector<NamedQuery> out;
  std::vector<std::string> header;
  int name_column = -1;
  std::size_t line_no = 0, pos = 0;
  std::set<std::string> names;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields;
    std::size_t b = 0;
    while (true) {
      const std::size_t e = line.find(',', b);
      fields.push_back(line.substr(b, e == std::string::npos ? e : e - b));
      if (e == std::string::npos) break;
      b = e + 1;
    }
    const std::string place = fmt::format("{}:{}", file, line_no);
    if (header.empty()) {
      header = fields;
      std::set<std::string> seen;
      for (std::size_t f = 0; f < header.size(); ++f) {
        if (header[f] == "name") name_column = static_cast<int>(f);
        if (!seen.insert(header[f]).second) {
          throw DataError(place,
                          fmt::format("column '{}' appears twice", detail::printable(header[f])));
        }
      }
      if (header.size() - (name_column >= 0 ? 1 : 0) == 0) {
        throw DataError(place,
                        "the header names no query column (expected e.g. 's0' or "
                        "'name,s0,s1')");
      }
      continue;
    }
    if (fields.size() != header.size()) {
      throw DataError(
          place, fmt::format("{} fields, but the header has {}", fields.size(), header.size()));
    }
    NamedQuery q;
    std::string numbers;
    for (std::size_t f = 0; f < fields.size(); ++f) {
      if (static_cast<int>(f) == name_column) {
        q.name = fields[f];
      } else {
        numbers += (numbers.empty() ? "" : ",") + fields[f];
      }
    }
    try {
      q.query = parse_numbers(numbers, "query", false);
    } catch (const DataError& e) {
      throw DataError(place, e.what());
    }
    if (q.name.empty()) q.name = fmt::format("query_{:02d}", out.size());
    q.name = detail::printable(q.name);
    q.place = place;
    if (!names.insert(q.name).second) {
      throw DataError(place, fmt::format("query name '{}' appears twice", q.name));
    }
    out.push_back(std::move(q));
  }
  if (out.empty()) throw DataError(file, "no queries (a header row and at least one query row)");
  return out;
}

void configure(CLI::App& app, Args& a) {
  app.add_option("database", a.database,
                 "Demonstrations with a query each: HDF5 with a query attribute per demo, or CSV "
                 "with a demo column and query columns s0,s1,... (or --query-table); - is stdin")
      ->required();
  auto* one = app.add_option("--query", a.query,
                             "One query: its values separated by commas, e.g. 0.35 or 35,10")
                  ->type_name("S0[,S1...]");
  auto* many = app.add_option("--queries", a.queries_file,
                              "CSV of queries: a header naming the query dimensions and "
                              "optionally a 'name' column; one DMP per row")
                   ->type_name("FILE");
  one->excludes(many);
  app.add_option("--query-table", a.query_table,
                 "CSV with a 'demo' column and one column per query dimension, giving each "
                 "demo of a CSV database its query")
      ->type_name("FILE");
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
      ->check(CLI::PositiveNumber);
  cli::add_choice_option<GeneralizeMethod>(
      app, "--method", a.method,
      {{"paper", GeneralizeMethod::paper}, {"naive", GeneralizeMethod::naive}},
      "Orientation shape: paper (difference vectors to the nearest demo, Eqs. 18-26) or "
      "naive (weighted quaternion components, normalized)");
  cli::add_choice_option<lwr::LocalModel>(
      app, "--local-model", a.model,
      {{"constant", lwr::LocalModel::constant}, {"linear", lwr::LocalModel::linear}},
      "Local model of every regression in the query: constant (the paper, Eqs. 28-29) or "
      "linear (needs dim+1 demos in the kernel; no bias at the edges)");
  cli::add_choice_option<lwr::SphereMean>(
      app, "--mean", a.mean,
      {{"karcher", lwr::SphereMean::karcher}, {"median", lwr::SphereMean::median}},
      "Mean on S^3 of start and goal orientations: karcher (squared Eq. 9 distance) or "
      "median (the literal Eq. 30)");
  app.add_option("--bandwidth", a.bandwidth,
                 "Kernel bandwidth h of Eq. 17 in scaled query units, or 'auto' (chosen by "
                 "leave-one-out); default 2 times the median query spacing")
      ->type_name("H|auto");
  app.add_option("--scale", a.scale,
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
      ->check(CLI::PositiveNumber);
  app.add_option("--blend", a.blend,
                 "Fraction of tau over which the sampled orientation is blended into the "
                 "generalized start and goal before the re-fit, in (0, 0.5]")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 0.5));
  app.add_option("-N,--basis", a.fit.n_basis, "Gaussian basis functions per DMP (Eq. 5), >= 2")
      ->capture_default_str()
      ->check(CLI::Range(2, 100000));
  app.add_option("--alpha-z", a.fit.constants.alpha_z, "Damping alpha_z")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  a.beta_z_option =
      app.add_option("--beta-z", a.fit.constants.beta_z, "Stiffness beta_z (default alpha_z/4)")
          ->check(CLI::PositiveNumber);
  app.add_option("--alpha-x", a.fit.constants.alpha_x, "Phase decay alpha_x (Eq. 3)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--ridge", a.fit.ridge, "Ridge regularization of every weight fit, relative")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--smooth", a.smooth_sigma,
                 "Smoothing bandwidth (s) of demos whose derivatives are estimated; 0 = none")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--no-smooth", a.no_smooth, "No smoothing (same as --smooth 0)");
  app.add_option("--position-scale", a.position_scale,
                 "Multiply input positions by this, e.g. 0.01 for centimetres")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cli::add_quat_order_option(app, a.quat_order);
  app.add_flag("--leave-one-out", a.leave_one_out,
               "Instead of generalizing queries, report for every demo the error of "
               "generalizing it from the others (CSV)");
  app.add_flag("-q,--quiet", a.quiet, "Do not print the bandwidth used on stderr");
}

std::string csv_quote(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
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

int run(const Args& a, const cli::Invocation& inv) {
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
  if (!a.difference_vectors.empty() && a.method != GeneralizeMethod::paper) {
    throw UsageError("--difference-vectors needs --method paper (the naive method has none)");
  }
  PrepareOptions prep;
  prep.fit = a.fit;
  if (!*a.beta_z_option) prep.fit.constants.beta_z = prep.fit.constants.alpha_z / 4.0;
  prep.fit.smoothing.enabled = !a.no_smooth && a.smooth_sigma > 0.0;
  if (prep.fit.smoothing.enabled) prep.fit.smoothing.bandwidth_s = a.smooth_sigma;
  prep.weighting = a.weighting;
  if (!a.scale.empty()) prep.query_scale = parse_numbers(a.scale, "--scale");

  io::ReadOptions read;
  read.quat_order = a.quat_order;
  Database db = io::read_trajectories(a.database, read);
  const std::string where = io::display_name(a.database);
  if (!a.query_table.empty()) {
    const io::QueryTable table = io::read_query_table(a.query_table);
    for (Trajectory& demo : db) {
      const auto it = table.rows.find(demo.name);
      if (it == table.rows.end()) {
        throw DataError(io::display_name(a.query_table),
                        fmt::format("no row for demo '{}' of {}", demo.name, where));
      }
      demo.query = it->second;
    }
  }
  for (Trajectory& demo : db) {
    demo.ps *= a.position_scale;
    if (demo.vs) *demo.vs *= a.position_scale;
    if (demo.as) *demo.as *= a.position_scale;
  }
  if (prep.query_scale.size() && !db.empty() &&
      prep.query_scale.size() != db.front().query.size()) {
    throw UsageError(fmt::format("--scale has {} values but the queries have {} dimensions",
                                 prep.query_scale.size(), db.front().query.size()));
  }
  const PreparedDatabase prepared(db, prep, where);
  // The prepared database holds what queries need; the demos themselves are needed again only
  // to compare with them (leave-one-out, the automatic bandwidth). Freed now, the raw and the
  // prepared database are never both alive while queries are answered.
  const bool compares = a.leave_one_out || a.bandwidth == "auto";
  if (!compares) Database().swap(db);

  GeneralizeOptions options;
  options.method = a.method;
  options.local_model = a.model;
  options.mean.kind = a.mean;
  if (a.mean == lwr::SphereMean::median) options.mean.max_iterations = 10000;
  options.servo_dt = a.servo_dt;
  options.blend_fraction = a.blend;
  std::string how;
  if (a.bandwidth.empty()) {
    options.bandwidth = prepared.default_bandwidth();
    how = fmt::format("default: {:g} x median query spacing {:g}",
                      PreparedDatabase::kDefaultBandwidthFactor, prepared.median_spacing());
  } else if (a.bandwidth == "auto") {
    options.bandwidth = choose_bandwidth(prepared, db, options);
    how = fmt::format("auto: leave-one-out, {:g} x median query spacing {:g}",
                      options.bandwidth / prepared.median_spacing(), prepared.median_spacing());
  } else {
    const Eigen::VectorXd h = parse_numbers(a.bandwidth, "--bandwidth");
    if (h.size() != 1 || !(h(0) > 0.0)) {
      throw UsageError(
          fmt::format("--bandwidth {}: expected one number > 0 or 'auto'", a.bandwidth));
    }
    options.bandwidth = h(0);
    how = "given";
  }
  // Printed once the work succeeded, so that a failure is a single line on stderr.
  const auto print_bandwidth = [&] {
    if (!a.quiet) fmt::print(stderr, "{}: bandwidth {:g} ({})\n", kTool, options.bandwidth, how);
  };

  if (a.leave_one_out) {
    std::string csv = "demo";
    for (Eigen::Index d = 0; d < prepared.dim(); ++d) csv += fmt::format(",s{}", d);
    csv +=
        ",ok,max_orientation_rad,max_position_m,nearest,nearest_max_orientation_rad,"
        "nearest_max_position_m,error\n";
    for (const LeaveOneOutResult& r : leave_one_out(prepared, db, options)) {
      csv += r.name;
      for (Eigen::Index d = 0; d < r.query.size(); ++d) csv += fmt::format(",{}", r.query(d));
      csv += fmt::format(",{},{},{},{},{},{},{}\n", r.ok ? 1 : 0, r.max_orientation_rad,
                         r.max_position_m, r.nearest, r.nearest_max_orientation_rad,
                         r.nearest_max_position_m, r.ok ? "" : csv_quote(r.error));
    }
    print_bandwidth();
    io::write_file_atomically(a.output, csv);
    return cli::kExitOk;
  }

  std::vector<NamedQuery> queries;
  if (!a.query.empty()) {
    queries.push_back(NamedQuery{"query", parse_numbers(a.query, "--query"), ""});
  } else {
    queries = read_queries(a.queries_file);
  }
  io::DmpFile file;
  Database rollouts;
  std::string differences;  // --difference-vectors: the CSV text
  if (!a.difference_vectors.empty()) {
    if (inv.provenance) {
      for (const std::string& line : cli::provenance_lines(inv)) differences += "# " + line + "\n";
    }
    differences += "query,nearest,kind,name,t,phase,qlog_x,qlog_y,qlog_z\n";
  }
  cli::Progress progress = cli::Progress::on_stderr(kTool, "query", queries.size(), !a.quiet);
  for (const NamedQuery& q : queries) {
    GeneralizeDiagnostics diagnostics;
    try {
      file.dmps.push_back(generalize(prepared, q.query, options, q.name, -1,
                                     a.difference_vectors.empty() ? nullptr : &diagnostics));
    } catch (const DataError& e) {
      if (q.place.empty()) throw;
      throw DataError(q.place, fmt::format("query '{}': {}", q.name, e.what()));
    }
    if (!a.difference_vectors.empty()) {
      append_differences(differences, q.name, prepared, diagnostics, file.dmps.back());
    }
    progress.update(file.dmps.size());
    if (!a.trajectory.empty()) {
      RunOptions run;
      run.dt = a.dt;
      rollouts.push_back(rollout(file.dmps.back(), run));
    }
  }
  if (inv.provenance) {
    io::DmpProvenance p;
    p.tool = kTool;
    p.version = kVersion;
    p.command_line = inv.command_line;
    p.settings["database"] = where;
    p.settings["bandwidth"] = options.bandwidth;
    p.settings["method"] = std::string(a.method == GeneralizeMethod::paper ? "paper" : "naive");
    p.settings["local_model"] =
        std::string(a.model == lwr::LocalModel::constant ? "constant" : "linear");
    p.settings["mean"] = std::string(a.mean == lwr::SphereMean::karcher ? "karcher" : "median");
    p.settings["weighting"] =
        std::string(a.weighting == SampleWeighting::duration ? "duration" : "per-sample");
    p.settings["basis"] = std::int64_t{prep.fit.n_basis};
    p.settings["servo_dt_s"] = a.servo_dt;
    p.settings["blend_fraction"] = a.blend;
    p.settings["position_scale"] = a.position_scale;
    file.provenance = p;
  }
  print_bandwidth();
  if (!a.difference_vectors.empty()) io::write_file_atomically(a.difference_vectors, differences);
  if (!a.trajectory.empty()) {
    io::WriteOptions w;
    w.format = io::resolve_format(a.format, a.trajectory);
    w.provenance = cli::provenance_lines(inv);
    io::write_trajectories(a.trajectory, rollouts, w);
  }
  io::write_dmp_json(a.output, file);
  return cli::kExitOk;
}

}  // namespace

int lwr_generalize_main(int argc, char** argv) {
  Args args;
  return cli::run_main(
      kTool,
      "Generalize Cartesian DMPs to unseen queries by locally weighted regression over a "
      "database of demonstrations (Kramberger et al. 2016, Sec. IV), writing DMP parameters "
      "(JSON) that cdmp-run runs.",
      argc, argv, [&](CLI::App& app, cli::Invocation&) { configure(app, args); },
      [&](const cli::Invocation& inv) { return run(args, inv); });
}

}  // namespace cdmp::tools
