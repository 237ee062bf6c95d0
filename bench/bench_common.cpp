#include "bench_common.hpp"

#include <benchmark/benchmark.h>
#include <malloc.h>

#include <cstring>

#include "cdmp/fit.hpp"

namespace cdmp::bench {

synthetic::SlerpFamily family(Eigen::Index samples, double duration) {
  synthetic::SlerpFamily f;
  f.duration = duration;
  f.rate_hz = static_cast<double>(samples - 1) / duration;
  f.translation = Eigen::Vector3d(0.3, -0.1, 0.2);
  return f;
}

Trajectory demo(Eigen::Index samples, double duration) {
  Eigen::VectorXd query(1);
  query << 60.0;
  return synthetic::slerp_trajectory(family(samples, duration), query, "bench");
}

Trajectory recording(Eigen::Index samples) {
  return demo(samples, static_cast<double>(samples - 1) / kRecordingRate);
}

CartesianDmp fitted_dmp(int n_basis) {
  FitOptions options;
  options.n_basis = n_basis;
  options.smoothing.enabled = false;
  return fit(recording(2001), options);
}

bool take_quick_flag(int& argc, char** argv) {
  bool found = false;
  int kept = 0;
  for (int i = 0; i < argc; ++i) {
    if (i > 0 && std::strcmp(argv[i], "--quick") == 0) {
      found = true;
    } else {
      argv[kept++] = argv[i];
    }
  }
  argc = kept;
  return found;
}

int run_benchmarks(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

std::size_t heap_in_use() {
  const struct mallinfo2 info = mallinfo2();
  return info.uordblks + info.hblkhd;
}

}  // namespace cdmp::bench
