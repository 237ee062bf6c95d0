// Fits a DMP to the exact minimum-jerk SLERP movement of cdmp's synthetic family and runs it
// back; prints the largest orientation error (Eq. 9, rad) and position error (m), and exits 1
// unless both are small. Uses cdmp::core only.
#include <cdmp/compare.hpp>
#include <cdmp/fit.hpp>
#include <cdmp/rollout.hpp>
#include <cdmp/synthetic.hpp>
#include <cstdio>

int main() {
  cdmp::synthetic::SlerpFamily family;
  family.translation = Eigen::Vector3d(0.1, -0.2, 0.3);
  Eigen::VectorXd query(1);
  query << 40.0;
  const cdmp::Trajectory demo = cdmp::synthetic::slerp_trajectory(family, query, "demo");
  const cdmp::CartesianDmp dmp = cdmp::fit(demo, cdmp::FitOptions{});
  cdmp::RunOptions run;
  run.dt = 0.002;
  run.integrator = cdmp::Integrator::rk4;
  const cdmp::Trajectory again = cdmp::rollout(dmp, run);
  const cdmp::Comparison c = cdmp::compare_trajectories(demo, again);
  std::printf("max orientation error %.3g rad, max position error %.3g m\n", c.orientation.max,
              c.position.max);
  return c.orientation.max < 1e-2 && c.position.max < 1e-3 ? 0 : 1;
}
