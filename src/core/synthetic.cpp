#include "cdmp/synthetic.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "cdmp/error.hpp"

namespace cdmp::synthetic {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadPerDeg = kPi / 180.0;

void check_query(const SlerpFamily& family, const Eigen::VectorXd& query) {
  if (query.size() != 1 && query.size() != 2) {
    throw UsageError(fmt::format("a query of the slerp family has 1 or 2 values (degrees), got {}",
                                 query.size()));
  }
  if (!query.allFinite()) throw UsageError("the query holds a non-finite value");
  if (family.position_per_query.cols() < query.size()) {
    throw UsageError(fmt::format("position_per_query has {} columns, the query {} values",
                                 family.position_per_query.cols(), query.size()));
  }
}

// The rotation by `deg` degrees about `axis` (any length but zero), built from the half-angle
// exp of Eq. 10.
Quat rotation_about(const Eigen::Vector3d& axis, double deg, const char* what) {
  const double n = axis.norm();
  if (!(n > 0.0) || !std::isfinite(n)) {
    throw UsageError(fmt::format("the {} must be a finite non-zero vector", what));
  }
  return from_rotation_vector((deg * kRadPerDeg / n) * axis);
}

// Samples of a movement of `duration` s at `rate_hz`: round(duration * rate) + 1, at least 2.
Eigen::Index sample_count(double duration, double rate_hz) {
  if (!(duration > 0.0) || !std::isfinite(duration)) {
    throw UsageError(fmt::format("the duration must be positive, got {}", duration));
  }
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) {
    throw UsageError(fmt::format("the sampling rate must be positive, got {}", rate_hz));
  }
  const double intervals = std::round(duration * rate_hz);
  if (intervals < 1.0 || intervals > 1e8) {
    throw UsageError(fmt::format("{} s at {} Hz gives {} samples; need 2 to 1e8", duration, rate_hz,
                                 intervals + 1.0));
  }
  return static_cast<Eigen::Index>(intervals) + 1;
}

// A quaternion given by the user, normalized; any finite non-zero one is accepted.
Quat unit_or_throw(const Quat& q, const char* what) {
  const double n = q.norm();
  if (!(n > 0.0) || !std::isfinite(n)) {
    throw UsageError(fmt::format("the {} must be a finite non-zero quaternion", what));
  }
  return q.normalized();
}

Quat unit_start(const SlerpFamily& family) {
  return unit_or_throw(family.start, "start orientation");
}

// The time stamp of sample j of n over `duration`: the last one is exactly `duration`.
double stamp(double duration, Eigen::Index j, Eigen::Index n) {
  return duration * static_cast<double>(j) / static_cast<double>(n - 1);
}

void drop_derivatives(Trajectory& traj) {
  traj.vs.reset();
  traj.as.reset();
  traj.omegas_world.reset();
  traj.domegas_world.reset();
}

constexpr double kTwoPi = 2.0 * kPi;
// The time warp keeps w' = 1 + a cos(2 pi u) > 0 (time runs forward) for |a| < 1; 0.5 keeps the
// speed within a factor 3 of the nominal one.
constexpr double kMaxSpeedWarp = 0.5;
// A demo's duration is kept above this fraction of the nominal one, whatever the draw.
constexpr double kMinDurationFactor = 0.5;

// The valve movement from `start_deg` over `duration` s with time warp amplitude `warp`, and its
// analytic derivatives: theta(t) = s + (end - s) m(w(t/T)), w(u) = u + warp sin(2 pi u)/(2 pi).
Trajectory valve_motion(const ValveFamily& family, double start_deg, double duration, double warp,
                        const std::string& name) {
  if (!(family.radius >= 0.0) || !std::isfinite(family.radius) || !family.center.allFinite() ||
      !std::isfinite(family.end_angle)) {
    throw UsageError("the valve needs a finite centre, end angle and radius >= 0");
  }
  const Eigen::Index n = sample_count(duration, family.rate_hz);
  const Quat plane = unit_or_throw(family.plane, "valve plane");
  const Quat grasp = unit_or_throw(family.grasp, "grasp orientation");
  const Eigen::Matrix3d r_plane = plane.toRotationMatrix();
  const Eigen::Vector3d axis_world = r_plane.col(2);  // the valve's axis
  const double delta = (family.end_angle - start_deg) * kRadPerDeg;
  const double big_t = duration, r = family.radius;
  Trajectory traj;
  traj.name = name;
  traj.query = Eigen::VectorXd::Constant(1, start_deg);
  traj.ts.resize(n);
  traj.ps.resize(n, 3);
  traj.qs.resize(static_cast<std::size_t>(n));
  MatrixX3 vs(n, 3), as(n, 3), omegas_world(n, 3), domegas_world(n, 3);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double u = static_cast<double>(j) / static_cast<double>(n - 1);
    const double w = std::clamp(u + warp * std::sin(kTwoPi * u) / kTwoPi, 0.0, 1.0);
    const double w1 = 1.0 + warp * std::cos(kTwoPi * u), w2 = -kTwoPi * warp * std::sin(kTwoPi * u);
    const double theta = start_deg * kRadPerDeg + delta * min_jerk(w);
    const double theta1 = delta * min_jerk_d1(w) * w1 / big_t;  // rad/s, chain rule
    const double theta2 =
        delta * (min_jerk_d2(w) * w1 * w1 + min_jerk_d1(w) * w2) / (big_t * big_t);
    const Eigen::Vector3d radial(std::cos(theta), std::sin(theta), 0.0);
    const Eigen::Vector3d tangent(-std::sin(theta), std::cos(theta), 0.0);
    traj.ts(j) = stamp(big_t, j, n);
    traj.ps.row(j) = (family.center + r * (r_plane * radial)).transpose();
    vs.row(j) = (r * theta1 * (r_plane * tangent)).transpose();
    as.row(j) = (r * (r_plane * (theta2 * tangent - theta1 * theta1 * radial))).transpose();
    // q = plane * Rz(theta) * grasp: a rotation about the valve's axis, in the world frame
    // omega_world = theta' (plane z) (Eq. 6 with the rotation on the left).
    const Quat turn = from_rotation_vector(theta * Eigen::Vector3d::UnitZ());
    traj.qs[static_cast<std::size_t>(j)] = qmul(qmul(plane, turn), grasp);
    omegas_world.row(j) = (theta1 * axis_world).transpose();
    domegas_world.row(j) = (theta2 * axis_world).transpose();
  }
  traj.vs = std::move(vs);
  traj.as = std::move(as);
  traj.omegas_world = std::move(omegas_world);
  traj.domegas_world = std::move(domegas_world);
  return traj;
}

Eigen::Vector3d random_unit(Gaussian& gaussian) {
  Eigen::Vector3d e(gaussian(), gaussian(), gaussian());
  while (e.norm() == 0.0) e = Eigen::Vector3d(gaussian(), gaussian(), gaussian());
  return e.normalized();
}

}  // namespace

Quat slerp_goal_orientation(const SlerpFamily& family, const Eigen::VectorXd& query) {
  check_query(family, query);
  Quat g = qmul(rotation_about(family.axis, query(0), "axis"), unit_start(family));
  if (query.size() == 2) g = qmul(rotation_about(family.axis2, query(1), "axis2"), g);
  return g;
}

Eigen::Vector3d slerp_goal_position(const SlerpFamily& family, const Eigen::VectorXd& query) {
  check_query(family, query);
  return family.p_start + family.translation +
         family.position_per_query.leftCols(query.size()) * query;
}

Trajectory slerp_trajectory(const SlerpFamily& family, const Eigen::VectorXd& query,
                            const std::string& name) {
  const Eigen::Index n = sample_count(family.duration, family.rate_hz);
  const Quat q0 = unit_start(family);
  const Quat goal = slerp_goal_orientation(family, query);
  const Eigen::Vector3d p_goal = slerp_goal_position(family, query);
  // The fixed half-angle log (Eq. 8) of the whole rotation, the shorter way.
  const Eigen::Vector3d v = log_difference(goal, q0);
  const Eigen::Vector3d dp = p_goal - family.p_start;

  const double big_t = family.duration;
  Trajectory traj;
  traj.name = name;
  traj.query = query;
  traj.ts.resize(n);
  traj.ps.resize(n, 3);
  traj.qs.resize(static_cast<std::size_t>(n));
  MatrixX3 vs(n, 3), as(n, 3), omegas_world(n, 3), domegas_world(n, 3);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double t = stamp(big_t, j, n);
    const double u = static_cast<double>(j) / static_cast<double>(n - 1);
    const double m = min_jerk(u), m1 = min_jerk_d1(u), m2 = min_jerk_d2(u);
    traj.ts(j) = t;
    traj.ps.row(j) = (family.p_start + m * dp).transpose();
    vs.row(j) = (m1 / big_t * dp).transpose();
    as.row(j) = (m2 / (big_t * big_t) * dp).transpose();
    // q(t) = exp(m v) * q0 (Eq. 10); since v is fixed, dq/dt = 1/2 (0, 2 m'/T v) * q (Eq. 6).
    traj.qs[static_cast<std::size_t>(j)] = qmul(qexp(m * v), q0);
    omegas_world.row(j) = (2.0 * m1 / big_t * v).transpose();
    domegas_world.row(j) = (2.0 * m2 / (big_t * big_t) * v).transpose();
  }
  traj.vs = std::move(vs);
  traj.as = std::move(as);
  traj.omegas_world = std::move(omegas_world);
  traj.domegas_world = std::move(domegas_world);
  return traj;
}

std::vector<double> linspace(double lo, double hi, int count) {
  if (count < 1) throw UsageError(fmt::format("a count must be at least 1, got {}", count));
  if (!std::isfinite(lo) || !std::isfinite(hi)) throw UsageError("a range bound is not finite");
  std::vector<double> values(static_cast<std::size_t>(count), lo);
  for (int i = 1; i < count; ++i) {
    // Weighted from both ends and divided last: the ends are exact, and so is every value that
    // is representable when lo and hi are small integers (0..90 by 11 gives 36, not 36.0000001),
    // so a query typed on the command line reproduces a database demo bit for bit.
    const double w_lo = static_cast<double>(count - 1 - i), w_hi = static_cast<double>(i);
    values[static_cast<std::size_t>(i)] = (w_lo * lo + w_hi * hi) / static_cast<double>(count - 1);
  }
  return values;
}

std::string demo_name(std::size_t index, std::size_t total) {
  std::size_t width = 1;
  for (std::size_t largest = total > 0 ? total - 1 : 0; largest >= 10; largest /= 10) ++width;
  return fmt::format("demo_{:0{}}", index, std::max<std::size_t>(width, 2));
}

double Gaussian::operator()() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // Marsaglia's polar method on uniforms built from the top 53 bits of mt19937_64.
  constexpr double kTwoPowMinus53 = 1.0 / 9007199254740992.0;
  double a = 0.0, b = 0.0, r2 = 0.0;
  do {
    a = 2.0 * static_cast<double>(engine_() >> 11) * kTwoPowMinus53 - 1.0;
    b = 2.0 * static_cast<double>(engine_() >> 11) * kTwoPowMinus53 - 1.0;
    r2 = a * a + b * b;
  } while (r2 >= 1.0 || r2 == 0.0);
  const double f = std::sqrt(-2.0 * std::log(r2) / r2);
  spare_ = b * f;
  has_spare_ = true;
  return a * f;
}

void add_noise(Trajectory& traj, const NoiseSpec& noise, Gaussian& gaussian) {
  if (!(noise.orientation_rad >= 0.0) || !std::isfinite(noise.orientation_rad) ||
      !(noise.position_m >= 0.0) || !std::isfinite(noise.position_m)) {
    throw UsageError("noise standard deviations must be finite and not negative");
  }
  if (!noise.any()) return;
  for (Eigen::Index j = 0; j < traj.size(); ++j) {
    const Eigen::Vector3d dp(gaussian(), gaussian(), gaussian());
    const Eigen::Vector3d r(gaussian(), gaussian(), gaussian());  // full-angle rotation vector
    traj.ps.row(j) += (noise.position_m * dp).transpose();
    Quat& q = traj.qs[static_cast<std::size_t>(j)];
    q = qmul(from_rotation_vector(noise.orientation_rad * r), q).normalized();
  }
  drop_derivatives(traj);
}

std::vector<Eigen::VectorXd> database_queries(const DatabaseSpec& spec) {
  if (spec.count2 < 0) throw UsageError(fmt::format("count2 must be >= 0, got {}", spec.count2));
  const std::vector<double> as = linspace(spec.angle_min, spec.angle_max, spec.count);
  std::vector<Eigen::VectorXd> queries;
  if (spec.count2 == 0) {
    for (double a : as) queries.push_back(Eigen::VectorXd::Constant(1, a));
    return queries;
  }
  const std::vector<double> bs = linspace(spec.angle2_min, spec.angle2_max, spec.count2);
  for (double a : as) {
    for (double b : bs) queries.push_back(Eigen::Vector2d(a, b));
  }
  return queries;
}

Database slerp_database(const SlerpFamily& family, const DatabaseSpec& spec) {
  const std::vector<Eigen::VectorXd> queries = database_queries(spec);
  Gaussian gaussian(spec.seed);
  Database db;
  db.reserve(queries.size());
  for (std::size_t i = 0; i < queries.size(); ++i) {
    Trajectory demo = slerp_trajectory(family, queries[i], demo_name(i, queries.size()));
    add_noise(demo, spec.noise, gaussian);
    if (!spec.derivatives) drop_derivatives(demo);
    db.push_back(std::move(demo));
  }
  return db;
}

Trajectory valve_trajectory(const ValveFamily& family, const Eigen::VectorXd& query,
                            const std::string& name) {
  if (query.size() != 1 || !query.allFinite()) {
    throw UsageError(
        fmt::format("a query of the valve family is one finite start angle in "
                    "degrees, got {} values",
                    query.size()));
  }
  return valve_motion(family, query(0), family.duration, 0.0, name);
}

Database valve_database(const ValveFamily& family, const ValveSpec& spec) {
  const HumanVariation& v = spec.variation;
  for (double x : {v.duration_rel, v.speed_warp, v.tremor_rad, v.tremor_m, v.tremor_hz}) {
    if (!(x >= 0.0) || !std::isfinite(x)) {
      throw UsageError("the human variation parameters must be finite and not negative");
    }
  }
  if (spec.angles.empty()) throw UsageError("a valve database needs at least one angle");
  const bool varied =
      v.duration_rel > 0.0 || v.speed_warp > 0.0 || v.tremor_rad > 0.0 || v.tremor_m > 0.0;
  Gaussian gaussian(spec.seed);
  Database db;
  for (std::size_t i = 0; i < spec.angles.size(); ++i) {
    // The draws of a demo come in a fixed order, whichever parts are switched off.
    const double duration =
        family.duration * std::max(kMinDurationFactor, 1.0 + v.duration_rel * gaussian());
    const double warp = std::clamp(v.speed_warp * gaussian(), -kMaxSpeedWarp, kMaxSpeedWarp);
    const Eigen::Vector3d tremor_axis = random_unit(gaussian), tremor_dir = random_unit(gaussian);
    const double phase_q = kTwoPi * gaussian(), phase_p = kTwoPi * gaussian();
    Trajectory demo =
        valve_motion(family, spec.angles[i], duration, warp, demo_name(i, spec.angles.size()));
    for (Eigen::Index j = 0; j < demo.size(); ++j) {
      const double arg = kTwoPi * v.tremor_hz * demo.ts(j);
      Quat& q = demo.qs[static_cast<std::size_t>(j)];
      q = qmul(from_rotation_vector(v.tremor_rad * std::sin(arg + phase_q) * tremor_axis), q);
      demo.ps.row(j) += (v.tremor_m * std::sin(arg + phase_p) * tremor_dir).transpose();
    }
    if (varied) drop_derivatives(demo);
    add_noise(demo, spec.noise, gaussian);
    db.push_back(std::move(demo));
  }
  return db;
}

}  // namespace cdmp::synthetic
