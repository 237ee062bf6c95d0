// quat-diff: compare two trajectories sample by sample, orientation by the distance of Eq. 9 and
// position by the Euclidean distance (man/quat-diff.1). Exit status like diff(1): 0 within the
// tolerances (or none given), 1 beyond them, 2 trouble.
#include "quat-diff/quat_diff.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <tuple>

#include "cdmp/detail/printable.hpp"
#include "cdmp/error.hpp"
#include "cdmp/io/trajectory_io.hpp"
#include "common/fit_options.hpp"
#include "common/input_notes.hpp"
#include "common/output_safety.hpp"

namespace cdmp::tools::quat_diff {

namespace {

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

void add_options(CLI::App& app, Args& d) {
  app.add_option("A", d.a,
                 "first trajectory file (CSV or HDF5; - is stdin); its time stamps are used")
      ->required()
      ->type_name("FILE");
  app.add_option("B", d.b, "second trajectory file, evaluated on A's time stamps; - is stdin")
      ->required()
      ->type_name("FILE");
  app.add_option("--also-a", d.also_a,
                 "another file of A's side (repeatable): A and these are read as one database, "
                 "their demos compared with B's by name")
      ->type_name("FILE")
      ->allow_extra_args(false);
  app.add_option("--also-b", d.also_b, "another file of B's side (repeatable)")
      ->type_name("FILE")
      ->allow_extra_args(false);
  app.add_flag("--json", d.json, "print the summary as one JSON object instead of text");
  app.add_flag("-q,--quiet", d.quiet,
               "do not print notes on stderr (normalized quaternions, positions beyond 10 m, "
               "recorded derivatives that disagree with the samples)");
  app.add_option("--per-sample", d.per_sample,
                 "write the distances per sample as CSV t,d_rad,d_m (demo,t,d_rad,d_m for several "
                 "demos) to FILE; '-' writes them to stdout instead of the summary")
      ->type_name("FILE");
  app.add_option("--tolerance-rad", d.tolerance_rad,
                 "exit 1 when the largest orientation distance exceeds X rad")
      ->type_name("X")
      ->check(cli::kNonNegativeNumber);
  app.add_option("--tolerance-m", d.tolerance_m,
                 "exit 1 when the largest position distance exceeds Y m")
      ->type_name("Y")
      ->check(cli::kNonNegativeNumber);
  app.add_flag("--overlap", d.overlap,
               "compare only at A's time stamps that B covers, instead of refusing a B that does "
               "not cover A's time span");
  cli::add_number_option(app, "--time-tolerance", d.time_tolerance,
                         "seconds by which B may fall short of A's time span and still cover it",
                         "SECONDS", cli::kNonNegativeNumber);
  app.add_flag("--absolute-time", d.absolute_time,
               "compare at the time stamps as they are, instead of on time measured from each "
               "demo's first sample");
  app.add_option("--demo", d.demo,
                 "compare only the demo of this name (a file holding one demo uses it whatever "
                 "its name)")
      ->type_name("NAME");
  cli::add_align_options(app, d.align, d.align_scale,
                         "B to A (shape only: each sample of A is compared with B at the time "
                         "of B it matches, so that timing alone costs nothing)");
  cli::add_read_options(app, d.read);
  cli::add_input_scale_option(app, d.position_scale);
  app.add_option("--position-scale-b", d.position_scale_b,
                 "Multiply B's positions by this instead of by --position-scale (e.g. A a "
                 "recording in centimetres, B a DMP's run in metres: --position-scale 0.01 "
                 "--position-scale-b 1)")
      ->type_name("S")
      ->check(CLI::PositiveNumber);
}

// The demos of `db` with their positions multiplied by `scale` (--position-scale).
void scale_database(Database& db, double scale) {
  if (scale == 1.0) return;
  for (Trajectory& demo : db) cli::scale_positions(demo, scale);
}

// The demos to compare from `db`: all, or the one named `demo` (a single demo always).
Database select(Database db, const std::string& demo, const std::string& where) {
  if (demo.empty() || db.size() == 1) return db;
  for (Trajectory& traj : db) {
    if (traj.name == demo) return {std::move(traj)};
  }
  std::vector<std::string> names;
  for (const Trajectory& traj : db) names.push_back(detail::printable(traj.name));
  throw DataError(where, fmt::format("no demo '{}'; the file holds {}", detail::printable(demo),
                                     fmt::join(names, ", ")));
}

// Time measured from each demo's first sample: a recording that starts at t0 != 0 compares with
// its reproduction by cdmp-run, which starts at 0 (man/quat-diff.1).
void from_first_sample(Database& db) {
  for (Trajectory& traj : db) {
    const double t0 = traj.ts(0);
    traj.ts.array() -= t0;
  }
}

std::string per_sample_csv(const std::vector<Comparison>& cs,
                           const std::vector<std::string>& provenance) {
  std::string text;
  for (const std::string& line : provenance) text += "# " + line + "\n";
  const bool demo_column = cs.size() > 1;
  text += demo_column ? "demo,t,d_rad,d_m\n" : "t,d_rad,d_m\n";
  for (const Comparison& c : cs) {
    const std::string prefix = demo_column ? io::csv_field(c.name) + "," : std::string();
    for (Eigen::Index j = 0; j < c.ts.size(); ++j) {
      text += prefix + fmt::format("{},{},{}\n", c.ts(j), c.d_rads(j), c.d_ms(j));
    }
  }
  return text;
}

nlohmann::ordered_json stats_json(const DistanceStats& s, double scale = 1.0) {
  return {{"max", s.max * scale},
          {"rms", s.rms * scale},
          {"mean", s.mean * scale},
          {"final", s.final * scale},
          {"t_at_max", s.t_at_max}};
}

nlohmann::ordered_json tolerance_json(const std::optional<double>& tol) {
  return tol ? nlohmann::ordered_json(*tol) : nlohmann::ordered_json(nullptr);
}

std::string json_summary(const Args& d, const std::vector<Comparison>& cs,
                         const PooledStats& pooled, std::optional<bool> within) {
  nlohmann::ordered_json j;
  j["a"] = io::inputs_name(d.inputs_a);
  j["b"] = io::inputs_name(d.inputs_b);
  j["samples"] = pooled.samples;
  j["interpolated"] =
      std::any_of(cs.begin(), cs.end(), [](const Comparison& c) { return c.interpolated; });
  if (d.align == TimeAlignment::dtw) j["aligned"] = "dtw";
  if (d.position_scale != 1.0 || d.position_scale_b) {
    j["position_scale"] = {{"a", d.position_scale},
                           {"b", d.position_scale_b.value_or(d.position_scale)}};
  }
  j["orientation_rad"] = stats_json(pooled.orientation);
  j["orientation_rad"]["demo_at_max"] = pooled.name_at_max_rad;
  j["orientation_deg"] = stats_json(pooled.orientation, kDegPerRad);
  j["position_m"] = stats_json(pooled.position);
  j["position_m"]["demo_at_max"] = pooled.name_at_max_m;
  j["demos"] = nlohmann::ordered_json::array();
  for (const Comparison& c : cs) {
    j["demos"].push_back({{"name", c.name},
                          {"samples", c.ts.size()},
                          {"interpolated", c.interpolated},
                          {"orientation_rad", stats_json(c.orientation)},
                          {"position_m", stats_json(c.position)}});
  }
  j["tolerance_rad"] = tolerance_json(d.tolerance_rad);
  j["tolerance_m"] = tolerance_json(d.tolerance_m);
  j["within_tolerance"] =
      within ? nlohmann::ordered_json(*within) : nlohmann::ordered_json(nullptr);
  return j.dump(2) + "\n";
}

std::string text_summary(const Args& d, const std::vector<Comparison>& cs,
                         const PooledStats& pooled, std::optional<bool> within) {
  const bool interpolated =
      std::any_of(cs.begin(), cs.end(), [](const Comparison& c) { return c.interpolated; });
  std::string text =
      fmt::format("{} vs {}: {} demo{}, {} samples{}\n", io::inputs_name(d.inputs_a),
                  io::inputs_name(d.inputs_b), cs.size(), cs.size() == 1 ? "" : "s", pooled.samples,
                  d.align == TimeAlignment::dtw ? " (B aligned to A by DTW: shape only)"
                  : interpolated                ? " (B interpolated onto A's time stamps)"
                                                : "");
  const DistanceStats& o = pooled.orientation;
  const DistanceStats& p = pooled.position;
  const std::string where_o =
      cs.size() > 1 ? fmt::format(" in {}", pooled.name_at_max_rad) : std::string();
  const std::string where_p =
      cs.size() > 1 ? fmt::format(" in {}", pooled.name_at_max_m) : std::string();
  text += fmt::format("orientation (Eq. 9): max {:.6g} rad ({:.6g} deg) at t = {:.6g} s{}\n", o.max,
                      o.max * kDegPerRad, o.t_at_max, where_o);
  text += fmt::format(
      "  rms {:.6g} rad ({:.6g} deg), mean {:.6g} rad ({:.6g} deg), final {:.6g} "
      "rad ({:.6g} deg)\n",
      o.rms, o.rms * kDegPerRad, o.mean, o.mean * kDegPerRad, o.final, o.final * kDegPerRad);
  text += fmt::format("position: max {:.6g} m at t = {:.6g} s{}\n", p.max, p.t_at_max, where_p);
  text += fmt::format("  rms {:.6g} m, mean {:.6g} m, final {:.6g} m\n", p.rms, p.mean, p.final);
  if (cs.size() > 1) {
    for (const Comparison& c : cs) {
      text += fmt::format("  {}: max {:.6g} rad, final {:.6g} rad; max {:.6g} m, final {:.6g} m\n",
                          c.name, c.orientation.max, c.orientation.final, c.position.max,
                          c.position.final);
    }
  }
  if (within) {
    std::string limits;
    if (d.tolerance_rad) limits += fmt::format("{} rad", *d.tolerance_rad);
    if (d.tolerance_m) limits += fmt::format("{}{} m", limits.empty() ? "" : ", ", *d.tolerance_m);
    text += fmt::format("{} tolerance ({})\n", *within ? "within" : "BEYOND", limits);
  }
  return text;
}

}  // namespace

Args parse(CLI::App& app, int argc, const char* const* argv) {
  Args d;
  add_options(app, d);
  cli::parse_command_line(app, argc, argv);
  std::vector<cli::NamedFile> inputs;
  for (const auto& [side, first, more, files] : {std::tuple{"A", &d.a, &d.also_a, &d.inputs_a},
                                                 std::tuple{"B", &d.b, &d.also_b, &d.inputs_b}}) {
    files->push_back(io::InputFile{*first, "", {}, ""});
    for (const std::string& file : *more) files->push_back(io::InputFile{file, "", {}, ""});
    for (const io::InputFile& file : *files) inputs.push_back({side, file.path});
  }
  const auto stdin_count = std::count_if(inputs.begin(), inputs.end(),
                                         [](const cli::NamedFile& f) { return f.path == "-"; });
  if (d.a == "-" && d.b == "-") throw UsageError("A and B cannot both be stdin");
  if (d.align != TimeAlignment::dtw && app.count("--align-scale") > 0) {
    throw UsageError("--align-scale needs --align dtw");
  }
  if (d.align == TimeAlignment::dtw && d.overlap) {
    throw UsageError("--align dtw matches A and B end to end: --overlap does not apply");
  }
  if (stdin_count > 1) throw UsageError("- (stdin) is given more than once");
  cli::check_outputs(inputs, {{"--per-sample", d.per_sample}});
  return d;
}

int run(const Args& d, cli::Streams& streams) {
  const double scale_b = d.position_scale_b.value_or(d.position_scale);
  cli::InputNotes notes_a(d.position_scale), notes_b(scale_b);
  const io::ReadOptions read_a = d.read.options(notes_a.normalized(), notes_a.skipped());
  const io::ReadOptions read_b = d.read.options(notes_b.normalized(), notes_b.skipped());
  const std::string name_a = io::inputs_name(d.inputs_a);
  const std::string name_b = io::inputs_name(d.inputs_b);
  // A file is read before stdin: in `producer | quat-diff - file` it is parsed while the
  // producer still works.
  const bool b_first = std::any_of(d.inputs_a.begin(), d.inputs_a.end(),
                                   [](const io::InputFile& f) { return f.path == "-"; });
  Database b;
  if (b_first) b = select(io::read_trajectories(d.inputs_b, read_b), d.demo, name_b);
  Database a = select(io::read_trajectories(d.inputs_a, read_a), d.demo, name_a);
  if (!b_first) b = select(io::read_trajectories(d.inputs_b, read_b), d.demo, name_b);
  if ((a.size() == 1) != (b.size() == 1)) {
    const bool many_a = a.size() > 1;
    const Database& many = many_a ? a : b;
    std::vector<std::string> names;
    for (const Trajectory& traj : many) names.push_back(detail::printable(traj.name));
    throw DataError(many_a ? name_a : name_b,
                    fmt::format("holds {} demos and {} one: pick the demo to compare with --demo "
                                "NAME (one of {})",
                                many.size(), many_a ? name_b : name_a, fmt::join(names, ", ")));
  }
  for (const Trajectory& demo : a) notes_a.inspect(demo);
  for (const Trajectory& demo : b) notes_b.inspect(demo);
  scale_database(a, d.position_scale);
  scale_database(b, scale_b);
  if (!d.absolute_time) {
    from_first_sample(a);
    from_first_sample(b);
  }
  CompareOptions options;
  options.overlap_only = d.overlap;
  options.time_tolerance = d.time_tolerance;
  options.overlap_hint = "--overlap compares only where both are defined";
  if (d.align == TimeAlignment::dtw) {
    DtwOptions dtw;
    dtw.length_scale = d.align_scale;
    options.align = dtw;
  }
  const std::vector<Comparison> cs = compare_databases(a, b, options, name_a, name_b);
  const PooledStats pooled = pool(cs);

  std::optional<bool> within;
  if (d.tolerance_rad || d.tolerance_m) {
    within = (!d.tolerance_rad || pooled.orientation.max <= *d.tolerance_rad) &&
             (!d.tolerance_m || pooled.position.max <= *d.tolerance_m);
  }
  if (!d.per_sample.empty()) {
    io::write_file_atomically(d.per_sample,
                              per_sample_csv(cs, cli::provenance_lines(streams.invocation)));
  }
  // With --per-sample -, the series is what stdout carries; the summary would corrupt it.
  if (d.per_sample != "-") {
    streams.out << (d.json ? json_summary(d, cs, pooled, within)
                           : text_summary(d, cs, pooled, within));
  }
  // After the work, so that trouble stays one line on stderr.
  if (!d.quiet) {
    notes_a.print(streams.err, kTool.name, name_a, "--position-scale 0.001");
    notes_b.print(streams.err, kTool.name, name_b, "--position-scale-b 0.001");
  }
  return within.value_or(true) ? cli::kExitOk : cli::kExitFailure;
}

const cli::Tool<Args> kTool{
    "quat-diff",
    "Compare two trajectories sample by sample: orientation distance of Eq. 9 (the rotation "
    "angle between them, sign-invariant) and position distance, with max, RMS, mean and final "
    "values. Exit status 0 within the tolerances, 1 beyond, 2 trouble.",
    parse, run, cli::kExitUsage};

}  // namespace cdmp::tools::quat_diff
