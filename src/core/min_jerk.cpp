#include "cdmp/min_jerk.hpp"

namespace cdmp {

double min_jerk(double u) {
  if (u <= 0.0) return 0.0;
  if (u >= 1.0) return 1.0;
  return u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}

double min_jerk_d1(double u) {
  if (u <= 0.0 || u >= 1.0) return 0.0;
  const double w = u * (1.0 - u);
  return 30.0 * w * w;  // 30u^2 - 60u^3 + 30u^4
}

double min_jerk_d2(double u) {
  if (u <= 0.0 || u >= 1.0) return 0.0;
  return 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u);  // 60u - 180u^2 + 120u^3
}

}  // namespace cdmp
