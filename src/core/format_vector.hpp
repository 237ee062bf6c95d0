// Private to the library: a query or other short vector in a message, as "1,2.5,-3".
#pragma once

#include <fmt/format.h>

#include <Eigen/Core>
#include <string>

namespace cdmp::detail {

inline std::string format_vector(const Eigen::VectorXd& v) {
  std::string out;
  for (Eigen::Index i = 0; i < v.size(); ++i) out += fmt::format("{}{:g}", i ? "," : "", v(i));
  return out;
}

}  // namespace cdmp::detail
