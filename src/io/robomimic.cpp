// robomimic HDF5 datasets (man/cdmp-formats.5, "ROBOMIMIC DATASETS"): the end-effector poses of
// each demonstration, data/demo_N/obs/robot0_eef_pos (T x 3) and robot0_eef_quat (T x 4, in the
// order x, y, z, w as robosuite writes it). The datasets hold no time stamps: sample j is at
// j / rate, robomimic's 20 Hz unless ReadOptions::rate says otherwise. Demos are named by their
// groups and taken in numerical order (demo_2 before demo_10); everything else in the file
// (actions, states, images, masks) is left unread.
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <utility>

#include "cdmp/detail/printable.hpp"
#include "cdmp/detail/trajectory_validation.hpp"
#include "cdmp/error.hpp"
#include "cdmp/io/trajectory_io.hpp"
#include "hdf5_detail.hpp"

namespace cdmp::io {

using namespace hdf5_detail;

namespace {

using RowsX3 = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;  // (T x 3) as stored
using RowsX4 = Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>;  // (T x 4) as stored

constexpr const char* kPosition = "obs/robot0_eef_pos";
constexpr const char* kQuaternion = "obs/robot0_eef_quat";
// A dataset may store its numbers compressed, but not this many times smaller: a larger claim is
// a corrupted or hostile shape, refused before its rows are allocated.
constexpr hsize_t kMaxCompression = 1024;
constexpr hsize_t kSmallData = hsize_t{1} << 20;  // bytes any dataset may claim

}  // namespace

bool hdf5_detail::is_robomimic_root(hid_t file) {
  const Id root = open_group(file, "/");
  return !attribute_exists(root.get(), "format") && link_exists(root.get(), "data") &&
         child_type(root.get(), "data") == H5O_TYPE_GROUP;
}

namespace {

// The demo groups of data/, by their number N of demo_N.
std::vector<std::string> demo_groups(hid_t data, const std::string& where) {
  std::vector<std::pair<unsigned long long, std::string>> numbered;
  for (std::string& name : link_names(data)) {
    unsigned long long number = 0;
    const char* digits = name.c_str() + 5;
    const char* end = name.c_str() + name.size();
    const bool ok = name.size() > 5 && name.compare(0, 5, "demo_") == 0 &&
                    std::from_chars(digits, end, number).ptr == end;
    if (!ok) {
      throw DataError(fmt::format("{}/{}", where, detail::printable(name)),
                      "not a demo group (robomimic names them demo_0, demo_1, ...)");
    }
    numbered.emplace_back(number, std::move(name));
  }
  if (numbered.empty()) throw DataError(where, "no demonstrations (no groups demo_N)");
  std::stable_sort(numbered.begin(), numbered.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> names;
  for (auto& entry : numbered) names.push_back(std::move(entry.second));
  return names;
}

// Refuses a dataset whose shape claims far more numbers than it stores (see kMaxCompression).
void check_claim(hid_t group, const std::string& name, const std::string& where) {
  const Id dataset = open_member<H5O_TYPE_DATASET>(group, name, where);
  hsize_t elements = 1;
  for (hsize_t dim : dims_of(dataset_space(dataset.get()))) {
    if (dim != 0 && elements > (hsize_t{1} << 40) / dim) {
      throw DataError(where, "a dataset shape too large to be a recording");
    }
    elements *= dim;
  }
  const hsize_t stored = H5Dget_storage_size(dataset.get());
  if (elements * sizeof(double) > kSmallData &&
      elements * sizeof(double) / kMaxCompression > stored) {
    throw DataError(where, fmt::format("a shape of {} numbers with {} bytes stored: corrupted",
                                       elements, stored));
  }
}

Trajectory read_demo(hid_t group, const std::string& demo, const std::string& place, double rate) {
  Trajectory traj;
  traj.name = demo;
  const std::string pos_place = fmt::format("{}/{}", place, kPosition);
  const std::string quat_place = fmt::format("{}/{}", place, kQuaternion);
  RowsX3 ps;
  RowsX4 qs;
  check_claim(group, kPosition, pos_place);
  read_doubles(group, kPosition, 3, pos_place, ps);
  check_claim(group, kQuaternion, quat_place);
  read_doubles(group, kQuaternion, 4, quat_place, qs);
  if (qs.rows() != ps.rows()) {
    throw DataError(place, fmt::format("{} has {} rows, {} has {}", kPosition, ps.rows(),
                                       kQuaternion, qs.rows()));
  }
  traj.ps = ps;
  traj.qs.reserve(static_cast<std::size_t>(qs.rows()));
  for (Eigen::Index j = 0; j < qs.rows(); ++j) {
    traj.qs.push_back(quat_xyzw(qs(j, 0), qs(j, 1), qs(j, 2), qs(j, 3)));
  }
  traj.ts.resize(ps.rows());
  for (Eigen::Index j = 0; j < ps.rows(); ++j) traj.ts(j) = static_cast<double>(j) / rate;
  return traj;
}

}  // namespace

void hdf5_detail::read_robomimic_open(hid_t file, const std::string& name,
                                      const ReadOptions& options, const DemoSink& sink) {
  const std::string data_place = name + ":/data";
  std::vector<std::string> demos;
  const Id data = at(data_place, [&] {
    if (!is_robomimic_root(file)) {
      throw DataError(name, "not a robomimic dataset (a group /data, no root attribute format)");
    }
    Id group = open_group(file, "data");
    demos = demo_groups(group.get(), data_place);
    return group;
  });
  const double rate = options.rate > 0.0 ? options.rate : kRobomimicRate;
  detail::DatabaseCheck check(
      options.validation,
      [&](std::size_t demo, detail::Member member, Eigen::Index row) -> std::string {
        const std::string group = fmt::format("{}/{}", data_place, demos[demo]);
        if (row < 0) return group;
        const char* dataset = member == detail::Member::qs ? kQuaternion : kPosition;
        return fmt::format("{}/{}, row {}", group, dataset, row);
      });
  for (std::size_t i = 0; i < demos.size(); ++i) {
    const std::string place = fmt::format("{}/{}", data_place, detail::printable(demos[i]));
    Trajectory traj = at(place, [&] {
      return read_demo(open_member<H5O_TYPE_GROUP>(data.get(), demos[i], place).get(), demos[i],
                       place, rate);
    });
    check.add(traj, i);
    const Hdf5WatchPause pause;  // the sink's work is not the library's
    sink(i, demos.size(), std::move(traj));
  }
}

Database read_robomimic(const std::string& bytes, const std::string& name,
                        const ReadOptions& options) {
  BorrowedImage borrowed{&bytes};  // outlives `file` and every object opened from it
  const Id file = open_image(bytes, borrowed, name);
  Database db;
  read_robomimic_open(file.get(), name, options,
                      [&db](std::size_t, std::size_t count, Trajectory&& demo) {
                        db.reserve(count);
                        db.push_back(std::move(demo));
                      });
  return db;
}

void read_robomimic_file_each(const std::string& path, const std::string& name,
                              const ReadOptions& options, const DemoSink& sink) {
  quiet_hdf5();
  Id file;
  try {
    file =
        checked(H5Fopen(path.c_str(), H5F_ACC_RDONLY, kH5DefaultList), H5Fclose, "H5Fopen failed");
  } catch (const Hdf5Failure&) {
    throw DataError(name, "not a readable HDF5 file (truncated or corrupted?)");
  }
  read_robomimic_open(file.get(), name, options, sink);
}

}  // namespace cdmp::io
