// The minimum-jerk time scaling (Flash and Hogan 1985): s(u) = 10u^3 - 15u^4 + 6u^5 on u in
// [0, 1], whose first and second derivatives vanish at both ends. The synthetic families move
// along it (cdmp/synthetic.hpp), and every blend of the generalization is weighted by it
// (cdmp/orientation_method.hpp), so a blend adds no velocity or acceleration where it starts or
// ends.
#pragma once

namespace cdmp {

/// s(u); outside [0, 1] at rest: 0 before, 1 after.
double min_jerk(double u);
/// ds/du; 0 outside (0, 1).
double min_jerk_d1(double u);
/// d^2s/du^2; 0 outside (0, 1).
double min_jerk_d2(double u);

}  // namespace cdmp
