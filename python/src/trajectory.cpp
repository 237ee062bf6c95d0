// cdmp.Trajectory over cdmp::Trajectory, and cdmp.read / cdmp.write over the io library's readers
// and writers (every layout they know, detected from the content).
#include <fmt/format.h>
#include <pybind11/stl.h>

#include <optional>

#include "cdmp/detail/printable.hpp"
#include "cdmp/detail/trajectory_validation.hpp"
#include "cdmp/error.hpp"
#include "cdmp/io/trajectory_io.hpp"
#include "convert.hpp"

namespace cdmp::python {

namespace {

// The argument of the constructor that holds `member`, for messages.
const char* argument(detail::Member member) {
  switch (member) {
    case detail::Member::ts:
      return "t";
    case detail::Member::ps:
      return "p";
    case detail::Member::qs:
      return "q";
    case detail::Member::vs:
      return "v";
    case detail::Member::as:
      return "a";
    case detail::Member::omegas_world:
      return "omega_world";
    case detail::Member::domegas_world:
      return "domega_world";
    case detail::Member::query:
      return "query";
  }
  return "";
}

std::optional<MatrixX3> optional_matrix3(const std::optional<Array>& a, const char* what) {
  if (!a) return std::nullopt;
  return to_matrix3(*a, what);
}

py::object optional_array(const std::optional<MatrixX3>& m) {
  if (!m) return py::none();
  return from_matrix3(*m);
}

Trajectory make_trajectory(const Array& t, const Array& p, const Array& q,
                           const std::optional<Array>& v, const std::optional<Array>& a,
                           const std::optional<Array>& omega, const std::optional<Array>& domega,
                           const std::string& name, const std::optional<Array>& query,
                           const std::string& quat_order, double norm_tolerance,
                           bool check_time_unit) {
  Trajectory traj;
  traj.name = name;
  traj.ts = to_vector(t, "t");
  traj.ps = to_matrix3(p, "p");
  traj.qs = to_quats(q, parse_order(quat_order), "q");
  traj.vs = optional_matrix3(v, "v");
  traj.as = optional_matrix3(a, "a");
  traj.omegas_world = optional_matrix3(omega, "omega_world");
  traj.domegas_world = optional_matrix3(domega, "domega_world");
  if (query) traj.query = to_vector(*query, "query");
  ValidationOptions options;
  options.norm_tolerance = norm_tolerance;
  options.check_time_unit = check_time_unit;
  const std::string where = name.empty() ? std::string("Trajectory")
                                         : fmt::format("Trajectory '{}'", detail::printable(name));
  detail::validate(traj, 0, options, [&](std::size_t, detail::Member member, Eigen::Index row) {
    if (member == detail::Member::ts && row < 0) return where;
    if (row < 0) return fmt::format("{}: {}", where, argument(member));
    return fmt::format("{}: {}[{}]", where, argument(member), row);
  });
  return traj;
}

io::ReadOptions read_options(const std::optional<std::string>& quat_order, double norm_tolerance,
                             const std::optional<std::string>& time_unit,
                             const std::optional<double>& rate) {
  io::ReadOptions read;
  if (quat_order) {
    read.quat_order =
        parse_order(*quat_order) == Order::wxyz ? io::QuatOrder::wxyz : io::QuatOrder::xyzw;
  }
  if (!(norm_tolerance >= 0.0)) throw UsageError("norm_tolerance must be >= 0");
  read.validation.norm_tolerance = norm_tolerance;
  if (time_unit && rate) throw UsageError("time_unit and rate exclude each other");
  if (time_unit) {
    read.time_units_per_second = choice<double>(
        "time_unit", *time_unit, {{"s", 1.0}, {"ms", 1e3}, {"us", 1e6}, {"ns", 1e9}});
  }
  if (rate) {
    if (!(*rate > 0.0)) throw UsageError("rate must be > 0");
    read.rate = *rate;
  }
  // As the tools: a unit or a rate given is known, only stamps taken as seconds are checked.
  read.validation.check_time_unit = !time_unit && !rate;
  return read;
}

std::string repr(const Trajectory& t) {
  return fmt::format("<cdmp.Trajectory '{}': {} samples, {:g} s{}>", detail::printable(t.name),
                     t.size(), t.duration(), t.query.size() ? ", with a query" : "");
}

// cdmp.read's input_layout: "auto" or a layout's name, as the tools' --input-layout.
io::TrajectoryFormat layout_named(const std::string& name) {
  if (name == "auto") return io::TrajectoryFormat::automatic;
  std::string names = "auto";
  for (const io::TrajectoryLayout& layout : io::trajectory_layouts()) {
    if (name == layout.name) return layout.format;
    names += std::string(", ") + layout.name;
  }
  throw UsageError("input_layout must be one of " + names + ", got \"" + name + "\"");
}

// cdmp.read.
Database read_files(const py::object& path, const std::optional<std::string>& quat_order,
                    double norm_tolerance, const std::optional<std::string>& time_unit,
                    const std::optional<double>& rate, const std::optional<std::string>& columns,
                    const std::optional<std::string>& ignore_columns,
                    const std::string& input_layout, const std::string& topic) {
  const std::string file = path_text(path);
  io::ReadOptions options = read_options(quat_order, norm_tolerance, time_unit, rate);
  if (columns) io::add_column_mapping(options.columns, *columns);
  if (ignore_columns) io::add_ignored_columns(options.columns, *ignore_columns);
  options.layout = layout_named(input_layout);
  options.topic = topic;
  py::gil_scoped_release release;
  return io::read_trajectories(file, options);
}

// cdmp.write.
void write_files(const py::object& path, const std::vector<Trajectory>& trajectories,
                 const std::string& format, bool derivatives,
                 const std::vector<std::string>& provenance) {
  const std::string file = path_text(path);
  io::WriteOptions options;
  options.format =
      io::resolve_format(choice<io::TrajectoryFormat>("format", format,
                                                      {{"auto", io::TrajectoryFormat::automatic},
                                                       {"csv", io::TrajectoryFormat::csv},
                                                       {"hdf5", io::TrajectoryFormat::hdf5}}),
                         file);
  options.derivatives = derivatives;
  options.provenance = provenance;
  py::gil_scoped_release release;
  io::write_trajectories(file, trajectories, options);
}

}  // namespace

void add_trajectory(py::module_& m) {
  using namespace py::literals;
  py::class_<Trajectory>(m, "Trajectory", R"(One Cartesian movement sampled at T time stamps.

Invariant: time strictly increases (seconds), orientations are unit quaternions (q and -q are the
same orientation), every array has T rows. Angular velocities and accelerations are in the world
(base) frame. The arrays are copies: a Trajectory does not change once made.)")
      .def(py::init(&make_trajectory), "t"_a, "p"_a, "q"_a, py::kw_only(), "v"_a = py::none(),
           "a"_a = py::none(), "omega_world"_a = py::none(), "domega_world"_a = py::none(),
           "name"_a = "", "query"_a = py::none(), "quat_order"_a = "wxyz",
           "norm_tolerance"_a = ValidationOptions{}.norm_tolerance, "check_time_unit"_a = true,
           R"(A trajectory from arrays, checked as the file readers check a demo.

t: (T,) time stamps in seconds, strictly increasing; p: (T, 3) positions in metres;
q: (T, 4) orientations in quat_order ("wxyz" or "xyzw"); optional (T, 3) v (m/s), a (m/s^2),
omega_world (rad/s), domega_world (rad/s^2); name; query: the task parameters (D,).
Quaternions within norm_tolerance of unit norm are normalized, others are an error. With
check_time_unit, stamps that do not look like seconds (over an hour, a median step under 10 us or
over 10 s) are an error. Raises DataError (a ValueError) naming the array and the row.)")
      .def_property_readonly(
          "t", [](const Trajectory& t) { return from_vector(t.ts); }, "(T,) time stamps, s")
      .def_property_readonly(
          "p", [](const Trajectory& t) { return from_matrix3(t.ps); }, "(T, 3) positions, m")
      .def_property_readonly(
          "q", [](const Trajectory& t) { return from_quats(t.qs, Order::wxyz); },
          "(T, 4) unit orientations, w, x, y, z (quaternions(quat_order) for another order)")
      .def(
          "quaternions",
          [](const Trajectory& t, const std::string& order) {
            return from_quats(t.qs, parse_order(order));
          },
          "quat_order"_a = "wxyz", "(T, 4) orientations in quat_order (\"wxyz\" or \"xyzw\").")
      .def_property_readonly(
          "v", [](const Trajectory& t) { return optional_array(t.vs); },
          "(T, 3) linear velocities, m/s, or None when not recorded")
      .def_property_readonly(
          "a", [](const Trajectory& t) { return optional_array(t.as); },
          "(T, 3) linear accelerations, m/s^2, or None when not recorded")
      .def_property_readonly(
          "omega_world", [](const Trajectory& t) { return optional_array(t.omegas_world); },
          "(T, 3) angular velocities, rad/s, world frame, or None when not recorded")
      .def_property_readonly(
          "domega_world", [](const Trajectory& t) { return optional_array(t.domegas_world); },
          "(T, 3) angular accelerations, rad/s^2, world frame, or None when not recorded")
      .def_readwrite("name", &Trajectory::name, "the demo's name, unique within a database")
      .def_property(
          "query", [](const Trajectory& t) { return from_vector(t.query); },
          [](Trajectory& t, const Array& q) { t.query = to_vector(q, "query"); },
          "(D,) task parameters s_i of the demo (Eq. 13); empty when none is known")
      .def_property_readonly("duration", &Trajectory::duration, "t[-1] - t[0], s")
      .def("__len__", &Trajectory::size, "the number of samples T")
      .def("__repr__", &repr);

  m.def("read", &read_files, "path"_a, py::kw_only(), "quat_order"_a = py::none(),
        "norm_tolerance"_a = ValidationOptions{}.norm_tolerance, "time_unit"_a = py::none(),
        "rate"_a = py::none(), "columns"_a = py::none(), "ignore_columns"_a = py::none(),
        "input_layout"_a = "auto", "topic"_a = "",
        R"(The demonstrations of a trajectory file, as a list of Trajectory.

Every layout the tools read (CSV, HDF5, NumPy, ROS 2 recordings; detected from the content, never
the name; a ROS 2 recording's folder too); "-" reads stdin. The options are those of cdmp-fit: quat_order ("wxyz" or "xyzw") for generic quaternion
columns q0..q3 (named columns qw..qz need none); norm_tolerance: quaternions within it of unit
norm are normalized, beyond it an error; time_unit ("s", "ms", "us", "ns") of the stamps; rate
(Hz) of a file without time stamps (a CSV without a t column, a .npy array, robomimic);
columns: "NAME=CDMP,..." and presets ("ros-pose", "ros-transform"), as --columns (a .npy array's
columns are named 0, 1, ...); ignore_columns: "NAME,..." or "all"; input_layout: "auto"
(detected: CSV, HDF5, robomimic HDF5, NumPy .npy, MCAP, SQLite .db3) or a layout's name; topic:
the topic of a ROS 2 recording whose poses are read, as --topic ("": its one pose topic).
Raises OSError (IoError) when the file cannot be read and
ValueError (DataError) naming the file and the line or object of bad data.)");

  m.def("write", &write_files, "path"_a, "trajectories"_a, py::kw_only(), "format"_a = "auto",
        "derivatives"_a = true, "provenance"_a = std::vector<std::string>{},
        R"(Write trajectories to a file as the tools write them ("-" = stdout), atomically.

format: "auto" (by the name: .h5/.hdf5 HDF5, else CSV), "csv" or "hdf5"; derivatives: write the
velocities and accelerations a trajectory has; provenance: comment lines (CSV "# ...", HDF5
attribute). Raises OSError (IoError) when the file cannot be written.)");
}

}  // namespace cdmp::python
