// make-synthetic: databases of synthetic demonstrations with known ground truth, and the exact
// trajectory for any query (man/make-synthetic.1). One subcommand per family.
#include "make-synthetic/make_synthetic.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <memory>
#include <utility>

#include "cdmp/error.hpp"
#include "cdmp/io/file.hpp"
#include "cdmp/io/trajectory_io.hpp"
#include "common/numbers.hpp"
#include "common/output_safety.hpp"

namespace cdmp::tools::make_synthetic {

namespace {

Eigen::Vector3d parse_vector3(const std::string& text, const std::string& what) {
  return cli::parse_numbers(text, what, 3, "x,y,z");
}

// An axis: x, y, z (optionally signed, -x) or three numbers x,y,z (normalized on use).
Eigen::Vector3d parse_axis(const std::string& text, const std::string& what) {
  const bool negative = !text.empty() && text[0] == '-';
  const std::string name = negative || (!text.empty() && text[0] == '+') ? text.substr(1) : text;
  const double sign = negative ? -1.0 : 1.0;
  if (name == "x") return sign * Eigen::Vector3d::UnitX();
  if (name == "y") return sign * Eigen::Vector3d::UnitY();
  if (name == "z") return sign * Eigen::Vector3d::UnitZ();
  if (text.find(',') == std::string::npos) {
    throw UsageError(
        fmt::format("{} '{}': expected x, y, z, -x, -y, -z or three numbers X,Y,Z", what, text));
  }
  const Eigen::Vector3d axis = parse_vector3(text, what);
  if (axis.norm() == 0.0) throw UsageError(fmt::format("{} '{}': a zero axis", what, text));
  return axis;
}

Eigen::Vector3d to_vector3(const std::vector<double>& v) { return {v.at(0), v.at(1), v.at(2)}; }

// An option of a fixed number of comma-separated numbers (as many as `values` holds now).
CLI::Option* add_numbers(CLI::App& sub, const std::string& name, std::vector<double>& values,
                         const std::string& type, const std::string& what) {
  std::string defaults;
  for (double v : values) defaults += fmt::format("{}{}", defaults.empty() ? "" : ",", v);
  return sub.add_option(name, values, what)
      ->delimiter(',')
      ->expected(static_cast<int>(values.size()))
      ->type_name(type)
      ->default_str(defaults);
}

// --duration and --rate, which every family has.
void add_timing(CLI::App& sub, double& duration, double& rate_hz, const std::string& what) {
  sub.add_option("--duration", duration, what)
      ->type_name("SECONDS")
      ->capture_default_str()
      ->check(cli::kPositiveNumber);
  cli::add_number_option(sub, "--rate", rate_hz, "sampling rate, Hz", "HZ", cli::kPositiveNumber);
}

// Options every family has: outputs, truth, noise, derivatives.
void add_output_options(CLI::App& sub, OutputArgs& o) {
  cli::add_output_option(sub, o.output, "trajectories (CSV, or HDF5 by --format/the name)");
  cli::add_format_option(sub, o.format);
  sub.add_option("--truth", o.truth,
                 "write only the exact, noise-free trajectory for query S (degrees; 'A' or 'A,B' "
                 "for 2-D) instead of the database")
      ->type_name("S");
  sub.add_option("--query-table", o.query_table,
                 "also write the table demo,<query columns> of what was written (CSV)")
      ->type_name("FILE");
  sub.add_option("--name-prefix", o.name_prefix,
                 "put this before every demo name (letters, digits, '_', '-', '.'), e.g. shard3_ "
                 "for a database made in parts whose names must not collide")
      ->type_name("TEXT")
      ->check([](const std::string& prefix) {
        const bool ok = std::all_of(prefix.begin(), prefix.end(), [](char c) {
          return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-' ||
                 c == '.';
        });
        return ok ? std::string() : "may hold only letters, digits, '_', '-' and '.'";
      });
  sub.add_flag("--no-derivatives", o.no_derivatives,
               "omit the analytic velocity and acceleration columns");
  cli::add_number_option(
      sub, "--noise-rad", o.noise_rad,
      "orientation noise: standard deviation of each component of a random rotation "
      "vector left-multiplied onto every sample, rad (derivatives are then omitted)",
      "RAD", cli::kNonNegativeNumber);
  cli::add_number_option(
      sub, "--noise-m", o.noise_m,
      "position noise: standard deviation of each component, m (derivatives are then "
      "omitted)",
      "M", cli::kNonNegativeNumber);
  sub.add_option("--seed", o.seed, "seed of the noise; the same seed gives the same files")
      ->type_name("N")
      ->capture_default_str();
  cli::add_output_quat_order_option(sub, o.quat_order, "the output (and of slerp's --start)");
}

void add_slerp_options(CLI::App& sub, SlerpArgs& a) {
  cli::add_number_option(sub, "--count", a.spec.count, "demos along the first query dimension", "N",
                         CLI::Range(1, 100000));
  cli::add_number_option(
      sub, "--count2", a.spec.count2,
      "demos along the second query dimension; 0 makes queries 1-D, else the database "
      "is a count x count2 grid",
      "N", CLI::Range(0, 100000));
  sub.add_option("--axis", a.axis,
                 "first rotation axis (world frame): x, y, z, -x, ... or X,Y,Z (normalized)")
      ->type_name("AXIS")
      ->capture_default_str();
  sub.add_option("--axis2", a.axis2, "second rotation axis, for 2-D queries; as --axis")
      ->type_name("AXIS")
      ->capture_default_str();
  sub.add_option("--angle-min", a.spec.angle_min, "first goal angle of the database, degrees")
      ->type_name("DEG")
      ->capture_default_str();
  sub.add_option("--angle-max", a.spec.angle_max, "last goal angle of the database, degrees")
      ->type_name("DEG")
      ->capture_default_str();
  sub.add_option("--angle2-min", a.spec.angle2_min, "first angle about axis2, degrees")
      ->type_name("DEG")
      ->capture_default_str();
  sub.add_option("--angle2-max", a.spec.angle2_max, "last angle about axis2, degrees")
      ->type_name("DEG")
      ->capture_default_str();
  add_timing(sub, a.family.duration, a.family.rate_hz, "duration of every movement, s");
  add_numbers(sub, "--start", a.start, "W,X,Y,Z",
              "start orientation W,X,Y,Z, or X,Y,Z,W after --quat-order xyzw (normalized)");
  add_numbers(sub, "--start-position", a.start_position, "X,Y,Z", "start position X,Y,Z, m");
  sub.add_option("--translation", a.translation,
                 "goal position minus start position at query 0, X,Y,Z, m")
      ->delimiter(',')
      ->expected(3)
      ->type_name("X,Y,Z")
      ->default_str("0,0,0");
  sub.add_option("--position-per-query", a.position_per_query,
                 "goal position change per degree of the query, X,Y,Z in m/deg; give it once per "
                 "query dimension (default 0: positions do not depend on the query)")
      ->type_name("X,Y,Z")
      ->take_all()
      ->allow_extra_args(false);
}

void add_valve_options(CLI::App& sub, ValveArgs& a) {
  synthetic::HumanVariation& v = a.spec.variation;
  sub.add_option("--angles", a.angles, "start angles of the valve, one demo each, degrees")
      ->type_name("DEG,...")
      ->capture_default_str();
  sub.add_option("--end-angle", a.family.end_angle, "valve angle every movement ends at, degrees")
      ->type_name("DEG")
      ->capture_default_str();
  add_timing(sub, a.family.duration, a.family.rate_hz, "nominal duration of a movement, s");
  cli::add_number_option(sub, "--radius", a.family.radius,
                         "distance of the handle from the valve's centre, m", "M",
                         cli::kNonNegativeNumber);
  add_numbers(sub, "--center", a.center, "X,Y,Z", "valve centre X,Y,Z, m");
  sub.add_option("--plane", a.plane,
                 "valve frame W,X,Y,Z in the world (its z axis is the valve's axis; normalized)")
      ->delimiter(',')
      ->expected(4)
      ->type_name("W,X,Y,Z")
      ->default_str("0.9,0.3,-0.3,0.1");
  add_numbers(sub, "--grasp", a.grasp, "W,X,Y,Z",
              "hand orientation W,X,Y,Z in the handle frame (normalized)");
  cli::add_number_option(sub, "--duration-spread", v.duration_rel,
                         "standard deviation of each demo's relative change of duration", "REL",
                         cli::kNonNegativeNumber);
  cli::add_number_option(
      sub, "--speed-warp", v.speed_warp,
      "standard deviation of the amplitude of each demo's time warp (uneven speed; "
      "clipped to 0.5)",
      "A", cli::kNonNegativeNumber);
  cli::add_number_option(sub, "--tremor-rad", v.tremor_rad,
                         "amplitude of the orientation tremor, rad", "RAD",
                         cli::kNonNegativeNumber);
  cli::add_number_option(sub, "--tremor-m", v.tremor_m, "amplitude of the position tremor, m", "M",
                         cli::kNonNegativeNumber);
  cli::add_number_option(sub, "--tremor-hz", v.tremor_hz, "tremor frequency, Hz", "HZ",
                         cli::kNonNegativeNumber);
  sub.add_flag("--no-variation", a.no_variation,
               "no human variation: nominal durations and speed, no tremor (noise stays as "
               "--noise-rad/--noise-m say)");
}

// The query of --truth: one or two finite numbers.
Eigen::VectorXd parse_truth_query(const std::string& text) {
  const std::vector<double> v = cli::parse_number_list(text, "--truth");
  if (v.size() > 2) {
    throw UsageError(
        fmt::format("--truth '{}': a query has 1 or 2 values, got {}", text, v.size()));
  }
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

// Turns the slerp options into the family and database spec; throws UsageError.
void resolve_slerp(SlerpArgs& a, const OutputArgs& o, const Eigen::VectorXd& truth_query) {
  a.family.axis = parse_axis(a.axis, "--axis");
  a.family.axis2 = parse_axis(a.axis2, "--axis2");
  const std::array<double, 4> given = {a.start.at(0), a.start.at(1), a.start.at(2), a.start.at(3)};
  const Eigen::Vector4d wxyz = o.quat_order == io::QuatOrder::xyzw
                                   ? Eigen::Vector4d(given[3], given[0], given[1], given[2])
                                   : Eigen::Vector4d(given[0], given[1], given[2], given[3]);
  if (!wxyz.allFinite() || wxyz.norm() == 0.0) {
    throw UsageError("--start: the start orientation must be a finite non-zero quaternion");
  }
  a.family.start = quat_from_wxyz(wxyz.normalized());
  a.family.p_start = to_vector3(a.start_position);
  a.family.translation = to_vector3(a.translation);
  const Eigen::Index dims =
      truth_query.size() > 0 ? truth_query.size() : (a.spec.count2 > 0 ? 2 : 1);
  if (truth_query.size() == 1 && a.spec.count2 > 0) {
    throw UsageError("--truth has 1 value but --count2 makes the queries 2-D");
  }
  if (static_cast<Eigen::Index>(a.position_per_query.size()) > dims) {
    throw UsageError(fmt::format("--position-per-query given {} times for {}-D queries",
                                 a.position_per_query.size(), dims));
  }
  a.family.position_per_query = Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, 2);
  for (std::size_t d = 0; d < a.position_per_query.size(); ++d) {
    a.family.position_per_query.col(static_cast<Eigen::Index>(d)) =
        parse_vector3(a.position_per_query[d], "--position-per-query");
  }
  a.spec.noise.orientation_rad = o.noise_rad;
  a.spec.noise.position_m = o.noise_m;
  a.spec.seed = o.seed;
  a.spec.derivatives = !o.no_derivatives;
}

std::string describe_slerp(const synthetic::SlerpFamily& f, Eigen::Index dims) {
  const Eigen::Vector3d n = f.axis.normalized(), n2 = f.axis2.normalized();
  std::string text = fmt::format(
      "family slerp: minimum-jerk SLERP from q0 = ({}, {}, {}, {}) (w, x, y, z) over {} s at {} "
      "Hz; query s0 = goal angle in degrees about the world axis ({}, {}, {})",
      f.start.w(), f.start.x(), f.start.y(), f.start.z(), f.duration, f.rate_hz, n.x(), n.y(),
      n.z());
  if (dims == 2)
    text += fmt::format(", then s1 degrees about ({}, {}, {})", n2.x(), n2.y(), n2.z());
  return text;
}

// Writes the trajectories and the query table, both or (on an error) neither.
void write_outputs(Database db, const OutputArgs& o, const std::vector<std::string>& columns,
                   const std::vector<std::string>& provenance) {
  if (!o.query_table.empty() && o.query_table == "-" && o.output == "-") {
    throw UsageError("--query-table - and the trajectories cannot both go to stdout");
  }
  for (Trajectory& demo : db) demo.name = o.name_prefix + demo.name;
  io::WriteOptions write;
  write.format = io::resolve_format(o.format, o.output);
  write.derivatives = !o.no_derivatives;
  write.provenance = provenance;
  write.quat_order = o.quat_order;
  io::AtomicOutput out(o.output);
  std::unique_ptr<io::AtomicOutput> table;
  if (!o.query_table.empty()) table = std::make_unique<io::AtomicOutput>(o.query_table);
  io::write_trajectories(out, db, write);
  if (table) table->stream() << io::format_query_table(db, columns, provenance);
  out.commit();
  if (table) table->commit();
}

int run_slerp(SlerpArgs a, const OutputArgs& o, const cli::Invocation& inv) {
  const Eigen::VectorXd truth_query =
      o.truth.empty() ? Eigen::VectorXd() : parse_truth_query(o.truth);
  resolve_slerp(a, o, truth_query);
  Database db;
  if (truth_query.size() > 0) {
    db.push_back(synthetic::slerp_trajectory(a.family, truth_query, "truth"));
  } else {
    db = synthetic::slerp_database(a.family, a.spec);
  }
  const Eigen::Index dims = db.front().query.size();
  std::vector<std::string> provenance;
  if (inv.provenance) {
    provenance = cli::provenance_lines(inv);
    provenance.push_back(describe_slerp(a.family, dims));
  }
  std::vector<std::string> columns = {"angle_deg"};
  if (dims == 2) columns.push_back("angle2_deg");
  write_outputs(std::move(db), o, columns, provenance);
  return cli::kExitOk;
}

int run_valve(ValveArgs a, const OutputArgs& o, const cli::Invocation& inv) {
  const Eigen::VectorXd truth_query =
      o.truth.empty() ? Eigen::VectorXd() : parse_truth_query(o.truth);
  if (truth_query.size() > 1) throw UsageError("--truth: a valve query is one start angle");
  a.spec.angles = cli::parse_number_list(a.angles, "--angles");
  a.family.center = to_vector3(a.center);
  a.family.plane = quat_wxyz(a.plane.at(0), a.plane.at(1), a.plane.at(2), a.plane.at(3));
  a.family.grasp = quat_wxyz(a.grasp.at(0), a.grasp.at(1), a.grasp.at(2), a.grasp.at(3));
  if (a.no_variation) a.spec.variation = {0.0, 0.0, 0.0, 0.0, a.spec.variation.tremor_hz};
  a.spec.noise.orientation_rad = o.noise_rad;
  a.spec.noise.position_m = o.noise_m;
  a.spec.seed = o.seed;
  const Database db = truth_query.size() > 0
                          ? Database{synthetic::valve_trajectory(a.family, truth_query, "truth")}
                          : synthetic::valve_database(a.family, a.spec);
  std::vector<std::string> provenance;
  if (inv.provenance) {
    provenance = cli::provenance_lines(inv);
    provenance.push_back(fmt::format(
        "family valve: hand on a valve handle {} m from the centre, turned from the query angle "
        "s0 (degrees) to {} degrees in a nominal {} s at {} Hz{}",
        a.family.radius, a.family.end_angle, a.family.duration, a.family.rate_hz,
        truth_query.size() > 0 ? "; the exact, noise-free movement"
                               : "; with seeded human variation and sensor noise"));
  }
  write_outputs(std::move(db), o, {"angle_deg"}, provenance);
  return cli::kExitOk;
}

}  // namespace

Args parse(CLI::App& app, int argc, const char* const* argv) {
  Args a;
  OutputArgs slerp_out, valve_out;
  valve_out.noise_rad = synthetic::ValveSpec{}.noise.orientation_rad;
  valve_out.noise_m = synthetic::ValveSpec{}.noise.position_m;
  app.require_subcommand(1);
  app.fallthrough();  // --no-provenance after the family's name too
  CLI::App* slerp = app.add_subcommand(
      "slerp",
      "minimum-jerk SLERP movements from one start orientation to goals rotated by the "
      "query angle(s) about fixed world axes (the paper's simulation, Sec. V-A)");
  add_slerp_options(*slerp, a.slerp);
  add_output_options(*slerp, slerp_out);
  CLI::App* valve = app.add_subcommand(
      "valve",
      "a hand turning a valve from the query angle to a common end angle, with the "
      "variation of human demonstrations (a stand-in for the paper's Sec. V-B)");
  add_valve_options(*valve, a.valve);
  add_output_options(*valve, valve_out);
  cli::parse_command_line(app, argc, argv);
  a.family = slerp->parsed() ? Args::Family::slerp : Args::Family::valve;
  a.output = slerp->parsed() ? slerp_out : valve_out;
  cli::check_outputs({}, {{"-o", a.output.output}, {"--query-table", a.output.query_table}});
  return a;
}

int run(const Args& a, cli::Streams& streams) {
  return a.family == Args::Family::slerp ? run_slerp(a.slerp, a.output, streams.invocation)
                                         : run_valve(a.valve, a.output, streams.invocation);
}

const cli::Tool<Args> kTool{
    "make-synthetic",
    "Make synthetic demonstrations with known ground truth: databases of a movement family "
    "with one query per demo, or the exact trajectory for any query (--truth).",
    parse, run};

}  // namespace cdmp::tools::make_synthetic
