// Trajectory CSV: reading in every accepted form, every error with its line, and bit-exact
// round trips through the writer.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>

#include "cdmp/error.hpp"
#include "cdmp/io/trajectory_io.hpp"
#include "scratch.hpp"

using Catch::Matchers::Contains;
using Catch::Matchers::Equals;
using Catch::Matchers::StartsWith;
using cdmp::DataError;
using cdmp::Trajectory;
using cdmp::io::QuatOrder;
using cdmp::io::ReadOptions;

namespace {

cdmp::Database read(const std::string& text, const ReadOptions& options = {}) {
  return cdmp::io::read_csv(text, "demo.csv", options);
}

std::string error_of(const std::string& text, const ReadOptions& options = {}) {
  try {
    read(text, options);
  } catch (const DataError& e) {
    return e.what();
  }
  return "(no error)";
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

template <typename A, typename B>
bool same_bits(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index k = 0; k < a.cols(); ++k) {
      if (!same_bits(a(i, k), b(i, k))) return false;
    }
  }
  return true;
}

void require_same_bits(const cdmp::Database& a, const cdmp::Database& b) {
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    INFO("demo " << i);
    CHECK(a[i].name == b[i].name);
    CHECK(same_bits(a[i].query, b[i].query));
    CHECK(same_bits(a[i].ts, b[i].ts));
    CHECK(same_bits(a[i].ps, b[i].ps));
    REQUIRE(a[i].qs.size() == b[i].qs.size());
    for (std::size_t j = 0; j < a[i].qs.size(); ++j) {
      CHECK(same_bits(cdmp::to_wxyz(a[i].qs[j]), cdmp::to_wxyz(b[i].qs[j])));
    }
    const std::optional<cdmp::MatrixX3> Trajectory::*members[] = {
        &Trajectory::vs, &Trajectory::as, &Trajectory::omegas_world, &Trajectory::domegas_world};
    for (auto member : members) {
      REQUIRE((a[i].*member).has_value() == (b[i].*member).has_value());
      if ((a[i].*member)) CHECK(same_bits(*(a[i].*member), *(b[i].*member)));
    }
  }
}

constexpr const char* kHeader = "t,px,py,pz,qw,qx,qy,qz\n";

}  // namespace

TEST_CASE("CSV columns are found by name in any order", "[io_csv]") {
  const auto db = read(
      "qz,t,pz,qy,py,qx,px,qw\n"
      "0,0,3,0,2,0,1,1\n"
      "1,0.5,6,0,5,0,4,0\n");
  REQUIRE(db.size() == 1);
  const Trajectory& traj = db[0];
  CHECK(traj.name.empty());
  CHECK(traj.query.size() == 0);
  REQUIRE(traj.size() == 2);
  CHECK(traj.ts(1) == 0.5);
  CHECK(traj.ps.row(0) == Eigen::RowVector3d(1, 2, 3));
  CHECK(traj.ps.row(1) == Eigen::RowVector3d(4, 5, 6));
  CHECK(traj.qs[0].w() == 1.0);
  CHECK(traj.qs[1].z() == 1.0);
  CHECK(traj.qs[1].w() == 0.0);
  CHECK_FALSE(traj.vs);
}

TEST_CASE("CSV comments, blank lines, CRLF, blanks around fields and a sample index", "[io_csv]") {
  const auto db = read(
      "# made by hand\r\n"
      "\r\n"
      "i, t ,px,py,pz,qw,qx,qy,qz\r\n"
      "   # a comment between rows\r\n"
      "0, 0, 1,2,3, 1,0,0,0\r\n"
      "\r\n"
      "1,+0.25,1e0,2.,.3e1,1,0,0,-0\r\n"
      "# trailing comment, no final newline");
  REQUIRE(db.size() == 1);
  REQUIRE(db[0].size() == 2);
  CHECK(db[0].ts(1) == 0.25);
  CHECK(db[0].ps.row(1) == Eigen::RowVector3d(1, 2, 3));
  CHECK(std::signbit(db[0].qs[1].z()));
}

TEST_CASE("CSV demo column holds several demos, inline queries and derivatives", "[io_csv]") {
  const auto db = read(
      "demo,t,px,py,pz,qw,qx,qy,qz,vx,vy,vz,s0,s1\n"
      "second,0,0,0,0,1,0,0,0,1,2,3,0.5,7\n"
      "second,1,0,0,0,1,0,0,0,4,5,6,0.5,7\n"
      "first,0,0,0,0,1,0,0,0,0,0,0,-1,2\n"
      "first,2,0,0,0,1,0,0,0,0,0,0,-1,2\n"
      "first,3,0,0,0,1,0,0,0,0,0,0,-1,2\n");
  REQUIRE(db.size() == 2);
  CHECK(db[0].name == "second");  // file order, not sorted
  CHECK(db[1].name == "first");
  CHECK(db[0].size() == 2);
  CHECK(db[1].size() == 3);
  CHECK(db[0].query == Eigen::Vector2d(0.5, 7));
  CHECK(db[1].query == Eigen::Vector2d(-1, 2));
  REQUIRE(db[0].vs);
  CHECK(db[0].vs->row(1) == Eigen::RowVector3d(4, 5, 6));
  CHECK_FALSE(db[0].as);
}

TEST_CASE("CSV generic quaternion columns need a stated order", "[io_csv]") {
  // q = (w, x, y, z) = (0.5, 0.5, -0.5, 0.5): the same orientation written both ways.
  const std::string xyzw = "t,px,py,pz,q0,q1,q2,q3\n0,0,0,0,0.5,-0.5,0.5,0.5\n1,0,0,0,0,0,0,1\n";
  const std::string wxyz = "t,px,py,pz,q0,q1,q2,q3\n0,0,0,0,0.5,0.5,-0.5,0.5\n1,0,0,0,1,0,0,0\n";
  CHECK_THAT(error_of(xyzw),
             Equals("demo.csv:1: columns q0, q1, q2, q3 need the quaternion order: pass "
                    "--quat-order wxyz or --quat-order xyzw (it is never guessed)"));
  ReadOptions as_xyzw;
  as_xyzw.quat_order = QuatOrder::xyzw;
  ReadOptions as_wxyz;
  as_wxyz.quat_order = QuatOrder::wxyz;
  const auto a = read(xyzw, as_xyzw);
  const auto b = read(wxyz, as_wxyz);
  const Eigen::Vector4d expected(0.5, 0.5, -0.5, 0.5);
  CHECK(cdmp::to_wxyz(a[0].qs[0]) == expected);
  CHECK(cdmp::to_wxyz(b[0].qs[0]) == expected);
  CHECK(cdmp::to_wxyz(a[0].qs[1]) == Eigen::Vector4d(1, 0, 0, 0));  // q3 is w
  CHECK(cdmp::to_wxyz(b[0].qs[1]) == Eigen::Vector4d(1, 0, 0, 0));
  // Named columns need no order even when one is stated.
  CHECK(read(std::string(kHeader) + "0,0,0,0,1,0,0,0\n1,0,0,0,1,0,0,0\n", as_xyzw)[0].qs[0].w() ==
        1.0);
}

TEST_CASE("CSV header errors name the header line and the column", "[io_csv]") {
  CHECK_THAT(error_of(""), StartsWith("demo.csv: no header row"));
  CHECK_THAT(error_of("# only a comment\n\n"), StartsWith("demo.csv: no header row"));
  CHECK_THAT(error_of("# provenance\nt,px,py,pz,qw,qx,qy,qz,speed\n"),
             StartsWith("demo.csv:2: unknown column 'speed'; valid columns: demo, i, t, px,"));
  CHECK_THAT(error_of("t,px,py,pz,qw,qx,qy,qz,px\n"),
             Equals("demo.csv:1: column 'px' appears twice (fields 2 and 9)"));
  CHECK_THAT(error_of("t,px,pz,qw,qx,qy\n"), Equals("demo.csv:1: missing columns py, qz"));
  CHECK_THAT(error_of("px,py,pz,qw,qx,qy,qz\n"), Equals("demo.csv:1: missing column t"));
  CHECK_THAT(error_of("t,px,py,pz,qw,qx,qy,qz,vx,vz\n"),
             Equals("demo.csv:1: columns vx, vy, vz go together; found only vx, vz"));
  CHECK_THAT(error_of("t,px,py,pz,qw,qx,qy,qz,dwy\n"),
             StartsWith("demo.csv:1: columns dwx, dwy, dwz go together"));
  CHECK_THAT(error_of("t,px,py,pz,qw,qx,qy,qz,s1\n"),
             Equals("demo.csv:1: query columns must be s0, s1, ... without gaps; s0 is missing"));
  CHECK_THAT(error_of("t,px,py,pz,qw,qx,qy,qz,q0\n"), StartsWith("demo.csv:1: both qw"));
  // Found by fuzz-csv: a signed query index ("s-3", the whole input) indexed the table at -3.
  CHECK_THAT(error_of("s-3"), StartsWith("demo.csv:1: unknown column 's-3'"));
  CHECK_THAT(error_of("t,px,py,pz,qw,qx,qy,qz,s+1\n"),
             StartsWith("demo.csv:1: unknown column 's+1'"));
  CHECK_THAT(error_of("t,px,py,pz,qw,qx,qy,qz\n"),
             Equals("demo.csv:1: no samples after the header"));
}

TEST_CASE("CSV row errors name the line and the column", "[io_csv]") {
  const std::string head = std::string("# comment\n") + kHeader + "0,0,0,0,1,0,0,0\n";  // lines 1-3
  CHECK_THAT(error_of(head + "1,0,0,1,0,0,0\n"),
             Equals("demo.csv:4: 7 fields, the header (line 2) has 8"));
  CHECK_THAT(error_of(head + "1,0,0,0,1,0,0,0,9\n"),
             Equals("demo.csv:4: 9 fields, the header (line 2) has 8"));
  CHECK_THAT(error_of(head + "\n1,abc,0,0,1,0,0,0\n"),
             Equals("demo.csv:5: column px: 'abc' is not a number"));
  CHECK_THAT(error_of(head + "1,0,1.5x,0,1,0,0,0\n"),
             Equals("demo.csv:4: column py: '1.5x' is not a number"));
  CHECK_THAT(error_of(head + "1,0,0,,1,0,0,0\n"), Equals("demo.csv:4: column pz: empty field"));
  CHECK_THAT(error_of(head + "1,0,0,0,nan,0,0,0\n"),
             Equals("demo.csv:4: column qw: nan is not finite"));
  CHECK_THAT(error_of(head + "1,0,0,0,1,-inf,0,0\n"),
             Equals("demo.csv:4: column qx: -inf is not finite"));
  CHECK_THAT(error_of(head + "1e999,0,0,0,1,0,0,0\n"),
             Equals("demo.csv:4: column t: 1e999 is out of the range of a double"));
  CHECK_THAT(error_of(head + "1,0,0,0,1,0,0,\"0\n"),
             Equals("demo.csv:4: a quoted field has no closing quote"));
}

TEST_CASE("CSV validation errors found after parsing still name the line", "[io_csv]") {
  const std::string head = std::string(kHeader) + "0,0,0,0,1,0,0,0\n";  // lines 1-2
  CHECK_THAT(error_of(head + "1,0,0,0,1,0,0,0\n# gap\n2,0,0,0,0.62,0,0,0\n"),
             Equals("demo.csv:5: quaternion norm 0.62 is not 1 (tolerance 0.01; a larger "
                    "--norm-tolerance normalizes it)"));
  CHECK_THAT(error_of(head + "1,0,0,0,0,0,0,0\n"), Equals("demo.csv:3: quaternion is zero"));
  CHECK_THAT(error_of(head + "1,0,0,0,1,0,0,0\n1,0,0,0,1,0,0,0\n"),
             Equals("demo.csv:4: time 1 does not increase (previous sample 1)"));
  CHECK_THAT(error_of(head), Equals("demo.csv: 1 sample, at least 2 needed"));
  CHECK_THAT(error_of("demo,t,px,py,pz,qw,qx,qy,qz\n"
                      "a,0,0,0,0,1,0,0,0\na,1,0,0,0,1,0,0,0\n"
                      "b,0,0,0,0,1,0,0,0\n"),
             Equals("demo.csv:4: demo 'b': 1 sample, at least 2 needed"));
}

TEST_CASE("CSV quaternions near unit norm are read normalized and reported", "[io_csv]") {
  // Line 3 is off unit norm by 1.5e-6 (a downsampled recording, issue 13); line 4 by 0.02.
  const std::string text =
      std::string(kHeader) + "0,0,0,0,1,0,0,0\n1,0,0,0,0,0,1.0000015,0\n2,0,0,0,0,1.02,0,0\n";
  CHECK_THAT(error_of(text), Equals("demo.csv:4: quaternion norm 1.02 is not 1 (tolerance 0.01; a "
                                    "larger --norm-tolerance normalizes it)"));
  cdmp::NormalizationReport report;
  ReadOptions loose;
  loose.validation.norm_tolerance = 0.05;
  loose.validation.normalized = &report;
  const cdmp::Database db = read(text, loose);
  REQUIRE(db.size() == 1);
  CHECK(std::abs(db[0].qs[1].norm() - 1.0) <= 1e-15);
  CHECK(std::abs(db[0].qs[1].y() - 1.0) <= 1e-15);
  CHECK(std::abs(db[0].qs[2].norm() - 1.0) <= 1e-15);
  CHECK(db[0].qs[0].w() == 1.0);
  CHECK(report.count == 2);
  CHECK(report.largest == Approx(0.02).epsilon(1e-9));
}

TEST_CASE("CSV time units, --rate, and time stamps that are not seconds", "[io_csv]") {
  // Nanoseconds as ROS writes them: a 20 ms movement that reads as 2e7 s.
  const std::string ns = std::string(kHeader) +
                         "1702000000000000000,0,0,0,1,0,0,0\n1702000000010000000,0,0,0,1,0,0,0\n"
                         "1702000000020000000,0,0,0,1,0,0,0\n";
  CHECK_THAT(error_of(ns),
             Equals("demo.csv: the time stamps span 2e+07 s, more than an hour; if they are not "
                    "seconds, give their unit: --time-unit ns (--time-unit s takes them as "
                    "seconds; --rate HZ is for files without time stamps)"));
  ReadOptions in_ns;
  in_ns.time_units_per_second = 1e9;
  in_ns.validation.check_time_unit = false;
  const cdmp::Database db = read(ns, in_ns);
  CHECK(db[0].ts(0) == 1702000000.0);
  CHECK(db[0].ts(2) == 1702000000.02);
  // A median step under 10 us: no unit makes it seconds.
  CHECK_THAT(error_of(std::string(kHeader) + "0,0,0,0,1,0,0,0\n1e-6,0,0,0,1,0,0,0\n"),
             StartsWith("demo.csv: the median time step is 1e-06 s, under 10 us; if they are not "
                        "seconds, give their unit: --time-unit ms|us|ns"));
  // Without time stamps, --rate places sample j at j / rate; with them, it is a usage error.
  const std::string timeless =
      "px,py,pz,qw,qx,qy,qz\n0,0,0,1,0,0,0\n1,0,0,1,0,0,0\n2,0,0,1,0,0,0\n";
  CHECK_THAT(error_of(timeless), Equals("demo.csv:1: missing column t"));
  ReadOptions at_4_hz;
  at_4_hz.rate = 4.0;
  const cdmp::Database sampled = read(timeless, at_4_hz);
  CHECK(sampled[0].ts == Eigen::Vector3d(0.0, 0.25, 0.5));
  CHECK(sampled[0].ps(2, 0) == 2.0);
  CHECK_THROWS_MATCHES(read(ns, at_4_hz), cdmp::UsageError,
                       Catch::Matchers::Message("--rate is for files without time stamps; "
                                                "demo.csv:1 has a time column 't' (leave --rate "
                                                "out, or give --time-unit)"));
}

TEST_CASE("CSV demo and query errors", "[io_csv]") {
  const std::string header = "demo,t,px,py,pz,qw,qx,qy,qz,s0\n";
  CHECK_THAT(error_of(header + "a,0,0,0,0,1,0,0,0,1\na,1,0,0,0,1,0,0,0,1\n"
                               "b,0,0,0,0,1,0,0,0,2\nb,1,0,0,0,1,0,0,0,2\n"
                               "a,2,0,0,0,1,0,0,0,1\n"),
             Equals("demo.csv:6: demo 'a' appears again after other demos; the rows of a demo "
                    "must be contiguous"));
  CHECK_THAT(error_of(header + "a,0,0,0,0,1,0,0,0,1\na,1,0,0,0,1,0,0,0,1.5\n"),
             Equals("demo.csv:3: column s0: query 1.5 differs from 1 on line 2 of the same demo; "
                    "a query is constant within a demo"));
  CHECK_THAT(error_of(header + ",0,0,0,0,1,0,0,0,1\n"),
             Equals("demo.csv:2: column demo: empty demo name"));
}

TEST_CASE("CSV round trip is bit-identical", "[io_csv]") {
  std::mt19937_64 rng(20161115);  // fixed seed: a failure can be reproduced
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-300, 300);
  auto any_double = [&] { return std::ldexp(mantissa(rng), exponent(rng)); };
  const double extremes[] = {1e-300,
                             -0.0,
                             5e-324,
                             std::numeric_limits<double>::max(),
                             std::numeric_limits<double>::lowest(),
                             std::numeric_limits<double>::min(),
                             0.1,
                             1.0 / 3.0};

  cdmp::Database db;
  for (int d = 0; d < 3; ++d) {
    Trajectory traj;
    traj.name = d == 0 ? "plain" : d == 1 ? "with, comma \"and quotes\"" : "#hash";
    const Eigen::Index t = 40;
    traj.ts.resize(t);
    traj.ps.resize(t, 3);
    traj.vs = cdmp::MatrixX3(t, 3);
    traj.omegas_world = cdmp::MatrixX3(t, 3);
    traj.query = Eigen::Vector2d(any_double(), extremes[d]);
    double time = -0.0;
    for (Eigen::Index j = 0; j < t; ++j) {
      traj.ts(j) = time;
      time = j == 0 ? 5e-324 : time + std::abs(mantissa(rng)) + 1e-3;
      for (int k = 0; k < 3; ++k) {
        traj.ps(j, k) = any_double();
        (*traj.vs)(j, k) = any_double();
        (*traj.omegas_world)(j, k) =
            extremes[static_cast<std::size_t>(j + k) % std::size(extremes)];
      }
      traj.qs.push_back(
          cdmp::quat_wxyz(mantissa(rng), mantissa(rng), mantissa(rng), mantissa(rng)).normalized());
    }
    db.push_back(traj);
  }
  REQUIRE_NOTHROW(cdmp::validate(db, {}, "test"));  // normalized() quaternions stay as they are
  cdmp::io::WriteOptions options;
  options.provenance = {"make-test --seed 20161115", "second line"};
  const std::string text = cdmp::io::format_csv(db, options);
  CHECK_THAT(text, StartsWith("# make-test --seed 20161115\n# second line\n"
                              "demo,t,px,py,pz,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz,s0,s1\n"));
  const auto back = read(text);
  require_same_bits(db, back);
  CHECK(cdmp::io::format_csv(back, options) == text);
}

TEST_CASE("CSV writer: demo column, shared derivative groups, queries", "[io_csv]") {
  cdmp::Database one = read(std::string(kHeader) + "0,1,2,3,1,0,0,0\n1,4,5,6,0,1,0,0\n");
  CHECK(cdmp::io::format_csv(one, {}) ==
        std::string(kHeader) + "0,1,2,3,1,0,0,0\n1,4,5,6,0,1,0,0\n");
  one[0].name = "named";
  CHECK_THAT(cdmp::io::format_csv(one, {}), StartsWith("demo,t,px"));

  cdmp::Database two = {one[0], one[0]};
  two[1].name = "other";
  two[0].as = cdmp::MatrixX3::Zero(2, 3);
  two[0].vs = cdmp::MatrixX3::Zero(2, 3);
  two[1].vs = cdmp::MatrixX3::Zero(2, 3);
  const std::string text = cdmp::io::format_csv(two, {});
  CHECK_THAT(text, StartsWith("demo,t,px,py,pz,qw,qx,qy,qz,vx,vy,vz\n"));  // as: only demo 0
  cdmp::io::WriteOptions no_derivatives;
  no_derivatives.derivatives = false;
  CHECK_THAT(cdmp::io::format_csv(two, no_derivatives),
             StartsWith("demo,t,px,py,pz,qw,qx,qy,qz\n"));

  two[0].query = Eigen::VectorXd::Constant(1, 0.5);
  CHECK_THROWS_AS(cdmp::io::format_csv(two, {}), DataError);  // one query dimension for all
  CHECK_THROWS_AS(cdmp::io::format_csv({}, {}), DataError);
}

TEST_CASE("query tables", "[io_csv]") {
  using cdmp::io::QueryKey;
  using cdmp::io::read_query_table;
  // read_query_table reads a path; this test file stands in for one through a temp file.
  const std::string path = "test_io_csv_queries.csv";
  const auto write = [&path](const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
  };
  write("# queries\nangle,demo,height\n0.5,b_demo,2\n-1,a_demo,3e-3\n");
  const auto table = read_query_table(path);
  CHECK(table.key == "demo");
  CHECK(table.columns == std::vector<std::string>{"angle", "height"});
  REQUIRE(table.rows.size() == 2);
  CHECK(table.rows[0].name == "b_demo");  // in the order of the file
  CHECK(table.rows[0].line == 3);
  REQUIRE(table.find("a_demo") != nullptr);
  CHECK(table.find("b_demo")->query == Eigen::Vector2d(0.5, 2));
  CHECK(table.find("a_demo")->query == Eigen::Vector2d(-1, 3e-3));
  CHECK(table.find("c_demo") == nullptr);

  // The key `name` (lwr-generalize --queries) is the same format.
  write("name,s0,s1\nlow,1,2\n\"a, b\",3,4\n");
  const auto named = read_query_table(path);
  CHECK(named.key == "name");
  REQUIRE(named.rows.size() == 2);
  CHECK(named.rows[1].name == "a, b");
  CHECK(named.rows[1].query == Eigen::Vector2d(3, 4));

  // No key column: an error unless the key is optional; then the rows have no names.
  write("s0\n1\n2.5\n");
  CHECK_THROWS_WITH(read_query_table(path), Equals(path + ":1: missing column 'demo' (or 'name')"));
  const auto unnamed = read_query_table(path, QueryKey::optional);
  CHECK(unnamed.key.empty());
  REQUIRE(unnamed.rows.size() == 2);
  CHECK(unnamed.rows[1].name.empty());
  CHECK(unnamed.rows[1].query == Eigen::VectorXd::Constant(1, 2.5));

  write("demo,s\na,1\nb,2\na,3\n");
  CHECK_THROWS_WITH(read_query_table(path),
                    Equals(path + ":4: demo 'a' already has a query on line 2"));
  write("demo,name,s\na,b,1\n");
  CHECK_THROWS_WITH(read_query_table(path),
                    Equals(path + ":1: columns 'demo' and 'name': a query table has one key "
                                  "column, 'demo' or 'name'"));
  write("name,s,s\na,1,2\n");
  CHECK_THROWS_WITH(read_query_table(path), Equals(path + ":1: column 's' appears twice"));
  write("name\na\n");
  CHECK_THROWS_WITH(
      read_query_table(path),
      Equals(path + ":1: no query columns; expected 'demo,<query dimension names...>'"));
  write("demo,s\na,x\n");
  CHECK_THROWS_WITH(read_query_table(path), Equals(path + ":2: column s: 'x' is not a number"));
  write("demo,s\na,1,2\n");
  CHECK_THROWS_WITH(read_query_table(path), Equals(path + ":2: 3 fields, the header has 2"));
  write("name,s\n,1\n");
  CHECK_THROWS_WITH(read_query_table(path), Equals(path + ":2: column name: empty name"));
  write("s0\n");
  CHECK_THROWS_WITH(read_query_table(path, QueryKey::optional),
                    Equals(path + ":1: no rows after the header"));
  write("");
  CHECK_THROWS_AS(read_query_table(path, QueryKey::optional), DataError);
  std::remove(path.c_str());
}

TEST_CASE("query tables: what format_query_table writes reads back", "[io_csv]") {
  cdmp::Database db(3);
  const std::vector<std::string> names = {"plain", "with, comma", " blank"};
  for (std::size_t i = 0; i < db.size(); ++i) {
    db[i].name = names[i];
    db[i].query = Eigen::Vector2d(0.1 * static_cast<double>(i), -1.0 / 3.0);
  }
  const std::string text =
      cdmp::io::format_query_table(db, {"angle_deg", "height"}, {"make-synthetic 0.1"});
  CHECK_THAT(text, StartsWith("# make-synthetic 0.1\ndemo,angle_deg,height\nplain,0,"));
  CHECK_THAT(text, Contains("\n\"with, comma\",0.1,") && Contains("\n\" blank\",0.2"));
  const std::string path = "test_io_csv_query_table.csv";
  { std::ofstream(path, std::ios::binary) << text; }
  const auto table = cdmp::io::read_query_table(path);
  std::remove(path.c_str());
  CHECK(table.columns == std::vector<std::string>{"angle_deg", "height"});
  REQUIRE(table.rows.size() == 3);
  for (std::size_t i = 0; i < db.size(); ++i) {
    CHECK(table.rows[i].name == names[i]);
    CHECK(table.rows[i].query == db[i].query);  // bit for bit
  }
}

TEST_CASE("a UTF-8 byte-order mark before a CSV is skipped", "[io_csv]") {
  // Spreadsheets write one (issue 13, item 2); the file reads as the same file without it.
  const std::string bom = "\xEF\xBB\xBF";
  const std::string plain =
      std::string("# a comment\n") + kHeader + "0,1,2,3,1,0,0,0\n" + "0.5,4,5,6,1,0,0,0\n";
  require_same_bits(read(bom + plain), read(plain));
  const std::string header_first = std::string(kHeader) + "0,1,2,3,1,0,0,0\n0.5,4,5,6,1,0,0,0\n";
  require_same_bits(read(bom + header_first), read(header_first));
  // Only at the start: elsewhere it is part of a field, and a message shows it escaped.
  CHECK_THAT(error_of(std::string(kHeader) + bom + "0,1,2,3,1,0,0,0\n"),
             Contains("'\\xef\\xbb\\xbf0' is not a number"));
  CHECK_THAT(error_of("t,\x01px,py,pz,qw,qx,qy,qz\n0,1,2,3,1,0,0,0\n"),
             Contains("unknown column '\\x01px'"));
}

TEST_CASE("a UTF-8 byte-order mark before a query table is skipped", "[io_csv]") {
  const std::string path = "test_io_csv_bom_queries.csv";
  const auto write = [&path](const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
  };
  write(
      "\xEF\xBB\xBF"
      "demo,s0\na,1\nb,2\n");
  const auto table = cdmp::io::read_query_table(path);
  CHECK(table.key == "demo");
  CHECK(table.columns == std::vector<std::string>{"s0"});
  REQUIRE(table.rows.size() == 2);
  CHECK(table.rows[1].query == Eigen::VectorXd::Constant(1, 2.0));
  write("name,\x7fs0\nq,x\n");  // a control character in a column name is shown escaped
  try {
    cdmp::io::read_query_table(path);
    FAIL("a non-number was accepted");
  } catch (const DataError& e) {
    CHECK_THAT(e.what(), Contains("column \\x7fs0: 'x' is not a number"));
  }
  std::remove(path.c_str());
}

TEST_CASE("a CSV read by path as it streams reads as the same text whole", "[io_csv]") {
  // Over 1 MiB (the bytes peeked to tell the layout), then chunks of 64 KiB: lines of uneven
  // length (blanks, comments, CRLF) run on from one chunk into the next at many places.
  std::string text = "\xEF\xBB\xBF# first line a comment\r\n";
  text += "demo,t,px,py,pz,qw,qx,qy,qz\n";
  std::mt19937 random(7);
  std::uniform_int_distribution<int> pad(0, 40);
  for (int d = 0; d < 3; ++d) {
    for (int j = 0; j < 9000; ++j) {
      if (j % 97 == 0) text += "#" + std::string(static_cast<std::size_t>(pad(random)), 'c') + "\n";
      text += "d" + std::to_string(d) + "," + std::to_string(0.01 * j) + "," +
              std::to_string(0.001 * j) + std::string(static_cast<std::size_t>(pad(random)), ' ') +
              ",0.5,-0.25,1,0,0,0" + (j % 3 == 0 ? "\r\n" : "\n");
    }
  }
  text += "d9,0,1,2,3,1,0,0,0\nd9,1,1,2,3,1,0,0,0";  // no end of line after the last
  REQUIRE(text.size() > (std::size_t{1} << 20) + 4 * (std::size_t{1} << 16));
  const cdmp_test::Scratch scratch;
  const std::string path = (scratch.dir / "long.csv").string();
  std::ofstream(path, std::ios::binary) << text;
  const cdmp::Database streamed = cdmp::io::read_trajectories(path);
  REQUIRE(streamed.size() == 4);
  CHECK(streamed[0].size() == 9000);
  CHECK(streamed[3].ts(1) == 1.0);
  require_same_bits(streamed, read(text));
}
