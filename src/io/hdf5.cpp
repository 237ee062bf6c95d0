// Trajectory HDF5 (man/cdmp-formats.5), read and written entirely in memory: reading opens a file
// image with the core driver, writing builds the file with the core driver and no backing store
// and takes its image, so "-" (stdin/stdout) works as for CSV. HDF5's automatic error printing is
// off: every failure becomes a DataError naming the object.
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <functional>
#include <string_view>
#include <type_traits>

#include "cdmp/detail/printable.hpp"
#include "cdmp/detail/trajectory_validation.hpp"
#include "cdmp/error.hpp"
#include "cdmp/io/trajectory_io.hpp"
#include "hdf5_detail.hpp"
#include "names.hpp"

namespace cdmp::io {

using namespace hdf5_detail;

namespace {

using detail::Member;

constexpr const char* kFormatName = "cdmp-trajectories";
constexpr long long kFormatVersion = 1;

using RowsX3 = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;  // (T x 3) as stored
using RowsX4 = Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>;  // (T x 4) as stored

struct DatasetName {
  const char* name;
  Member member;
  std::optional<MatrixX3> Trajectory::*values;  // null for time, position, orientation
};
constexpr DatasetName kDatasets[] = {
    {"time", Member::ts, nullptr},
    {"position", Member::ps, nullptr},
    {"orientation", Member::qs, nullptr},
    {"velocity", Member::vs, &Trajectory::vs},
    {"acceleration", Member::as, &Trajectory::as},
    {"angular_velocity", Member::omegas_world, &Trajectory::omegas_world},
    {"angular_acceleration", Member::domegas_world, &Trajectory::domegas_world},
};
constexpr const char* kValidDatasets =
    "time, position, orientation, velocity, acceleration, angular_velocity, angular_acceleration";

const char* dataset_name(Member member) {
  for (const auto& dataset : kDatasets) {
    if (dataset.member == member) return dataset.name;
  }
  return "";
}

/// Checks the root attributes; returns whether orientation rows are (x, y, z, w).
bool read_root_attributes(hid_t root, const std::string& name) {
  bool has_format = false;
  bool has_version = false;
  bool xyzw = false;
  bool has_order = false;
  const int count = attribute_count(root);
  for (int a = 0; a < count; ++a) {
    const Id opened = open_attribute(root, static_cast<unsigned>(a));
    const hid_t attribute = opened.get();
    const std::string key = attribute_name(attribute);
    const std::string where = fmt::format("{}:/, attribute {}", name, detail::printable(key));
    if (key == "format") {
      const std::string format = read_string_attribute(attribute, where);
      if (format != kFormatName) {
        throw DataError(
            where, fmt::format("format '{}' is not '{}'", detail::printable(format), kFormatName));
      }
      has_format = true;
    } else if (key == "version") {
      const long long version = read_int_attribute(attribute, where);
      if (version > kFormatVersion) {
        throw DataError(where, fmt::format("format version {} is newer than this program reads "
                                           "({})",
                                           version, kFormatVersion));
      }
      if (version < 1) throw DataError(where, fmt::format("invalid format version {}", version));
      has_version = true;
    } else if (key == "quaternion_order") {
      const std::string order = read_string_attribute(attribute, where);
      if (order != "wxyz" && order != "xyzw") {
        throw DataError(where, fmt::format("quaternion order '{}' is neither wxyz nor xyzw",
                                           detail::printable(order)));
      }
      xyzw = order == "xyzw";
      has_order = true;
    } else if (key == "command") {
      read_string_attribute(attribute, where);
    } else {
      throw DataError(where,
                      "unknown root attribute; valid: format, version, quaternion_order, "
                      "command");
    }
  }
  if (!has_format) {
    throw DataError(name, fmt::format("not a trajectory database: the root attribute format='{}' "
                                      "is missing",
                                      kFormatName));
  }
  if (!has_version) throw DataError(name, "the root attribute 'version' is missing");
  if (!has_order) throw DataError(name, "the root attribute 'quaternion_order' is missing");
  return xyzw;
}

Trajectory read_demo(hid_t group, const std::string& demo, const std::string& name, bool xyzw) {
  const std::string group_place = fmt::format("{}:/{}", name, detail::printable(demo));
  if (!is_demo_name(demo)) {
    throw DataError(group_place,
                    fmt::format("a demo group's name is not a demo name ({})", kDemoNameRule));
  }
  Trajectory traj;
  traj.name = demo;
  bool has[std::size(kDatasets)] = {};
  for (const std::string& member : link_names(group)) {
    const std::string where = fmt::format("{}/{}", group_place, detail::printable(member));
    std::size_t k = 0;
    while (k < std::size(kDatasets) && member != kDatasets[k].name) ++k;
    if (k == std::size(kDatasets)) {
      throw DataError(where,
                      fmt::format("unknown member of a demo group; valid: {}", kValidDatasets));
    }
    has[k] = true;
    const DatasetName& dataset = kDatasets[k];
    if (dataset.member == Member::ts) {
      read_doubles(group, member, 0, where, traj.ts);
    } else if (dataset.member == Member::ps) {
      RowsX3 rows;
      read_doubles(group, member, 3, where, rows);
      traj.ps = rows;
    } else if (dataset.member == Member::qs) {
      RowsX4 rows;
      read_doubles(group, member, 4, where, rows);
      traj.qs.reserve(static_cast<std::size_t>(rows.rows()));
      for (Eigen::Index j = 0; j < rows.rows(); ++j) {
        traj.qs.push_back(xyzw ? quat_xyzw(rows(j, 0), rows(j, 1), rows(j, 2), rows(j, 3))
                               : quat_wxyz(rows(j, 0), rows(j, 1), rows(j, 2), rows(j, 3)));
      }
    } else {
      RowsX3 rows;
      read_doubles(group, member, 3, where, rows);
      traj.*dataset.values = MatrixX3(rows);
    }
  }
  for (std::size_t k = 0; k < 3; ++k) {
    if (!has[k]) {
      throw DataError(group_place, fmt::format("missing dataset '{}'", kDatasets[k].name));
    }
  }
  const int count = attribute_count(group);
  for (int a = 0; a < count; ++a) {
    const Id opened = open_attribute(group, static_cast<unsigned>(a));
    const hid_t attribute = opened.get();
    const std::string key = attribute_name(attribute);
    const std::string where = fmt::format("{}, attribute {}", group_place, detail::printable(key));
    if (key != "query") throw DataError(where, "unknown attribute of a demo group; valid: query");
    at(where, [&] {
      const std::vector<hsize_t> dims = dims_of(attribute_space(attribute));
      if (class_of(attribute_type(attribute)) != H5T_FLOAT || dims.size() > 1) {
        throw DataError(where, fmt::format("expected a 1-D array of floating-point numbers, "
                                           "found {}",
                                           shape_text(dims)));
      }
      traj.query.resize(dims.empty() ? 1 : static_cast<Eigen::Index>(dims[0]));
      if (traj.query.size() > 0) {
        check(H5Aread(attribute, native_double(), traj.query.data()), "H5Aread failed");
      }
    });
  }
  return traj;
}

// ---------------------------------------------------------------------------------------------
// Writing. A failed call of libhdf5 throws Hdf5Failure, as in reading.

Id scalar_space() { return checked(H5Screate(H5S_SCALAR), H5Sclose, "H5Screate failed"); }
Id simple_space(int rank, const hsize_t* dims) {
  return checked(H5Screate_simple(rank, dims, nullptr), H5Sclose, "H5Screate_simple failed");
}

// Attribute `key` of `object`, stored as `type` in `space`, its value `data` in memory type
// `memory`.
void write_attribute(hid_t object, const char* key, hid_t type, const Id& space, hid_t memory,
                     const void* data) {
  const hid_t id = H5Acreate2(object, key, type, space.get(), kH5DefaultList, kH5DefaultList);
  if (id <= 0) throw Hdf5Failure("H5Acreate2 failed");
  const Id attribute(id, H5Aclose);
  check(H5Awrite(attribute.get(), memory, data), "H5Awrite failed");
}

void write_string_attribute(hid_t object, const char* key, const std::string& value) {
  const Id type = checked(H5Tcopy(c_s1()), H5Tclose, "H5Tcopy failed");
  check(H5Tset_size(type.get(), kH5Variable), "H5Tset_size failed");
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "H5Tset_cset failed");
  const char* text = value.c_str();
  write_attribute(object, key, type.get(), scalar_space(), type.get(), &text);
}

// Objects are written without their times of creation and modification (which libhdf5 stores
// by default), so that the same database makes the same bytes, whenever it is written.
void untimed(hid_t object_creation) {
  if (H5Pset_obj_track_times(object_creation, false) < 0) {
    throw IoError("cannot set the HDF5 object creation properties");
  }
}

void write_doubles(hid_t group, const char* name, const double* data, hsize_t rows, hsize_t cols) {
  const hsize_t dims[2] = {rows, cols};
  const Id space = simple_space(cols == 0 ? 1 : 2, dims);
  const Id dcpl = property_list(dataset_create_class());
  untimed(dcpl.get());
  const Id dataset = checked(H5Dcreate2(group, name, ieee_f64le(), space.get(), kH5DefaultList,
                                        dcpl.get(), kH5DefaultList),
                             H5Dclose, "H5Dcreate2 failed");
  check(H5Dwrite(dataset.get(), native_double(), kH5All, kH5All, kH5DefaultList, data),
        "H5Dwrite failed");
}

void write_demo(hid_t file, const Trajectory& traj, const std::string& group_name,
                const WriteOptions& options) {
  const Id gcpl = property_list(group_create_class());
  untimed(gcpl.get());
  const hid_t id = H5Gcreate2(file, group_name.c_str(), kH5DefaultList, gcpl.get(), kH5DefaultList);
  if (id < 0) throw IoError(fmt::format("cannot create HDF5 group '{}'", group_name));
  const Id group(id, H5Gclose);
  const auto t = static_cast<hsize_t>(traj.size());
  write_doubles(group.get(), "time", traj.ts.data(), t, 0);
  const RowsX3 ps = traj.ps;
  write_doubles(group.get(), "position", ps.data(), t, 3);
  RowsX4 qs(traj.size(), 4);
  for (Eigen::Index j = 0; j < traj.size(); ++j) {
    const std::array<double, 4> q =
        quat_components(traj.qs[static_cast<std::size_t>(j)], options.quat_order);
    qs.row(j) << q[0], q[1], q[2], q[3];
  }
  write_doubles(group.get(), "orientation", qs.data(), t, 4);
  for (const auto& dataset : kDatasets) {
    if (!dataset.values || !options.derivatives || !(traj.*dataset.values)) continue;
    const RowsX3 rows = *(traj.*dataset.values);
    write_doubles(group.get(), dataset.name, rows.data(), t, 3);
  }
  if (traj.query.size() > 0) {
    const hsize_t n = static_cast<hsize_t>(traj.query.size());
    write_attribute(group.get(), "query", ieee_f64le(), simple_space(1, &n), native_double(),
                    traj.query.data());
  }
}

}  // namespace

namespace {
// The demonstrations of an open file, one group each, handed to `sink` one by one as each is
// read and checked (errors placed in HDF5 terms).
void read_open_file(hid_t file, const std::string& name, const ReadOptions& options,
                    const DemoSink& sink) {
  // A robomimic dataset is told from cdmp's HDF5 here, with the file open once: a second open
  // for detection alone would run libhdf5 on a corrupted file twice, the second time outside
  // any guard's reach of what the first left broken (fuzz/known-libhdf5).
  if (options.layout == TrajectoryFormat::automatic &&
      at(name + ":/", [&] { return is_robomimic_root(file); })) {
    read_robomimic_open(file, name, options, sink);
    return;
  }
  std::vector<std::string> group_names;
  const bool xyzw = at(name + ":/", [&] {
    const Id root = open_group(file, "/");
    group_names = link_names(root.get());
    return read_root_attributes(root.get(), name);
  });
  if (group_names.empty()) throw DataError(name, "no demonstrations (no groups under /)");
  if (options.rate > 0.0) {
    throw UsageError(
        fmt::format("--rate is for files without time stamps; the demos of {} have "
                    "them (dataset time)",
                    name));
  }
  detail::DatabaseCheck check(
      options.validation, [&](std::size_t demo, Member member, Eigen::Index row) -> std::string {
        const std::string& group = group_names[demo];
        if (member == Member::query) return fmt::format("{}:/{}, attribute query", name, group);
        if (row < 0 && member == Member::ts) return fmt::format("{}:/{}", name, group);
        const std::string path = fmt::format("{}:/{}/{}", name, group, dataset_name(member));
        return row < 0 ? path : fmt::format("{}, row {}", path, row);
      });
  for (std::size_t i = 0; i < group_names.size(); ++i) {
    const std::string& demo = group_names[i];
    const std::string where = fmt::format("{}:/{}", name, demo);
    Trajectory traj = at(where, [&] {
      return read_demo(open_member<H5O_TYPE_GROUP>(file, demo, where).get(), demo, name, xyzw);
    });
    traj.ts /= options.time_units_per_second;  // exact for seconds
    check.add(traj, i);
    const Hdf5WatchPause pause;  // the sink's work is not the library's
    sink(i, group_names.size(), std::move(traj));
  }
}

// A sink that keeps every demo, for the readers that return the whole database.
DemoSink collect_into(Database& db) {
  return [&db](std::size_t, std::size_t count, Trajectory&& demo) {
    db.reserve(count);
    db.push_back(std::move(demo));
  };
}
}  // namespace

// The version of libhdf5's headers: the library's own when it is linked statically (the default,
// CDMP_STATIC_HDF5), its soname's series when shared. Not H5get_libversion, which initializes
// the library (1.2 M instructions, a quarter of `cdmp-fit --version`, issue 18).
std::string hdf5_version() {
  return fmt::format("{}.{}.{}", H5_VERS_MAJOR, H5_VERS_MINOR, H5_VERS_RELEASE);
}

Database read_hdf5(const std::string& bytes, const std::string& name, const ReadOptions& options) {
  BorrowedImage borrowed{&bytes};  // outlives `file` and every object opened from it
  const Id file = open_image(bytes, borrowed, name);
  Database db;
  read_open_file(file.get(), name, options, collect_into(db));
  return db;
}

namespace {

// The file access of a file read demo by demo: each demo's object headers are read once, so
// libhdf5's metadata cache (which by default grows towards 32 MB, kept to the end) is held at
// 1 MiB, which bounds libhdf5's part of the heap on a file of many demos (bench/README.md
// "Session 4" has the figures).
Id streaming_access() {
  Id fapl = property_list(file_access_class());
  H5AC_cache_config_t config;
  config.version = H5AC__CURR_CACHE_CONFIG_VERSION;
  if (H5Pget_mdc_config(fapl.get(), &config) < 0) return fapl;
  config.set_initial_size = true;
  config.initial_size = 1 << 20;
  config.min_size = 1 << 20;
  config.max_size = 1 << 20;
  config.incr_mode = H5C_incr__off;
  config.flash_incr_mode = H5C_flash_incr__off;
  config.decr_mode = H5C_decr__off;
  if (H5Pset_mdc_config(fapl.get(), &config) < 0) return property_list(file_access_class());
  return fapl;
}

}  // namespace

Database read_hdf5_file(const std::string& path, const std::string& name,
                        const ReadOptions& options) {
  Database db;
  read_hdf5_file_each(path, name, options, collect_into(db));
  return db;
}

void read_hdf5_file_each(const std::string& path, const std::string& name,
                         const ReadOptions& options, const DemoSink& sink) {
  quiet_hdf5();
  Id file;
  try {
    file = checked(H5Fopen(path.c_str(), H5F_ACC_RDONLY, streaming_access().get()), H5Fclose,
                   "H5Fopen failed");
  } catch (const Hdf5Failure&) {
    throw DataError(name, "not a readable HDF5 file (truncated or corrupted?)");
  }
  read_open_file(file.get(), name, options, sink);
}

namespace {

// The group name of every demo of `db`, checked for what HDF5 and the format need (a valid name,
// members of one length). An unnamed demo (a CSV without a demo column) gets its place's name.
std::vector<std::string> checked_group_names(const Database& db) {
  if (db.empty()) throw DataError("", "no demonstrations to write");
  std::vector<std::string> group_names;
  for (std::size_t i = 0; i < db.size(); ++i) {
    const Trajectory& traj = db[i];
    const std::string& demo = traj.name;
    if (demo == "." || demo.find('/') != std::string::npos ||
        (!demo.empty() && !is_demo_name(demo))) {
      throw DataError("", fmt::format("demo '{}' cannot be an HDF5 group name (no '/', not '.', "
                                      "{})",
                                      detail::printable(demo), kDemoNameRule));
    }
    group_names.push_back(demo.empty() ? fmt::format("demo_{}", i) : demo);
    bool ok =
        traj.ps.rows() == traj.size() && static_cast<Eigen::Index>(traj.qs.size()) == traj.size();
    for (const auto& dataset : kDatasets) {
      ok = ok && (!dataset.values || !(traj.*dataset.values) ||
                  (traj.*dataset.values)->rows() == traj.size());
    }
    if (!ok) {
      throw DataError("", fmt::format("demo {} ('{}'): members of different lengths", i,
                                      detail::printable(demo)));
    }
  }
  return group_names;
}

// The file creation properties of every file written: links in creation order, so that demos
// read back in the order written, and no times.
Id creation_order() {
  Id fcpl = property_list(file_create_class());
  if (H5Pset_link_creation_order(fcpl.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED) < 0) {
    throw IoError("cannot set the HDF5 file creation properties");
  }
  untimed(fcpl.get());  // the root group
  return fcpl;
}

// The root attributes and every demo of `db` into the open, empty `file`.
void write_contents(hid_t file, const Database& db, const std::vector<std::string>& group_names,
                    const WriteOptions& options) {
  const Id root = open_group(file, "/");
  write_string_attribute(root.get(), "format", kFormatName);
  const int version = static_cast<int>(kFormatVersion);
  write_attribute(root.get(), "version", native_int(), scalar_space(), native_int(), &version);
  write_string_attribute(root.get(), "quaternion_order",
                         options.quat_order == QuatOrder::xyzw ? "xyzw" : "wxyz");
  if (!options.provenance.empty()) {
    write_string_attribute(root.get(), "command",
                           fmt::format("{}", fmt::join(options.provenance, "\n")));
  }
  for (std::size_t i = 0; i < db.size(); ++i) {
    write_demo(file, db[i], group_names[i], options);
  }
}

}  // namespace

std::string format_hdf5(const Database& db, const WriteOptions& options) {
  quiet_hdf5();
  const std::vector<std::string> group_names = checked_group_names(db);
  try {
    // The core driver grows its buffer by `increment` with a copy each time: start it at about
    // the size of the data so that it grows once or twice, not once per MiB.
    std::size_t doubles = 0;
    for (const Trajectory& traj : db) {
      doubles += static_cast<std::size_t>(traj.size()) * (1 + 3 + 4 + 4 * 3) +
                 static_cast<std::size_t>(traj.query.size());
    }
    const std::size_t increment = doubles * sizeof(double) + (std::size_t{1} << 20);
    const Id fapl = property_list(file_access_class());
    // No backing store: the file exists only as the image taken below.
    H5Pset_fapl_core(fapl.get(), increment, false);
    const Id file =
        checked(H5Fcreate(image_name().c_str(), H5F_ACC_EXCL, creation_order().get(), fapl.get()),
                H5Fclose, "H5Fcreate failed");
    write_contents(file.get(), db, group_names, options);
    check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "H5Fflush failed");
    const ssize_t size = H5Fget_file_image(file.get(), nullptr, 0);
    if (size < 0) throw IoError("cannot take the image of the HDF5 file");
    std::string image(static_cast<std::size_t>(size), '\0');
    if (H5Fget_file_image(file.get(), image.data(), image.size()) != size) {
      throw IoError("cannot take the image of the HDF5 file");
    }
    return image;
  } catch (const Hdf5Failure& e) {
    throw IoError(fmt::format("cannot write HDF5: {}", e.what()));
  }
}

void write_hdf5_file(const std::string& path, const Database& db, const WriteOptions& options,
                     const std::string& name) {
  quiet_hdf5();
  const std::vector<std::string> group_names = checked_group_names(db);
  try {
    Id file =
        checked(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, creation_order().get(), kH5DefaultList),
                H5Fclose, "H5Fcreate failed");
    write_contents(file.get(), db, group_names, options);
    // A failure to write the last blocks is an error here, not lost in a destructor.
    check(file.reset(), "H5Fclose failed");
  } catch (const Hdf5Failure& e) {
    throw IoError(fmt::format("cannot write HDF5 {}: {}", name.empty() ? path : name, e.what()));
  }
}

}  // namespace cdmp::io
