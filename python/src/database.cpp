// cdmp.Database: a database of demonstrations prepared for generalization
// (cdmp/prepared_database.hpp), answering queries (cdmp/generalize.hpp) and evaluating itself
// (cdmp/evaluate.hpp) as lwr-generalize does: its options are the tool's, mapped onto the same
// library structs (PrepareOptions, GeneralizeOptions, LooStart, DtwOptions).
#include <fmt/format.h>
#include <pybind11/stl.h>

#include <initializer_list>
#include <memory>
#include <optional>
#include <utility>
#include <variant>

#include "cdmp/alignment.hpp"
#include "cdmp/error.hpp"
#include "cdmp/evaluate.hpp"
#include "cdmp/generalize.hpp"
#include "cdmp/prepared_database.hpp"
#include "cdmp/rollout.hpp"
#include "convert.hpp"
#include "options.hpp"

namespace cdmp::python {

namespace {

// The demos and their prepared form: the demos are kept for leave_one_out and the automatic
// bandwidth, which compare with them; the position scale for start positions given in the
// demos' units.
class PyDatabase {
 public:
  PyDatabase(Database demos, const PrepareOptions& options, double position_scale)
      : demos_(std::move(demos)),
        prepared_(demos_, options, "Database"),
        position_scale_(position_scale) {}
  const Database& demos() const { return demos_; }
  const PreparedDatabase& prepared() const { return prepared_; }
  double position_scale() const { return position_scale_; }

 private:
  Database demos_;
  PreparedDatabase prepared_;
  double position_scale_;
};

using Bandwidth = std::optional<std::variant<double, std::string>>;

// Per-query options, as lwr-generalize's --method, --local-model, --mean, --bandwidth,
// --servo-dt, --blend and --max-spread.
struct QueryKeywords {
  std::string method;
  std::string local_model;
  std::string mean;
  Bandwidth bandwidth;
  double servo_dt;
  double blend;
  double max_spread;
};

// The start pose of a query, as --start-position (in the demos' units, before position_scale),
// --start-orientation (in quat_order) and --start-fade.
struct StartKeywords {
  std::optional<Array> position;
  std::optional<Array> orientation;
  double fade;
  std::string quat_order;
};

// The GeneralizeOptions of the keywords, without the bandwidth.
GeneralizeOptions base_options(const PyDatabase& db, const QueryKeywords& k,
                               const StartKeywords& s) {
  GeneralizeOptions o;
  o.method = choice<GeneralizeMethod>(
      "method", k.method, {{"paper", GeneralizeMethod::paper}, {"naive", GeneralizeMethod::naive}});
  o.local_model = choice<lwr::LocalModel>("local_model", k.local_model,
                                          {{"constant", lwr::LocalModel::constant},
                                           {"linear", lwr::LocalModel::linear},
                                           {"gpr", lwr::LocalModel::gpr}});
  o.mean.kind = choice<lwr::SphereMean>(
      "mean", k.mean, {{"karcher", lwr::SphereMean::karcher}, {"median", lwr::SphereMean::median}});
  // As lwr-generalize: the Weiszfeld iteration of the median converges slowly.
  if (o.mean.kind == lwr::SphereMean::median) o.mean.max_iterations = 10000;
  o.mean.max_spread = k.max_spread;  // its range, [0, pi], is checked by generalize()
  if (!(k.blend >= 1e-6 && k.blend <= 0.5)) throw UsageError("blend must be in [1e-6, 0.5]");
  o.servo_dt = k.servo_dt;
  o.blend_fraction = k.blend;
  o.start_fade = s.fade;  // (0, 1], checked by generalize()
  if (s.position) {
    o.start_position = to_vector3(*s.position, "start_position") * db.position_scale();
  }
  if (s.orientation) {
    const Quat given = to_quat(*s.orientation, parse_order(s.quat_order), "start_orientation");
    o.start_orientation = start_orientation_of(to_wxyz(given), "start_orientation");
  }
  return o;
}

// The GeneralizeOptions of the keywords, the bandwidth chosen as lwr-generalize chooses it (the
// automatic one by leave-one-out with `start`, as --loo-start under --leave-one-out).
GeneralizeOptions options_of(const PyDatabase& db, const QueryKeywords& k, const StartKeywords& s,
                             LooStart start = LooStart::generalized) {
  GeneralizeOptions o = base_options(db, k, s);
  if (!k.bandwidth) {
    o.bandwidth = db.prepared().default_bandwidth();
  } else if (const auto* text = std::get_if<std::string>(&*k.bandwidth)) {
    if (*text != "auto")
      throw UsageError("bandwidth '" + *text + "': expected a number > 0 or 'auto'");
    py::gil_scoped_release release;  // a leave-one-out per candidate bandwidth
    o.bandwidth = choose_bandwidth(db.prepared(), db.demos(), o, kBandwidthFactors, start);
  } else {
    o.bandwidth = std::get<double>(*k.bandwidth);
    if (!(o.bandwidth > 0.0)) throw UsageError("bandwidth must be > 0 or 'auto'");
  }
  return o;
}

LooStart loo_start_of(const std::string& name) {
  return choice<LooStart>(
      "loo_start", name,
      {{"generalized", LooStart::generalized}, {"recorded", LooStart::recorded}});
}

// The keys of the four errors of `kind` (timed, shape) in a row, as the columns of
// lwr-generalize's --loo-timed and --loo-shape.
void put_errors(py::dict& row, const char* kind, std::initializer_list<const TimedError*> errors) {
  const char* const who[] = {"", "nearest_", "kernel_mean_", "mean_", "own_path_"};
  std::size_t i = 0;
  for (const TimedError* e : errors) {
    const auto key = [&](const char* what) { return fmt::format("{}{}_{}", who[i], kind, what); };
    row[py::str(key("rms_orientation_rad"))] = e->rms_orientation_rad;
    row[py::str(key("rms_position_m"))] = e->rms_position_m;
    row[py::str(key("max_orientation_rad"))] = e->max_orientation_rad;
    row[py::str(key("max_position_m"))] = e->max_position_m;
    ++i;
  }
}

// What leave_one_out reports besides the options of the generalization.
struct LooKeywords {
  LooStart start;
  bool timed;
  bool shape;
  Integrator integrator;
};

py::dict loo_row(const LeaveOneOutResult& r, const LooKeywords& k) {
  py::dict row;
  row["demo"] = r.name;
  row["query"] = from_vector(r.query);
  row["ok"] = r.ok;
  row["max_orientation_rad"] = r.max_orientation_rad;
  row["max_position_m"] = r.max_position_m;
  row["nearest"] = r.nearest;
  row["nearest_max_orientation_rad"] = r.nearest_max_orientation_rad;
  row["nearest_max_position_m"] = r.nearest_max_position_m;
  if (k.timed)
    put_errors(
        row, "timed",
        {&r.timed, &r.nearest_timed, &r.kernel_mean_timed, &r.mean_timed, &r.own_path_timed});
  if (k.shape)
    put_errors(
        row, "shape",
        {&r.shape, &r.nearest_shape, &r.kernel_mean_shape, &r.mean_shape, &r.own_path_shape});
  row["error"] = r.error;
  return row;
}

py::list leave_one_out_table(const PyDatabase& db, const GeneralizeOptions& options,
                             const LooKeywords& k) {
  std::optional<DtwOptions> shape;
  if (k.shape) shape = db.prepared().options().dtw;  // --loo-shape at --align-scale
  std::vector<LeaveOneOutResult> results;
  {
    py::gil_scoped_release release;
    results = leave_one_out(db.prepared(), db.demos(), options, k.start, k.integrator, shape);
  }
  py::list rows;
  for (const LeaveOneOutResult& r : results) rows.append(loo_row(r, k));
  return rows;
}

Eigen::VectorXd query_of(const Array& q) {
  const Eigen::VectorXd out =
      q.ndim() == 0 ? Eigen::VectorXd::Constant(1, *q.data()) : to_vector(q, "query");
  if (!out.allFinite()) throw UsageError("query holds a number that is not finite");
  return out;
}

// What one generalization used (GeneralizeDiagnostics), for generalize(diagnostics=True).
py::dict diagnostics_dict(const PyDatabase& db, const GeneralizeDiagnostics& d) {
  py::dict out;
  out["bandwidth"] = d.bandwidth;
  std::vector<std::string> neighbours;
  for (const lwr::Neighbour& n : d.neighbours)
    neighbours.push_back(db.prepared().demo_name(n.index));
  out["neighbours"] = neighbours;
  out["coefficients"] = from_vector(d.coefficients);
  out["nearest"] = db.prepared().demo_name(d.nearest);
  out["orientation_spread"] = d.orientation_spread;
  out["goal_std_position_m"] = d.goal_std_position_m;
  out["goal_std_orientation_rad"] = d.goal_std_orientation_rad;
  return out;
}

// Database.generalize: the DMP, and with `diagnostics` what it used.
py::object generalize_query(const PyDatabase& db, const Array& query, const std::string& name,
                            const QueryKeywords& k, const StartKeywords& s, bool diagnostics) {
  const GeneralizeOptions o = options_of(db, k, s);
  const Eigen::VectorXd q = query_of(query);
  GeneralizeDiagnostics used;
  std::optional<CartesianDmp> dmp;
  {
    py::gil_scoped_release release;
    dmp = generalize(db.prepared(), q, o, name, -1, diagnostics ? &used : nullptr);
  }
  if (!diagnostics) return py::cast(std::move(*dmp));
  return py::make_tuple(std::move(*dmp), diagnostics_dict(db, used));
}

constexpr const char* kQueryDoc =
    R"(method: "paper" (difference vectors to the nearest demo, Eqs. 18-26) or "naive"
(weighted quaternion components, normalized); local_model: "constant" (Eqs. 28-29), "linear"
(a weighted affine fit; needs dim+1 demos in the kernel) or "gpr" (a Gaussian process over all
the demos, Forte et al. 2012; the bandwidth does not apply to it); mean: "karcher" or "median"
(Eq. 30) of start and goal orientations; bandwidth: h of Eq. 17 in scaled query units, "auto"
(chosen by leave-one-out) or None (2 times the median query spacing); servo_dt: step at which
Eq. 26 is sampled for the re-fit, s; blend: fraction of tau over which the orientation is
blended into start and goal, in [1e-6, 0.5]; max_spread: refuse (DataError) neighbours whose
start or goal orientations lie further than this angle (rad, in [0, pi]) from their mean's
reference, default pi (no limit); start_fade: share of tau over which a start offset fades out
(minimum-jerk weight), in (0, 1]. These are lwr-generalize's options --method, --local-model,
--mean, --bandwidth, --servo-dt, --blend, --max-spread, --start-fade with the same defaults.)";

constexpr const char* kStartDoc =
    R"(start_position: (3,) generalize for this start position, in the units of the demos as given
(multiplied by the database's position_scale, as --start-position); start_orientation: (4,)
this start orientation, a unit quaternion (to 1e-2, then normalized) in quat_order
(--start-orientation). The offset between the given and the generalized start fades out over
start_fade * tau in the generalized movement itself before its re-fit, so the DMP starts at
the given pose and keeps the generalized goal.)";

#define CDMP_PYTHON_QUERY_ARGS                                                                   \
  py::arg("method") = "paper", py::arg("local_model") = "constant", py::arg("mean") = "karcher", \
  py::arg("bandwidth") = py::none(), py::arg("servo_dt") = GeneralizeOptions{}.servo_dt,         \
  py::arg("blend") = GeneralizeOptions{}.blend_fraction,                                         \
  py::arg("max_spread") = lwr::MeanOptions{}.max_spread
#define CDMP_PYTHON_QUERY_PARAMS                                                      \
  const std::string &method, const std::string &local_model, const std::string &mean, \
      const Bandwidth &bandwidth, double servo_dt, double blend, double max_spread
#define CDMP_PYTHON_QUERY_KEYWORDS \
  QueryKeywords { method, local_model, mean, bandwidth, servo_dt, blend, max_spread }

#define CDMP_PYTHON_START_ARGS                                                       \
  py::arg("start_position") = py::none(), py::arg("start_orientation") = py::none(), \
  py::arg("start_fade") = GeneralizeOptions{}.start_fade, py::arg("quat_order") = "wxyz"
#define CDMP_PYTHON_START_PARAMS                                                           \
  const std::optional<Array>&start_position, const std::optional<Array>&start_orientation, \
      double start_fade, const std::string &quat_order
#define CDMP_PYTHON_START_KEYWORDS \
  StartKeywords { start_position, start_orientation, start_fade, quat_order }

// The constructor of cdmp.Database: the demos scaled and prepared with the GIL released.
std::unique_ptr<PyDatabase> make_database(std::vector<Trajectory> trajectories,
                                          CDMP_PYTHON_FIT_PARAMS, const std::string& weighting,
                                          const std::optional<Array>& query_scale,
                                          double position_scale, const std::string& align,
                                          double align_scale) {
  PrepareOptions prep;
  prep.fit = CDMP_PYTHON_FIT_KEYWORDS.resolve();
  prep.weighting = choice<SampleWeighting>(
      "weighting", weighting,
      {{"duration", SampleWeighting::duration}, {"per-sample", SampleWeighting::per_sample}});
  if (query_scale) prep.query_scale = to_vector(*query_scale, "query_scale");
  prep.align = choice<TimeAlignment>("align", align,
                                     {{"none", TimeAlignment::none}, {"dtw", TimeAlignment::dtw}});
  prep.dtw.length_scale = align_scale;
  check_dtw_options(prep.dtw);  // also that of leave_one_out(loo_shape=True), aligned or not
  for (Trajectory& demo : trajectories) demo = scaled_positions(std::move(demo), position_scale);
  py::gil_scoped_release release;
  return std::make_unique<PyDatabase>(std::move(trajectories), prep, position_scale);
}

const std::string& init_doc() {
  static const std::string doc =
      std::string(R"(Prepare demonstrations for generalization, as lwr-generalize does: every
demo fitted (with the fit options), resampled on a common phase, its query indexed.

trajectories: a list of Trajectory, each with a query of the same dimension (Trajectory.query).
weighting: "duration" (each demo weighs its kernel weight whatever its rate) or "per-sample"
(Eq. 22 literally); query_scale: (D,) per-dimension scale of the distances; position_scale:
positions (and recorded linear velocities and accelerations) are multiplied by it first;
align: "none" (the paper's equal phase) or "dtw" (the demos' phases aligned to the most central
demo by dynamic time warping, Sakoe and Chiba 1978, slope constraint P = 1, and their time warp
generalized over the query like the shapes); align_scale: the length (m) that counts as much as
1 rad of rotation in the distance of the time warping, > 0 (also that of
leave_one_out(loo_shape=True)). These are lwr-generalize's --weighting, --scale,
--position-scale, --align and --align-scale.
)") + kFitArgsDoc +
      "\n\nRaises DataError (a ValueError) for demos without a query or that cannot be fitted, "
      "UsageError (a ValueError) for an option out of its range.";
  return doc;
}

void add_database_properties(py::class_<PyDatabase>& c) {
  c.def(
       "__len__", [](const PyDatabase& db) { return db.prepared().size(); }, "the number of demos")
      .def_property_readonly(
          "dim", [](const PyDatabase& db) { return db.prepared().dim(); },
          "D, the dimension of the queries")
      .def_property_readonly(
          "names",
          [](const PyDatabase& db) {
            std::vector<std::string> names;
            for (Eigen::Index i = 0; i < db.prepared().size(); ++i) {
              names.push_back(db.prepared().demo_name(i));
            }
            return names;
          },
          "the demos' names, in order")
      .def_property_readonly(
          "median_spacing", [](const PyDatabase& db) { return db.prepared().median_spacing(); },
          "the median nearest-neighbour spacing of the (scaled) queries")
      .def_property_readonly(
          "default_bandwidth",
          [](const PyDatabase& db) { return db.prepared().default_bandwidth(); },
          "the bandwidth used when none is given: 2 times the median spacing")
      .def_property_readonly(
          "align",
          [](const PyDatabase& db) {
            return db.prepared().options().align == TimeAlignment::dtw ? "dtw" : "none";
          },
          "the time alignment the demos were prepared with: \"none\" or \"dtw\"")
      .def_property_readonly(
          "reference",
          [](const PyDatabase& db) -> std::optional<std::string> {
            const Eigen::Index r = db.prepared().reference();
            if (r < 0) return std::nullopt;
            return db.prepared().demo_name(r);
          },
          "the demo the others were aligned to (align=\"dtw\"), None without alignment");
}

void add_database_queries(py::class_<PyDatabase>& c) {
  using namespace py::literals;
  static const std::string generalize_doc =
      std::string(R"(The CartesianDmp generalized to query (a number or (D,)), named name
(Kramberger et al. 2016, Sec. IV): dmps_to_json([db.generalize(q)]) is the file lwr-generalize
--query q --no-provenance writes with the same options. With diagnostics=True, a tuple
(dmp, dict) whose dict holds what the generalization used: bandwidth, neighbours (their names),
coefficients (one per neighbour), nearest, orientation_spread (rad: above pi/2 lwr-generalize
notes it), goal_std_position_m and goal_std_orientation_rad (the predictive standard
deviation of the goal, m and rad of rotation, for local_model="gpr"; None for the others). The
GIL is released.

)") + kQueryDoc +
      "\n" + kStartDoc;
  static const std::string loo_doc =
      std::string(R"(Every demo generalized from the others and compared with its recording and
with the nearest other demo, as lwr-generalize --leave-one-out: a list of dicts with the keys
demo, query, ok, max_orientation_rad, max_position_m, nearest, nearest_max_orientation_rad,
nearest_max_position_m, error (the columns of its CSV report). loo_start: "recorded" (the
default: each demo generalized for its own recorded start pose, --loo-start) or "generalized"
(the paper's generalized start);
loo_timed: add the timed errors (on the demo's own time stamps) of the generalization, of
three baselines and of the demo's own recording re-timed to the kernel-weighted mean duration
(timing alone), the keys timed_*, nearest_timed_*, kernel_mean_timed_*, mean_timed_*,
own_path_timed_* for rms_orientation_rad, rms_position_m, max_orientation_rad, max_position_m
(--loo-timed); loo_shape: the same five shape only, shape_* (the demo aligned to each by dynamic time warping
at the database's align_scale, --loo-shape); integrator: "euler" or "rk4" of the rollouts. The
GIL is released.

)") + kQueryDoc;
  c.def(
       "bandwidth",
       [](const PyDatabase& db, const Bandwidth& bandwidth, const std::string& method,
          const std::string& local_model, const std::string& mean, double servo_dt, double blend,
          double max_spread, CDMP_PYTHON_START_PARAMS, const std::string& loo_start) {
         return options_of(db, CDMP_PYTHON_QUERY_KEYWORDS, CDMP_PYTHON_START_KEYWORDS,
                           loo_start_of(loo_start))
             .bandwidth;
       },
       "bandwidth"_a = py::none(), py::kw_only(), "method"_a = "paper",
       "local_model"_a = "constant", "mean"_a = "karcher",
       "servo_dt"_a = GeneralizeOptions{}.servo_dt, "blend"_a = GeneralizeOptions{}.blend_fraction,
       "max_spread"_a = lwr::MeanOptions{}.max_spread, CDMP_PYTHON_START_ARGS,
       "loo_start"_a = "generalized",
       "The bandwidth the options give (None: the default, \"auto\": chosen by leave-one-out, "
       "with loo_start as leave_one_out's).")
      .def(
          "generalize",
          [](const PyDatabase& db, const Array& query, const std::string& name,
             CDMP_PYTHON_QUERY_PARAMS, CDMP_PYTHON_START_PARAMS, bool diagnostics) {
            return generalize_query(db, query, name, CDMP_PYTHON_QUERY_KEYWORDS,
                                    CDMP_PYTHON_START_KEYWORDS, diagnostics);
          },
          "query"_a, py::kw_only(), "name"_a = "query", CDMP_PYTHON_QUERY_ARGS,
          CDMP_PYTHON_START_ARGS, "diagnostics"_a = false, generalize_doc.c_str())
      .def(
          "leave_one_out",
          [](const PyDatabase& db, CDMP_PYTHON_QUERY_PARAMS, double start_fade,
             const std::string& loo_start, bool loo_timed, bool loo_shape,
             const std::string& integrator) {
            const LooKeywords k{
                loo_start_of(loo_start), loo_timed, loo_shape,
                choice<Integrator>("integrator", integrator,
                                   {{"euler", Integrator::euler}, {"rk4", Integrator::rk4}})};
            const StartKeywords s{std::nullopt, std::nullopt, start_fade, "wxyz"};
            return leave_one_out_table(db, options_of(db, CDMP_PYTHON_QUERY_KEYWORDS, s, k.start),
                                       k);
          },
          py::kw_only(), CDMP_PYTHON_QUERY_ARGS, "start_fade"_a = GeneralizeOptions{}.start_fade,
          "loo_start"_a = "recorded", "loo_timed"_a = false, "loo_shape"_a = false,
          "integrator"_a = "euler", loo_doc.c_str());
}

}  // namespace

void add_database(py::module_& m) {
  using namespace py::literals;
  py::class_<PyDatabase> c(m, "Database",
                           "A database of demonstrations prepared for generalization.");
  c.def(py::init(&make_database), "trajectories"_a, py::kw_only(), CDMP_PYTHON_FIT_ARGS,
        "weighting"_a = "duration", "query_scale"_a = py::none(), "position_scale"_a = 1.0,
        "align"_a = "none", "align_scale"_a = DtwOptions{}.length_scale, init_doc().c_str());
  add_database_properties(c);
  add_database_queries(c);
}

}  // namespace cdmp::python
