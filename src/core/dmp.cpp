#include "cdmp/dmp.hpp"

#include <cmath>

namespace cdmp {

double phase(double t, double tau, double alpha_x) {
  return std::exp(-alpha_x * t / tau);  // Eq. 3 solved with x(0) = 1 (Eq. 20)
}

}  // namespace cdmp
