// Tests of cdmp/orientation_method.hpp: each orientation method called on its own, on a small
// prepared database of the paper's family (three demos, 0, 20 and 40 degrees apart): the
// difference vectors of Eq. 19 against the family's exact angles, Eq. 26 with r = 0 as the
// nearest demo's own DMP, the naive mean as the one demo it weights, both ends at the goal; and
// the blend weight.
#include <catch2/catch.hpp>
#include <cmath>

#include "cdmp/dmp.hpp"
#include "cdmp/error.hpp"
#include "cdmp/orientation_method.hpp"
#include "cdmp/prepared_database.hpp"
#include "cdmp/synthetic.hpp"

using namespace cdmp;

namespace {

constexpr double kDeg = M_PI / 180.0;

const PreparedDatabase& three_demos() {
  static const PreparedDatabase db = [] {
    synthetic::DatabaseSpec spec;
    spec.count = 3;
    spec.angle_max = 40.0;
    PrepareOptions p;
    p.fit.n_basis = 30;
    return PreparedDatabase(synthetic::slerp_database(synthetic::SlerpFamily{}, spec), p, "three");
  }();
  return db;
}

// Everything an orientation method reads for one query, built here by hand: every demo as a
// neighbour with the given coefficients, demo `nearest` as demo k, the generalized tau and goal
// those of demo `like`.
struct Setup {
  std::vector<lwr::Neighbour> nb;
  Eigen::VectorXd cs;
  PreparedDatabase::Rollout scratch;
  CartesianDmp out;
  Eigen::VectorXd ts;

  Setup(const PreparedDatabase& db, const Eigen::VectorXd& coefficients, Eigen::Index like)
      : cs(coefficients) {
    for (Eigen::Index i = 0; i < db.size(); ++i) nb.push_back(lwr::Neighbour{i, 0.0, 1.0});
    out = db.demo_dmp(like);
    ts = Eigen::VectorXd::LinSpaced(2001, 0.0, out.tau);
  }
  OrientationQuery query(const PreparedDatabase& db, std::size_t nearest) {
    return OrientationQuery{
        db, nb, cs, nearest, db.rollout_of(nb[nearest].index, scratch), out, ts, 0.1 * out.tau};
  }
};

}  // namespace

TEST_CASE("the dispatch gives each method its functions", "[orientation_method]") {
  CHECK(orientation_method(GeneralizeMethod::paper).targets == &paper_difference_vectors);
  CHECK(orientation_method(GeneralizeMethod::paper).sample == &paper_orientation);
  CHECK(orientation_method(GeneralizeMethod::naive).targets == nullptr);
  CHECK(orientation_method(GeneralizeMethod::naive).sample == &naive_orientation);
}

TEST_CASE("paper: difference vectors of Eq. 19 to the nearest demo", "[orientation_method]") {
  const PreparedDatabase& db = three_demos();
  Setup setup(db, Eigen::Vector3d(0.0, 1.0, 0.0), 1);
  const OrientationQuery q = setup.query(db, 1);  // demo k at 20 degrees
  for (std::size_t i = 0; i < 3; ++i) {
    const MatrixX3 rs = paper_difference_vectors(q, i);
    REQUIRE(rs.rows() == db.demo(static_cast<Eigen::Index>(i)).ts.size());
    // At the start all demos share the family's start; at the end they are their query angles
    // apart (half-angle log: half of it), to within the fit error of demo k's DMP.
    const double apart = std::abs(static_cast<double>(i) - 1.0) * 20.0 * kDeg;
    INFO("neighbour " << i);
    CHECK(rs.row(0).norm() < 1e-4);
    CHECK(2.0 * rs.row(rs.rows() - 1).norm() == Approx(apart).margin(2e-3));
  }
}

TEST_CASE("paper: Eq. 26 with r = 0 is the nearest demo's DMP and ends at the goal",
          "[orientation_method]") {
  const PreparedDatabase& db = three_demos();
  Setup setup(db, Eigen::Vector3d(0.0, 0.0, 1.0), 2);
  const OrientationQuery q = setup.query(db, 0);  // demo k at 0 degrees, the goal of 40
  const Eigen::MatrixXd v = Eigen::MatrixXd::Zero(setup.out.basis.size(), 3);
  const OrientationSamples s = paper_orientation(q, v);
  REQUIRE(s.qs.size() == 2001);
  REQUIRE(s.blended.size() == 2001);
  REQUIRE(s.rs.rows() == 2001);
  CHECK(s.rs.cwiseAbs().maxCoeff() == 0.0);
  const double to_k = db.demo_dmp(0).tau / setup.out.tau;
  double worst = 0.0;
  for (Eigen::Index j = 0; j < setup.ts.size(); ++j) {
    const Quat q_k = q.rollout_k.at(setup.ts(j) * to_k);
    worst = std::max(worst, distance(s.qs[static_cast<std::size_t>(j)], q_k));
  }
  CHECK(worst < 1e-15);
  // The end window blends into the goal of demo 2, 40 degrees from demo k's.
  CHECK(distance(s.blended.back(), setup.out.goal_o) < 1e-12);
  CHECK(distance(s.blended.front(), s.qs.front()) < 1e-15);
}

TEST_CASE("naive: the component mean is the one demo it weights, or the midpoint of two",
          "[orientation_method]") {
  const PreparedDatabase& db = three_demos();
  {
    Setup setup(db, Eigen::Vector3d(0.0, 0.0, 1.0), 2);
    const OrientationSamples s = naive_orientation(setup.query(db, 1), Eigen::MatrixXd());
    CHECK(s.rs.rows() == 0);
    const PreparedDatabase::Rollout& r2 = db.demo(2).rollout;
    REQUIRE(!r2.qs.empty());
    double worst = 0.0;
    for (Eigen::Index j = 0; j < setup.ts.size(); ++j) {
      worst = std::max(worst, distance(s.qs[static_cast<std::size_t>(j)], r2.at(setup.ts(j))));
    }
    CHECK(worst < 1e-15);
    CHECK(distance(s.blended.back(), setup.out.goal_o) < 1e-12);
  }
  {
    // Demos 0 and 2 with equal weights: the normalized sum is the SLERP midpoint.
    Setup setup(db, Eigen::Vector3d(0.5, 0.0, 0.5), 1);
    const OrientationSamples s = naive_orientation(setup.query(db, 1), Eigen::MatrixXd());
    const PreparedDatabase::Rollout& r0 = db.demo(0).rollout;
    const PreparedDatabase::Rollout& r2 = db.demo(2).rollout;
    const double tau = setup.out.tau;
    double worst = 0.0;
    for (Eigen::Index j = 0; j < setup.ts.size(); j += 50) {
      const double t = setup.ts(j);
      const Quat mid =
          slerp(r0.at(t * db.demo_dmp(0).tau / tau), r2.at(t * db.demo_dmp(2).tau / tau), 0.5);
      worst = std::max(worst, distance(s.qs[static_cast<std::size_t>(j)], mid));
    }
    CHECK(worst < 1e-12);
  }
}

