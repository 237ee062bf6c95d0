// Trajectory HDF5: bit-exact round trips in memory and through a file, and clear errors for
// files of the wrong layout, of another format or version, truncated or garbage. Malformed files
// are built here with HDF5's C API, independently of the writer under test.
#include <signal.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <random>
#include <thread>
#include <utility>

#include "cdmp/error.hpp"
#include "cdmp/io/trajectory_io.hpp"
#include "common/hdf5_deadline.hpp"
#include "common/sanitizers.hpp"

// HDF5's macros (H5P_DEFAULT, ...) expand to C casts.
#pragma GCC diagnostic ignored "-Wold-style-cast"
#include <hdf5.h>

using Catch::Matchers::Contains;
using Catch::Matchers::Equals;
using Catch::Matchers::StartsWith;
using cdmp::DataError;
using cdmp::Trajectory;

namespace {

/// An HDF5 file built in memory with the C API, for files the writer would never make.
class MemoryFile {
 public:
  MemoryFile() {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    H5Pset_fapl_core(fapl, 1 << 16, 0);
    static int counter = 0;
    const std::string name = "test-io-hdf5-" + std::to_string(counter++) + ".h5";
    file_ = H5Fcreate(name.c_str(), H5F_ACC_EXCL, H5P_DEFAULT, fapl);
    H5Pclose(fapl);
    REQUIRE(file_ >= 0);
  }
  ~MemoryFile() { H5Fclose(file_); }
  MemoryFile(const MemoryFile&) = delete;
  MemoryFile& operator=(const MemoryFile&) = delete;

  void string_attribute(const char* object, const char* key, const std::string& value) {
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, H5T_VARIABLE);
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t attr =
        H5Acreate_by_name(file_, object, key, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const char* text = value.c_str();
    REQUIRE(H5Awrite(attr, type, &text) >= 0);
    H5Aclose(attr);
    H5Sclose(space);
    H5Tclose(type);
  }
  void int_attribute(const char* object, const char* key, int value) {
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t attr = H5Acreate_by_name(file_, object, key, H5T_NATIVE_INT, space, H5P_DEFAULT,
                                         H5P_DEFAULT, H5P_DEFAULT);
    REQUIRE(H5Awrite(attr, H5T_NATIVE_INT, &value) >= 0);
    H5Aclose(attr);
    H5Sclose(space);
  }
  void scalar_attribute(const char* object, const char* key, double value) {
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t attr = H5Acreate_by_name(file_, object, key, H5T_IEEE_F64LE, space, H5P_DEFAULT,
                                         H5P_DEFAULT, H5P_DEFAULT);
    REQUIRE(H5Awrite(attr, H5T_NATIVE_DOUBLE, &value) >= 0);
    H5Aclose(attr);
    H5Sclose(space);
  }
  void root_attributes(int version = 1) {
    string_attribute("/", "format", "cdmp-trajectories");
    int_attribute("/", "version", version);
    string_attribute("/", "quaternion_order", "wxyz");
  }
  void group(const char* path) {
    const hid_t g = H5Gcreate2(file_, path, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    REQUIRE(g >= 0);
    H5Gclose(g);
  }
  /// A dataset of `rows` x `cols` (cols 0: 1-D) doubles, filled by `value(row, col)`.
  template <typename Fill>
  void dataset(const char* path, hsize_t rows, hsize_t cols, Fill value) {
    std::vector<double> data;
    for (hsize_t r = 0; r < rows; ++r) {
      for (hsize_t c = 0; c < std::max<hsize_t>(cols, 1); ++c) data.push_back(value(r, c));
    }
    const hsize_t dims[2] = {rows, cols};
    const hid_t space = H5Screate_simple(cols == 0 ? 1 : 2, dims, nullptr);
    const hid_t set =
        H5Dcreate2(file_, path, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    REQUIRE(H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) >= 0);
    H5Dclose(set);
    H5Sclose(space);
  }
  /// A valid demo group: T samples at 10 Hz, identity orientation.
  void demo(const std::string& name, hsize_t t = 10) {
    group(name.c_str());
    dataset((name + "/time").c_str(), t, 0, [](hsize_t r, hsize_t) { return 0.1 * double(r); });
    dataset((name + "/position").c_str(), t, 3, [](hsize_t, hsize_t) { return 0.0; });
    dataset((name + "/orientation").c_str(), t, 4,
            [](hsize_t, hsize_t c) { return c == 0 ? 1.0 : 0.0; });
  }
  std::string image() {
    REQUIRE(H5Fflush(file_, H5F_SCOPE_GLOBAL) >= 0);
    const ssize_t size = H5Fget_file_image(file_, nullptr, 0);
    REQUIRE(size > 0);
    std::string bytes(static_cast<std::size_t>(size), '\0');
    REQUIRE(H5Fget_file_image(file_, bytes.data(), bytes.size()) == size);
    return bytes;
  }

 private:
  hid_t file_ = -1;
};

std::string error_of(const std::string& bytes) {
  try {
    cdmp::io::read_hdf5(bytes, "db.h5", {});
  } catch (const DataError& e) {
    return e.what();
  }
  return "(no error)";
}

bool same_bits(const double* a, const double* b, Eigen::Index n) {
  if (n == 0) return true;  // empty members may have null data pointers
  return std::memcmp(a, b, static_cast<std::size_t>(n) * sizeof(double)) == 0;
}

void require_same_bits(const cdmp::Database& a, const cdmp::Database& b) {
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    INFO("demo " << i);
    CHECK(a[i].name == b[i].name);
    REQUIRE(a[i].query.size() == b[i].query.size());
    CHECK(same_bits(a[i].query.data(), b[i].query.data(), a[i].query.size()));
    REQUIRE(a[i].size() == b[i].size());
    CHECK(same_bits(a[i].ts.data(), b[i].ts.data(), a[i].size()));
    CHECK(same_bits(a[i].ps.data(), b[i].ps.data(), a[i].ps.size()));
    for (std::size_t j = 0; j < a[i].qs.size(); ++j) {
      CHECK(same_bits(a[i].qs[j].coeffs().data(), b[i].qs[j].coeffs().data(), 4));
    }
    const std::optional<cdmp::MatrixX3> Trajectory::*members[] = {
        &Trajectory::vs, &Trajectory::as, &Trajectory::omegas_world, &Trajectory::domegas_world};
    for (auto member : members) {
      REQUIRE((a[i].*member).has_value() == (b[i].*member).has_value());
      if (a[i].*member) {
        CHECK(same_bits((a[i].*member)->data(), (b[i].*member)->data(), (a[i].*member)->size()));
      }
    }
  }
}

/// Three demos named out of alphabetical order, with queries and some derivatives.
cdmp::Database sample_database() {
  std::mt19937_64 rng(42);  // fixed seed
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  cdmp::Database db;
  const char* names[] = {"zeta", "alpha", "mid"};
  for (int d = 0; d < 3; ++d) {
    Trajectory traj;
    traj.name = names[d];
    const Eigen::Index t = 20 + d;
    traj.ts.resize(t);
    traj.ps.resize(t, 3);
    for (Eigen::Index j = 0; j < t; ++j) {
      traj.ts(j) = 0.01 * static_cast<double>(j) + (j == 0 ? -0.0 : 1e-300);
      for (int k = 0; k < 3; ++k) traj.ps(j, k) = uniform(rng) * 1e-3;
      traj.qs.push_back(
          cdmp::quat_wxyz(uniform(rng), uniform(rng), uniform(rng), uniform(rng)).normalized());
    }
    if (d != 1) traj.query = Eigen::Vector2d(uniform(rng), 5e-324);
    if (d == 0) traj.vs = cdmp::MatrixX3::Random(t, 3);
    if (d == 2) traj.domegas_world = cdmp::MatrixX3::Constant(t, 3, -0.0);
    db.push_back(traj);
  }
  return db;
}

cdmp::io::WriteOptions hdf5_options() {
  cdmp::io::WriteOptions options;
  options.format = cdmp::io::TrajectoryFormat::hdf5;
  options.provenance = {"test_io_hdf5 --seed 42"};
  return options;
}

}  // namespace

TEST_CASE("HDF5 round trip in memory is bit-identical and keeps the demo order", "[io_hdf5]") {
  const cdmp::Database db = sample_database();
  const std::string bytes = cdmp::io::format_hdf5(db, hdf5_options());
  CHECK(cdmp::io::detect_format(bytes) == cdmp::io::TrajectoryFormat::hdf5);
  const cdmp::Database back = cdmp::io::read_trajectories_from_bytes(bytes, "mem.h5");
  require_same_bits(db, back);
  cdmp::io::WriteOptions no_derivatives = hdf5_options();
  no_derivatives.derivatives = false;
  const auto bare = cdmp::io::read_hdf5(cdmp::io::format_hdf5(db, no_derivatives), "m.h5", {});
  CHECK_FALSE(bare[0].vs);
  CHECK_FALSE(bare[2].domegas_world);
}

TEST_CASE("HDF5 round trip through a file", "[io_hdf5]") {
  const cdmp::Database db = sample_database();
  const std::string path = "test_io_hdf5_roundtrip.h5";
  cdmp::io::WriteOptions options = hdf5_options();
  options.format = cdmp::io::TrajectoryFormat::automatic;  // resolved by the name
  cdmp::io::write_trajectories(path, db, options);
  require_same_bits(db, cdmp::io::read_trajectories(path));
  std::remove(path.c_str());
}

namespace {

// Files, groups, datasets and attributes libhdf5 has open in this process (not the datatypes:
// the C++ API keeps its predefined types open for good).
long open_hdf5_objects() {
  return static_cast<long>(
      H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_FILE | H5F_OBJ_GROUP | H5F_OBJ_DATASET | H5F_OBJ_ATTR));
}

}  // namespace

TEST_CASE("HDF5 written by path (no image in memory) reads as the image does, atomically",
          "[io_hdf5]") {
  const cdmp::Database db = sample_database();
  const std::string path = "test_io_hdf5_direct.h5";
  cdmp::io::write_hdf5_file(path, db, hdf5_options());
  // Everything it opened is closed, so the file is complete on disk before it is renamed (an
  // object left open keeps libhdf5 from closing the file until the process ends).
  CHECK(open_hdf5_objects() == 0);
  require_same_bits(cdmp::io::read_hdf5(cdmp::io::format_hdf5(db, hdf5_options()), "m.h5", {}),
                    cdmp::io::read_trajectories(path));
  // write_trajectories goes through a temporary file: a database that cannot be written leaves
  // the existing file as it was and no temporary file.
  const auto size_of = [](const std::string& p) { return std::filesystem::file_size(p); };
  const auto before = size_of(path);
  cdmp::Database bad = db;
  bad[1].name = "a/b";
  cdmp::io::WriteOptions options = hdf5_options();
  options.format = cdmp::io::TrajectoryFormat::automatic;
  CHECK_THROWS_AS(cdmp::io::write_trajectories(path, bad, options), cdmp::DataError);
  CHECK(size_of(path) == before);
  require_same_bits(db, cdmp::io::read_trajectories(path));
  for (const auto& entry : std::filesystem::directory_iterator(".")) {
    CHECK(entry.path().filename().string().rfind(".test_io_hdf5_direct.h5.tmp", 0) ==
          std::string::npos);
  }
  CHECK_THROWS_AS(cdmp::io::write_trajectories("no_such_folder/x.h5", db, options), cdmp::IoError);
  cdmp::io::write_trajectories(path, db, options);
  CHECK(open_hdf5_objects() == 0);
  const std::string image = cdmp::io::format_hdf5(db, hdf5_options());
  CHECK(open_hdf5_objects() == 0);
  std::remove(path.c_str());
}

TEST_CASE("HDF5 by path (HDF5's file driver) reads what the in-memory reader reads", "[io_hdf5]") {
  const cdmp::Database db = sample_database();
  const std::string bytes = cdmp::io::format_hdf5(db, hdf5_options());
  const std::string path = "test_io_hdf5_by_path.h5";
  const auto write = [&](const std::string& content) {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    REQUIRE(f != nullptr);
    REQUIRE(std::fwrite(content.data(), 1, content.size(), f) == content.size());
    REQUIRE(std::fclose(f) == 0);
  };
  write(bytes);
  require_same_bits(cdmp::io::read_hdf5(bytes, "m.h5", {}),
                    cdmp::io::read_hdf5_file(path, path, {}));
  // Truncated on disk: the same one-line DataError naming the file, by either entry point.
  for (std::size_t cut : {std::size_t{8}, std::size_t{100}, bytes.size() / 2, bytes.size() - 1}) {
    INFO("cut at " << cut);
    write(bytes.substr(0, cut));
    CHECK_THROWS_AS(cdmp::io::read_trajectories(path), DataError);
    try {
      cdmp::io::read_trajectories(path);
    } catch (const DataError& e) {
      CHECK_THAT(e.what(),
                 StartsWith(path + ": not a readable HDF5 file") || StartsWith(path + ":/"));
    }
  }
  std::remove(path.c_str());
}

TEST_CASE("HDF5 writer names unnamed demos and rejects names that are no group name", "[io_hdf5]") {
  cdmp::Database db = sample_database();
  db[1].name = "";
  CHECK(cdmp::io::read_hdf5(cdmp::io::format_hdf5(db, {}), "x.h5", {})[1].name == "demo_1");
  db[1].name = "a/b";
  CHECK_THROWS_AS(cdmp::io::format_hdf5(db, {}), DataError);
  CHECK_THROWS_AS(cdmp::io::format_hdf5({}, {}), DataError);
}

TEST_CASE("HDF5 files written elsewhere: name order, xyzw, 1-D query", "[io_hdf5]") {
  MemoryFile file;  // no creation order tracked: demos come in name order
  file.string_attribute("/", "format", "cdmp-trajectories");
  file.int_attribute("/", "version", 1);
  file.string_attribute("/", "quaternion_order", "xyzw");
  file.demo("b", 3);
  file.demo("a", 4);
  file.scalar_attribute("a", "query", 0.25);  // h5py writes a scalar for f.attrs['query'] = 0.25
  const auto db = cdmp::io::read_hdf5(file.image(), "other.h5", {});
  REQUIRE(db.size() == 2);
  CHECK(db[0].name == "a");
  CHECK(db[1].name == "b");
  CHECK(db[0].query == Eigen::VectorXd::Constant(1, 0.25));
  CHECK(db[1].query.size() == 0);
  // Rows (1, 0, 0, 0) read as x y z w: the quaternion (w, x, y, z) = (0, 1, 0, 0).
  CHECK(cdmp::to_wxyz(db[0].qs[0]) == Eigen::Vector4d(0, 1, 0, 0));
}

TEST_CASE("HDF5 wrong layouts name the object", "[io_hdf5]") {
  {
    MemoryFile file;
    file.root_attributes();
    file.group("demo_03");
    file.dataset("demo_03/time", 10, 0, [](hsize_t r, hsize_t) { return double(r); });
    file.dataset("demo_03/position", 10, 3, [](hsize_t, hsize_t) { return 0.0; });
    file.dataset("demo_03/orientation", 10, 3, [](hsize_t, hsize_t) { return 0.0; });
    CHECK_THAT(error_of(file.image()),
               Equals("db.h5:/demo_03/orientation: expected shape (T x 4), found (10 x 3)"));
  }
  {
    MemoryFile file;
    file.root_attributes();
    file.group("d");
    file.dataset("d/time", 10, 2, [](hsize_t r, hsize_t) { return double(r); });
    CHECK_THAT(error_of(file.image()), Equals("db.h5:/d/time: expected shape (T), found (10 x 2)"));
  }
  {
    MemoryFile file;
    file.root_attributes();
    file.group("d");
    file.dataset("d/time", 10, 0, [](hsize_t r, hsize_t) { return double(r); });
    file.dataset("d/position", 9, 3, [](hsize_t, hsize_t) { return 0.0; });
    file.dataset("d/orientation", 10, 4, [](hsize_t, hsize_t c) { return c == 0 ? 1.0 : 0.0; });
    CHECK_THAT(error_of(file.image()),
               Equals("db.h5:/d/position: position has 9 samples, time has 10"));
  }
  {
    MemoryFile file;
    file.root_attributes();
    file.group("d");
    file.dataset("d/time", 5, 0, [](hsize_t r, hsize_t) { return double(r); });
    file.dataset("d/position", 5, 3, [](hsize_t, hsize_t) { return 0.0; });
    file.dataset("d/orientation", 5, 4,
                 [](hsize_t r, hsize_t c) { return c == 0 ? (r == 3 ? 2.0 : 1.0) : 0.0; });
    CHECK_THAT(error_of(file.image()),
               Equals("db.h5:/d/orientation, row 3: quaternion norm 2 is not 1 (tolerance 0.01; "
                      "a larger --norm-tolerance normalizes it)"));
  }
  {
    MemoryFile file;
    file.root_attributes();
    file.demo("d");
    file.dataset("d/speed", 10, 0, [](hsize_t, hsize_t) { return 0.0; });
    CHECK_THAT(error_of(file.image()),
               StartsWith("db.h5:/d/speed: unknown member of a demo group; valid: time,"));
  }
  {
    MemoryFile file;
    file.root_attributes();
    file.group("d");
    file.dataset("d/time", 10, 0, [](hsize_t r, hsize_t) { return double(r); });
    CHECK_THAT(error_of(file.image()), Equals("db.h5:/d: missing dataset 'position'"));
  }
  {
    MemoryFile file;
    file.root_attributes();
    file.demo("d");
    file.dataset("loose", 3, 0, [](hsize_t, hsize_t) { return 0.0; });
    CHECK_THAT(error_of(file.image()),
               Equals("db.h5:/loose: expected a group (one per demonstration)"));
  }
  {
    MemoryFile file;
    file.root_attributes();
    file.group("d");
    file.dataset("d/time", 10, 0, [](hsize_t r, hsize_t) { return double(r); });
    file.group("d/position");  // a group where a dataset belongs
    CHECK_THAT(error_of(file.image()), Equals("db.h5:/d/position: expected a dataset"));
  }
  {
    MemoryFile file;
    file.root_attributes();
    CHECK_THAT(error_of(file.image()), Equals("db.h5: no demonstrations (no groups under /)"));
  }
}

TEST_CASE("HDF5 of another format or a newer version", "[io_hdf5]") {
  {
    MemoryFile file;
    file.root_attributes(2);
    file.demo("d");
    CHECK_THAT(error_of(file.image()),
               Equals("db.h5:/, attribute version: format version 2 is newer than this program "
                      "reads (1)"));
  }
  {
    MemoryFile file;
    file.demo("d");
    CHECK_THAT(error_of(file.image()),
               Equals("db.h5: not a trajectory database: the root attribute "
                      "format='cdmp-trajectories' is missing"));
  }
  {
    MemoryFile file;
    file.string_attribute("/", "format", "robomimic");
    CHECK_THAT(error_of(file.image()),
               Equals("db.h5:/, attribute format: format 'robomimic' is not 'cdmp-trajectories'"));
  }
}

TEST_CASE("HDF5 truncated or garbage bytes give a DataError, never a crash", "[io_hdf5]") {
  const std::string bytes = cdmp::io::format_hdf5(sample_database(), hdf5_options());
  const std::size_t cuts[] = {
      8, 64, 100, 512, bytes.size() / 3, bytes.size() / 2, bytes.size() - 100, bytes.size() - 1};
  for (std::size_t cut : cuts) {
    INFO("cut at " << cut << " of " << bytes.size());
    CHECK_THROWS_AS(cdmp::io::read_hdf5(bytes.substr(0, cut), "db.h5", {}), DataError);
  }
  std::mt19937 rng(7);  // fixed seed
  std::string garbage = bytes.substr(0, 8);
  for (int k = 0; k < 4096; ++k) garbage += static_cast<char>(rng() & 0xff);
  CHECK_THAT(error_of(garbage), StartsWith("db.h5: not a readable HDF5 file"));
  // Flipped bytes inside a valid file.
  for (std::size_t at : {std::size_t{600}, bytes.size() / 2, bytes.size() - 50}) {
    std::string damaged = bytes;
    for (std::size_t k = at; k < at + 32 && k < damaged.size(); ++k) damaged[k] = '\x5a';
    INFO("damaged at " << at);
    // Damage in unused space may go unnoticed; anything else must be a DataError (another
    // exception fails the test, a crash ends it).
    try {
      cdmp::io::read_hdf5(damaged, "db.h5", {});
    } catch (const DataError& e) {
      CHECK_THAT(e.what(), StartsWith("db.h5"));
    }
  }
}

namespace {
// Runs `body` in a child process with stderr on a pipe; returns its exit status (-1: killed after
// 20 s, as a guard that never fires would hang) and what it wrote to stderr.
std::pair<int, std::string> in_child(const std::function<void()>& body) {
  int pipe_fds[2];
  REQUIRE(::pipe(pipe_fds) == 0);
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    ::dup2(pipe_fds[1], STDERR_FILENO);
    ::close(pipe_fds[0]);
    body();
    ::_exit(0);
  }
  ::close(pipe_fds[1]);
  int status = 0;
  int result = -1;
  for (int waited = 0; waited < 200; ++waited) {
    if (::waitpid(child, &status, WNOHANG) == child) {
      result = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (result == -1) {
    ::kill(child, SIGKILL);
    ::waitpid(child, &status, 0);
  }
  std::string text;
  char buffer[512];
  for (ssize_t got; (got = ::read(pipe_fds[0], buffer, sizeof buffer)) > 0;)
    text.append(buffer, got);
  ::close(pipe_fds[0]);
  return {result, text};
}
}  // namespace

TEST_CASE("Hdf5Deadline ends a read that does not return, with one line naming the file",
          "[io_hdf5]") {
  // A stand-in for libhdf5 looping in a corrupted global heap: a call that never returns.
  const auto [status, text] = in_child([] {
    const cdmp::cli::Hdf5Deadline deadline("loop.h5", 1);
    for (;;) ::pause();
  });
  CHECK(status == 1);
  CHECK_THAT(text, Contains("error: loop.h5: the HDF5 library did not finish reading this file "
                            "in 1 s"));
  CHECK(std::count(text.begin(), text.end(), '\n') == 1);
  // A read that returns in time: the alarm is cancelled and the process goes on.
  const auto [quick_status, quick_text] = in_child([] {
    { const cdmp::cli::Hdf5Deadline deadline("quick.h5", 1); }
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  });
  CHECK(quick_status == 0);
  CHECK(quick_text.empty());
  CHECK(cdmp::cli::Hdf5Deadline::seconds_for(0) == 30);
  CHECK(cdmp::cli::Hdf5Deadline::seconds_for(1'000'000'000) == 130);
}

TEST_CASE("detect_format looks at the content, never the name", "[io_hdf5]") {
  const std::string signature("\x89HDF\r\n\x1a\n", 8);
  using cdmp::io::TrajectoryFormat;
  CHECK(cdmp::io::detect_format(signature + "rest") == TrajectoryFormat::hdf5);
  CHECK(cdmp::io::detect_format(std::string(512, ' ') + signature) == TrajectoryFormat::hdf5);
  CHECK(cdmp::io::detect_format(std::string(2048, '\0') + signature) == TrajectoryFormat::hdf5);
  CHECK(cdmp::io::detect_format(std::string(100, ' ') + signature) == TrajectoryFormat::csv);
  CHECK(cdmp::io::detect_format(std::string(1000, ' ') + signature) == TrajectoryFormat::csv);
  CHECK(cdmp::io::detect_format("t,px,py,pz,qw,qx,qy,qz\n") == TrajectoryFormat::csv);
  CHECK(cdmp::io::detect_format("") == TrajectoryFormat::csv);
  CHECK(cdmp::io::detect_format(signature.substr(0, 7)) == TrajectoryFormat::csv);
}

TEST_CASE("for_each_trajectory hands over what read_trajectories returns, demo by demo",
          "[io_hdf5]") {
  for (const auto format : {cdmp::io::TrajectoryFormat::hdf5, cdmp::io::TrajectoryFormat::csv}) {
    const bool hdf5 = format == cdmp::io::TrajectoryFormat::hdf5;
    cdmp::Database db = sample_database();
    if (!hdf5) db[1].query = Eigen::Vector2d(0.5, -0.5);  // CSV: one query dimension for all
    INFO((hdf5 ? "HDF5" : "CSV"));
    const std::string path = hdf5 ? "test_io_each.h5" : "test_io_each.csv";
    cdmp::io::WriteOptions options = hdf5_options();
    options.format = format;
    cdmp::io::write_trajectories(path, db, options);
    cdmp::Database handed;
    std::vector<std::size_t> indices;
    cdmp::io::for_each_trajectory(path, {}, [&](std::size_t i, std::size_t count, Trajectory&& t) {
      CHECK(count == (hdf5 ? db.size() : 0));  // a CSV streams: its count is not known ahead
      indices.push_back(i);
      handed.push_back(std::move(t));
    });
    CHECK(indices == std::vector<std::size_t>{0, 1, 2});
    require_same_bits(cdmp::io::read_trajectories(path), handed);
    std::remove(path.c_str());
  }
}

namespace {
// An io::Hdf5ReadWatch that writes down what the readers tell it.
class RecordingWatch final : public cdmp::io::Hdf5ReadWatch {
 public:
  void begin(const std::string& name, std::uintmax_t bytes) override {
    events.push_back("begin " + name);
    begun_bytes = bytes;
  }
  void end() noexcept override { events.push_back("end"); }
  void pause() noexcept override { events.push_back("pause"); }
  void resume() noexcept override { events.push_back("resume"); }
  std::vector<std::string> events;
  std::uintmax_t begun_bytes = 0;
};
}  // namespace

TEST_CASE("HDF5 reads call the installed Hdf5ReadWatch around libhdf5 and pause it for the sink",
          "[io_hdf5]") {
  const cdmp::Database db = sample_database();
  const std::string path = "test_io_watch.h5";
  cdmp::io::write_trajectories(path, db, hdf5_options());
  RecordingWatch watch;
  cdmp::io::Hdf5ReadWatch* const before = cdmp::io::set_hdf5_read_watch(&watch);
  std::vector<std::string> at_sink;  // the events seen from inside the sink
  cdmp::io::for_each_trajectory(path, {}, [&](std::size_t, std::size_t, Trajectory&&) {
    at_sink.push_back(watch.events.back());
  });
  // By path: one read of the whole file, paused for each of the three demos' sink calls.
  CHECK(watch.events == std::vector<std::string>{"begin " + path, "pause", "resume", "pause",
                                                 "resume", "pause", "resume", "end"});
  CHECK(at_sink == std::vector<std::string>{"pause", "pause", "pause"});
  CHECK(watch.begun_bytes == std::filesystem::file_size(path));
  // From bytes in memory (stdin, pipes): begin and end around the whole read, paused while each
  // demo is collected.
  watch.events.clear();
  const std::string bytes = cdmp::io::format_hdf5(db, hdf5_options());
  CHECK(cdmp::io::read_trajectories_from_bytes(bytes, "<stdin>").size() == db.size());
  CHECK(watch.events == std::vector<std::string>{"begin <stdin>", "pause", "resume", "pause",
                                                 "resume", "pause", "resume", "end"});
  CHECK(watch.begun_bytes == bytes.size());
  // A CSV read touches no watch; an error inside libhdf5's read still ends the watch.
  watch.events.clear();
  CHECK_THROWS_AS(cdmp::io::read_trajectories_from_bytes(bytes.substr(0, 600), "cut.h5"),
                  cdmp::DataError);
  CHECK(watch.events == std::vector<std::string>{"begin cut.h5", "end"});
  CHECK(cdmp::io::set_hdf5_read_watch(before) == &watch);
  std::remove(path.c_str());
}

TEST_CASE("the io library installs no Hdf5ReadWatch of its own", "[io_hdf5]") {
  // The unit tests never call install_hdf5_deadline, so none is set unless a test set one.
  cdmp::io::Hdf5ReadWatch* const current = cdmp::io::set_hdf5_read_watch(nullptr);
  CHECK(current == nullptr);
}

TEST_CASE("for_each_trajectory: an error in a later demo comes after the earlier ones",
          "[io_hdf5]") {
  cdmp::Database db = sample_database();
  db[2].query = Eigen::Vector3d(1.0, 2.0, 3.0);  // 3-D where the first demo's is 2-D
  const std::string path = "test_io_each_error.h5";
  cdmp::io::WriteOptions options = hdf5_options();
  cdmp::io::write_trajectories(path, db, options);
  std::vector<std::string> names;
  CHECK_THROWS_WITH(
      cdmp::io::for_each_trajectory(
          path, {}, [&](std::size_t, std::size_t, Trajectory&& t) { names.push_back(t.name); }),
      StartsWith(path + ":/mid, attribute query: query has dimension 3"));
  CHECK(names == std::vector<std::string>{db[0].name, db[1].name});
  // The same error as read_trajectories gives.
  CHECK_THROWS_WITH(cdmp::io::read_trajectories(path),
                    StartsWith(path + ":/mid, attribute query: query has dimension 3"));
  std::remove(path.c_str());
}

TEST_CASE("Hdf5Deadline::Pause stops the deadline for the caller's own work", "[io_hdf5]") {
  // Paused for longer than the deadline: it does not fire, and it is still set afterwards.
  const auto [status, text] = in_child([] {
    const cdmp::cli::Hdf5Deadline deadline("paused.h5", 1);
    {
      const cdmp::cli::Hdf5Deadline::Pause pause;
      std::this_thread::sleep_for(std::chrono::milliseconds(1600));
    }
    const unsigned left = ::alarm(0);
    ::_exit(left >= 1 ? 0 : 3);
  });
  CHECK(status == 0);
  CHECK(text.empty());
  // After the pause the remaining time still runs out.
  const auto [late_status, late_text] = in_child([] {
    const cdmp::cli::Hdf5Deadline deadline("late.h5", 1);
    { const cdmp::cli::Hdf5Deadline::Pause pause; }
    for (;;) ::pause();
  });
  CHECK(late_status == 1);
  CHECK_THAT(late_text, Contains("error: late.h5: the HDF5 library did not finish"));
  // Without a deadline a pause sets none.
  const auto [none_status, none_text] = in_child([] {
    { const cdmp::cli::Hdf5Deadline::Pause pause; }
    ::_exit(::alarm(0) == 0 ? 0 : 3);
  });
  CHECK(none_status == 0);
  // Without a deadline a pause leaves another user's interval timer alone (libFuzzer's -timeout
  // stopped working after the first demo of the first input when it did not).
  const auto [foreign_status, foreign_text] = in_child([] {
    ::signal(SIGALRM, SIG_IGN);
    itimerval timer{};
    timer.it_interval.tv_sec = 7;
    timer.it_value.tv_sec = 7;
    if (::setitimer(ITIMER_REAL, &timer, nullptr) != 0) ::_exit(4);
    { const cdmp::cli::Hdf5Deadline::Pause pause; }
    itimerval after{};
    ::getitimer(ITIMER_REAL, &after);
    ::_exit(after.it_interval.tv_sec == 7 && after.it_value.tv_sec >= 5 ? 0 : 3);
  });
  CHECK(foreign_status == 0);
}

TEST_CASE("Hdf5Deadline turns a fault of the reading thread into one line naming the file",
          "[io_hdf5]") {
#ifdef CDMP_SANITIZED
  WARN("a sanitizer build leaves faults to the sanitizer: only the dev build checks this");
#else
  // A stand-in for libhdf5 overrunning a buffer on a corrupted file (fuzz/known-libhdf5/). Each
  // child first drops Catch2's own handlers, as a tool has none.
  const auto tool_signals = [] {
    for (const int signal : {SIGSEGV, SIGBUS, SIGFPE, SIGILL}) std::signal(signal, SIG_DFL);
  };
  const auto [status, text] = in_child([&] {
    tool_signals();
    const cdmp::cli::Hdf5Deadline guard("bad.h5", 30);
    ::raise(SIGSEGV);
  });
  CHECK(status == 1);
  CHECK_THAT(text, Contains("error: bad.h5: the HDF5 library crashed reading this file"));
  CHECK(std::count(text.begin(), text.end(), '\n') == 1);
  // The tool's failure status (quat-diff's is 2).
  const auto [status2, text2] = in_child([&] {
    tool_signals();
    cdmp::cli::Hdf5Deadline::set_exit_status(2);
    const cdmp::cli::Hdf5Deadline guard("bad.h5", 30);
    ::raise(SIGBUS);
  });
  CHECK(status2 == 2);
  // Not the library's: during a Pause, in another thread, after the guard. The fault then ends
  // the process as it would have without the guard (killed by the signal).
  const auto [paused, paused_text] = in_child([&] {
    tool_signals();
    const cdmp::cli::Hdf5Deadline guard("bad.h5", 30);
    const cdmp::cli::Hdf5Deadline::Pause pause;
    ::raise(SIGSEGV);
  });
  CHECK(paused == 128 + SIGSEGV);
  CHECK(paused_text.empty());
  const auto [other, other_text] = in_child([&] {
    tool_signals();
    const cdmp::cli::Hdf5Deadline guard("bad.h5", 30);
    std::thread worker([] { ::raise(SIGSEGV); });  // raise() signals the calling thread
    worker.join();
  });
  CHECK(other == 128 + SIGSEGV);
  CHECK(other_text.empty());
  const auto [after, after_text] = in_child([&] {
    tool_signals();
    { const cdmp::cli::Hdf5Deadline guard("bad.h5", 30); }
    ::raise(SIGSEGV);
  });
  CHECK(after == 128 + SIGSEGV);
#endif
}
