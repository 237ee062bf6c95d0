// The foreign layouts and inputs of cdmp/io/trajectory_io.hpp: NumPy .npy arrays parsed from
// hand-made bytes (every dtype, byte order and memory order the reader takes, and what it
// refuses), the column mapping of CSV (its presets and the exact integer time stamps), and
// content detection.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "cdmp/error.hpp"
#include "cdmp/io/trajectory_io.hpp"

using Catch::Matchers::Contains;
using cdmp::io::QuatOrder;
using cdmp::io::ReadOptions;
using cdmp::io::TrajectoryFormat;

namespace {

// A .npy file (version 1.0) of `header`, padded as numpy pads it, and `data`.
std::string npy_bytes(std::string header, const std::string& data) {
  header += std::string(63 - (10 + header.size()) % 64, ' ') + "\n";
  std::string out("\x93NUMPY\x01\x00", 8);
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>(header.size() >> 8);
  return out + header + data;
}

// The bytes of `values` as float64 (or float32), little- or big-endian.
template <typename Float>
std::string raw(const std::vector<double>& values, bool big_endian) {
  std::string out;
  for (double v : values) {
    const Float f = static_cast<Float>(v);
    char bytes[sizeof(Float)];
    std::memcpy(bytes, &f, sizeof(Float));
    const std::uint16_t one = 1;
    const bool host_big = *reinterpret_cast<const unsigned char*>(&one) == 0;
    if (big_endian != host_big) std::reverse(bytes, bytes + sizeof(Float));
    out.append(bytes, sizeof(Float));
  }
  return out;
}

// Three samples of (x, y, z, qx, qy, qz, qw), row by row (C order of a 3 x 7 array).
const std::vector<double> kRows = {0.1, 0.2, 0.3, 0, 0, 0,   1,    //
                                   0.2, 0.2, 0.3, 0, 0, 0.6, 0.8,  //
                                   0.3, 0.2, 0.3, 0, 0, 0.8, 0.6};

ReadOptions npy_options() {
  ReadOptions options;
  options.quat_order = QuatOrder::xyzw;
  options.rate = 10.0;
  return options;
}

std::string npy_error(const std::string& bytes, const ReadOptions& options = npy_options()) {
  try {
    cdmp::io::read_npy(bytes, "a.npy", options);
  } catch (const cdmp::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE(".npy arrays: dtypes, byte orders and memory orders read alike", "[io_layouts]") {
  const std::string header = "{'descr': '<f8', 'fortran_order': False, 'shape': (3, 7), }";
  const auto db =
      cdmp::io::read_npy(npy_bytes(header, raw<double>(kRows, false)), "a.npy", npy_options());
  REQUIRE(db.size() == 1);
  const cdmp::Trajectory& t = db.front();
  CHECK(t.name.empty());
  REQUIRE(t.size() == 3);
  CHECK(t.ts(2) == 0.2);  // 2 / 10 Hz
  CHECK(t.ps(1, 0) == 0.2);
  CHECK(t.qs[1].w() == 0.8);  // from the last column (x, y, z, w)
  CHECK(t.qs[1].z() == 0.6);

  // The same numbers in Fortran order (column by column), keys in another order, big-endian.
  std::vector<double> by_column;
  for (int k = 0; k < 7; ++k) {
    for (int j = 0; j < 3; ++j) by_column.push_back(kRows[static_cast<std::size_t>(j * 7 + k)]);
  }
  const std::string fortran = "{'shape': (3, 7), 'fortran_order': True, 'descr': '>f8'}";
  const auto db2 =
      cdmp::io::read_npy(npy_bytes(fortran, raw<double>(by_column, true)), "a.npy", npy_options());
  CHECK(db2.front().ps == t.ps);
  CHECK(db2.front().qs[2].coeffs() == t.qs[2].coeffs());

  // float32: the float32 values, as doubles.
  const std::string f4 = "{'descr': '<f4', 'fortran_order': False, 'shape': (1, 3, 7), }";
  const auto db3 =
      cdmp::io::read_npy(npy_bytes(f4, raw<float>(kRows, false)), "a.npy", npy_options());
  REQUIRE(db3.size() == 1);
  CHECK(db3.front().name == "demo_0");
  CHECK(db3.front().ps(0, 0) == static_cast<double>(0.1F));
}

TEST_CASE(".npy arrays: what the reader refuses, in one line naming the file", "[io_layouts]") {
  const std::string data = raw<double>(kRows, false);
  const auto header = [](const std::string& descr, const std::string& shape) {
    return "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + shape + ", }";
  };
  CHECK_THAT(npy_error(npy_bytes(header("<i8", "(3, 7)"), data)),
             Contains("a.npy: not a readable .npy header: dtype '<i8' is not float32"));
  CHECK_THAT(npy_error(npy_bytes(header("<f8", "(3, 6)"), std::string(144, '\0'))),
             Contains("array of shape (3 x 6); one of 7 columns is x, y, z and the quaternion"));
  CHECK_THAT(npy_error(npy_bytes(header("<f8", "(4, 7)"), data)),
             Contains("needs 224 bytes of data; the file has 168 (truncated?)"));
  CHECK_THAT(npy_error(npy_bytes(header("<f8", "(4611686018427387904, 7)"), data)),
             Contains("is larger than memory"));
  CHECK_THAT(npy_error(npy_bytes(header("<f8", "(0, 7)"), "")), Contains("holds no samples"));
  CHECK_THAT(npy_error(npy_bytes("{'descr': '<f8', 'shape': (3, 7)}", data)),
             Contains("it needs the keys descr, fortran_order, shape"));
  CHECK_THAT(npy_error(npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (3, 7)", data)),
             Contains("expected '}'"));
  CHECK_THAT(npy_error(std::string("\x93NUMPY\x01", 7)), Contains("not a .npy file"));
  ReadOptions no_order = npy_options();
  no_order.quat_order = QuatOrder::unstated;
  CHECK_THROWS_AS(cdmp::io::read_npy(npy_bytes(header("<f8", "(3, 7)"), data), "a.npy", no_order),
                  cdmp::UsageError);
  std::vector<double> with_nan = kRows;
  with_nan[8] = std::nan("");
  CHECK_THAT(npy_error(npy_bytes(header("<f8", "(3, 7)"), raw<double>(with_nan, false))),
             Contains("a.npy, sample 1"));
}

TEST_CASE(".npy arrays of other widths: columns by number, as --columns maps them",
          "[io_layouts]") {
  // Rows of (gripper, t in ns, qw, qx, qy, qz, x, y, z): another order, a time, a column skipped.
  std::vector<double> rows;
  for (int j = 0; j < 3; ++j) {
    const double* pose = &kRows[static_cast<std::size_t>(7 * j)];
    for (double v :
         {0.04, 2e9 + 1e7 * j, pose[6], pose[3], pose[4], pose[5], pose[0], pose[1], pose[2]}) {
      rows.push_back(v);
    }
  }
  const std::string bytes = npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (3, 9), }",
                                      raw<double>(rows, false));
  ReadOptions options;
  cdmp::io::add_column_mapping(options.columns, "1=t.ns,2=qw,3=qx,4=qy,5=qz,6=px,7=py,8=pz");
  SECTION("mapped and skipped") {
    cdmp::io::add_ignored_columns(options.columns, "0");
    const cdmp::Database db = cdmp::io::read_npy(bytes, "a.npy", options);
    REQUIRE(db.size() == 1);
    CHECK(db[0].ts(0) == 2.0);
    CHECK(db[0].ts(2) == 2.02);
    CHECK(db[0].ps(1, 0) == 0.2);
    CHECK(db[0].qs[1].w() == 0.8);
    CHECK(db[0].qs[1].z() == 0.6);
  }
  SECTION("a column neither mapped nor skipped") {
    CHECK_THAT(npy_error(bytes, options), Contains("a.npy: unknown column '0'"));
  }
  SECTION("no mapping by number") {
    CHECK_THAT(npy_error(bytes, npy_options()),
               Contains("a.npy: array of shape (3 x 9); one of 7 columns is x, y, z"));
  }
  SECTION("a time part that is no integer") {
    std::vector<double> half = rows;
    half[9 + 1] += 0.5;
    cdmp::io::add_ignored_columns(options.columns, "0");
    CHECK_THAT(npy_error(npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (3, 9), }",
                                   raw<double>(half, false)),
                         options),
               Contains("a.npy, sample 1: column 1: 2010000000.5 is not an integer"));
  }
}

TEST_CASE(".npy structured arrays: fields by name, integers exact and sign-extended",
          "[io_layouts]") {
  // Records of (t: >i2 in ms, pad: 1 byte of padding, px..pz: <f8, q0..q3: <f4 w x y z, k: |i1).
  const std::string header =
      "{'descr': [('t', '>i2'), ('', '|V1'), ('px', '<f8'), ('py', '<f8'), ('pz', '<f8'), "
      "('q0', '<f4'), ('q1', '<f4'), ('q2', '<f4'), ('q3', '<f4'), ('k', '|i1')], "
      "'fortran_order': False, 'shape': (2,), }";
  std::string data;
  for (int j = 0; j < 2; ++j) {
    const std::int16_t ms = static_cast<std::int16_t>(j == 0 ? -300 : 700);
    data += raw<double>({}, false);
    data += static_cast<char>((static_cast<std::uint16_t>(ms) >> 8) & 0xff);  // big-endian
    data += static_cast<char>(static_cast<std::uint16_t>(ms) & 0xff);
    data += '\x55';  // padding
    data += raw<double>({0.5 * j, 0.25, -1.0}, false);
    data += raw<float>({0.6, 0.8, 0.0, 0.0}, false);
    data += static_cast<char>(-5);
  }
  ReadOptions options;
  options.quat_order = QuatOrder::wxyz;
  options.time_units_per_second = 1e3;
  cdmp::io::add_ignored_columns(options.columns, "k");
  const cdmp::Database db = cdmp::io::read_npy(npy_bytes(header, data), "a.npy", options);
  REQUIRE(db.size() == 1);
  REQUIRE(db[0].ts.size() == 2);
  CHECK(db[0].ts(0) == -0.3);  // the big-endian int16 -300 sign-extended (not 65236)
  CHECK(db[0].ts(1) == 0.7);
  CHECK(db[0].ps(1, 0) == 0.5);
  CHECK(db[0].ps(1, 2) == -1.0);
  CHECK(std::abs(db[0].qs[0].w() - 0.6) < 1e-6);
  CHECK(std::abs(db[0].qs[0].x() - 0.8) < 1e-6);
}

TEST_CASE("content detection tells .npy, HDF5 and CSV apart", "[io_layouts]") {
  CHECK(cdmp::io::detect_format(npy_bytes("{}", "")) == TrajectoryFormat::npy);
  CHECK(cdmp::io::detect_format("t,px,py,pz,qw,qx,qy,qz\n") == TrajectoryFormat::csv);
  CHECK_THROWS_AS(cdmp::io::write_trajectories("-", {}, {TrajectoryFormat::npy, {}, true}),
                  cdmp::UsageError);
}

TEST_CASE("column mapping: renamed columns, presets and exact integer stamps", "[io_layouts]") {
  ReadOptions options;
  cdmp::io::add_column_mapping(options.columns, "time=t,x=px,y=py,z=pz");
  cdmp::io::add_ignored_columns(options.columns, "grip");
  const auto db = cdmp::io::read_csv(
      "time,x,y,z,qw,qx,qy,qz,grip\n0,1,2,3,1,0,0,0,7\n1,1,2,3,1,0,0,0,7\n", "a.csv", options);
  CHECK(db.front().ps(1, 2) == 3.0);
  CHECK(db.front().ts(1) == 1.0);

  ReadOptions ros;
  cdmp::io::add_column_mapping(ros.columns, "ros-pose");
  const auto r2 = cdmp::io::read_csv(
      "1702000000,123456789,,0,0,0,0,0,0,1\n1702000000,223456789,map,0,0,0,0,0,0,1\n", "b.csv",
      ros);
  CHECK(r2.front().ts(0) == 1702000000.123456789);  // the double nearest to the decimal
  CHECK(r2.front().ts(1) == 1702000000.223456789);

  CHECK_THROWS_AS(cdmp::io::add_column_mapping(options.columns, "a=nope"), cdmp::UsageError);
  CHECK_THROWS_AS(cdmp::io::add_column_mapping(options.columns, "ros-twist"), cdmp::UsageError);
  CHECK_THROWS_AS(cdmp::io::add_column_mapping(options.columns, "time=t"), cdmp::UsageError);
}
