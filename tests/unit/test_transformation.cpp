// The transformation systems written once (cdmp/transformation.hpp): the accelerations of the
// rollout and the forcing targets of the fit are the same equations.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "cdmp/transformation.hpp"

using cdmp::Formulation;
using cdmp::Quat;

TEST_CASE("the accelerations of the default formulation, by hand", "[transformation]") {
  const cdmp::DmpConstants k;  // alpha_z 48, beta_z 12
  const Formulation ude = Formulation::ude2014_quaternion;
  const double tau = 2.0;
  // Position at rest 0.1 m short of the goal along x, no forcing:
  // dz/dt = alpha_z beta_z 0.1 / tau = 28.8.
  const Eigen::Vector3d zdot = cdmp::position_acceleration(
      ude, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d(0.1, 0.0, 0.0),
      Eigen::Vector3d::Zero(), 1.0 / tau, k);
  CHECK(zdot.isApprox(Eigen::Vector3d(28.8, 0.0, 0.0), 1e-14));
  // Orientation at rest 0.5 rad short of the goal about z: 2 log(g * conj(q)) = (0, 0, 0.5), so
  // d(eta)/dt = alpha_z beta_z 0.5 / tau = 144 about z; a forcing value adds f / tau, and eta
  // subtracts alpha_z eta / tau.
  const Quat goal = cdmp::quat_wxyz(std::cos(0.25), 0.0, 0.0, std::sin(0.25));
  const Eigen::Vector3d etadot =
      cdmp::orientation_acceleration(ude, cdmp::quat_identity(), Eigen::Vector3d::Zero(), goal,
                                     Eigen::Vector3d::Zero(), 1.0 / tau, k);
  CHECK(etadot.isApprox(Eigen::Vector3d(0.0, 0.0, 144.0), 1e-14));
  const Eigen::Vector3d forced =
      cdmp::orientation_acceleration(ude, cdmp::quat_identity(), Eigen::Vector3d(0.0, 0.1, 0.0),
                                     goal, Eigen::Vector3d(2.0, 0.0, 0.0), 1.0 / tau, k);
  CHECK(forced.isApprox(Eigen::Vector3d(1.0, -2.4, 144.0), 1e-14));
  // The sign of the goal does not matter (the shorter-way log).
  Quat minus_goal = goal;
  minus_goal.coeffs() = -goal.coeffs();
  CHECK(cdmp::orientation_acceleration(ude, cdmp::quat_identity(), Eigen::Vector3d::Zero(),
                                       minus_goal, Eigen::Vector3d::Zero(), 1.0 / tau, k)
            .isApprox(etadot, 1e-14));
}

TEST_CASE("a forcing target is the forcing value that gives the acceleration", "[transformation]") {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto vec = [&] { return Eigen::Vector3d(u(rng), u(rng), u(rng)); };
  const cdmp::DmpConstants k{30.0, 7.5, 3.0};
  for (const Formulation formulation : {Formulation::ude2014_quaternion}) {
    for (int trial = 0; trial < 100; ++trial) {
      const double tau = 0.5 + u(rng) * u(rng) + 1.0;
      const Eigen::Vector3d y = vec(), v = vec(), goal_p = vec(), f_p = 10.0 * vec();
      // z = tau v, a = (dz/dt) / tau.
      const Eigen::Vector3d a =
          cdmp::position_acceleration(formulation, y, tau * v, goal_p, f_p, 1.0 / tau, k) / tau;
      CHECK(
          cdmp::position_forcing_target(formulation, y, v, a, tau, goal_p, k).isApprox(f_p, 1e-12));
      const Quat q = Quat(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng))).normalized();
      const Quat goal_o = Quat(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng))).normalized();
      const Eigen::Vector3d omega = vec(), f_o = 10.0 * vec();
      // eta = tau omega, domega = (d eta/dt) / tau.
      const Eigen::Vector3d domega =
          cdmp::orientation_acceleration(formulation, q, tau * omega, goal_o, f_o, 1.0 / tau, k) /
          tau;
      CHECK(cdmp::orientation_forcing_target(formulation, q, omega, domega, tau, goal_o, k)
                .isApprox(f_o, 1e-12));
    }
  }
}
