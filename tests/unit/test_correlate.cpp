// The sliding weighted sums of the smoothing's interior samples (src/core/correlate.hpp).
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "../../src/core/correlate.hpp"

TEST_CASE("correlate: sums written out by hand", "[smoothing][correlate]") {
  // out[j] = 1 x[j] + 2 x[j + 1] - 1 x[j + 2] with x = 1, 2, 4, 8, 16, 32.
  const std::vector<double> w{1.0, 2.0, -1.0};
  const std::vector<double> x{1.0, 2.0, 4.0, 8.0, 16.0, 32.0};
  std::vector<double> out(4, -7.0);
  cdmp::detail::correlate(w.data(), 3, x.data(), 4, out.data());
  CHECK(out == std::vector<double>{1.0, 2.0, 4.0, 8.0});  // 1 + 4 - 4, 2 + 8 - 8, ...
  cdmp::detail::correlate_scalar(w.data(), 3, x.data(), 4, out.data());
  CHECK(out == std::vector<double>{1.0, 2.0, 4.0, 8.0});
}

TEST_CASE("correlate: every block size and tail against the scalar sums",
          "[smoothing][correlate]") {
  // Integers small enough that every partial sum is exact: both paths must agree exactly, for
  // output counts that take the 32-wide blocks, the 4-wide ones and the last 1-3 outputs.
  std::mt19937_64 engine(20261218);
  for (const Eigen::Index taps : {1, 2, 5, 31, 271}) {
    for (const Eigen::Index n : {0, 1, 3, 4, 7, 31, 32, 33, 68, 100}) {
      std::vector<double> w(static_cast<std::size_t>(taps));
      std::vector<double> x(static_cast<std::size_t>(n + taps - 1));
      for (double& v : w) v = static_cast<double>(static_cast<int>(engine() % 201) - 100);
      for (double& v : x) v = static_cast<double>(static_cast<int>(engine() % 201) - 100);
      std::vector<double> fast(static_cast<std::size_t>(n) + 1, 12345.0);
      std::vector<double> slow(static_cast<std::size_t>(n) + 1, 12345.0);
      cdmp::detail::correlate(w.data(), taps, x.data(), n, fast.data());
      cdmp::detail::correlate_scalar(w.data(), taps, x.data(), n, slow.data());
      INFO("taps " << taps << ", n " << n << ", avx2 " << cdmp::detail::correlate_vectorized());
      CHECK(fast == slow);
      CHECK(fast.back() == 12345.0);  // nothing written past n
    }
  }
}
