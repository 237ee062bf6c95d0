// Shared inputs of the benchmarks: synthetic demonstrations of a known size (the minimum-jerk SLERP
// family of cdmp/synthetic.hpp, with a moving position), fitted DMPs, and the heap in use, so
// that every program times the same data.
#pragma once

#include <Eigen/Core>
#include <cstddef>

#include "cdmp/dmp.hpp"
#include "cdmp/synthetic.hpp"
#include "cdmp/trajectory.hpp"

namespace cdmp::bench {

/// The SLERP family over `duration` seconds with `samples` samples (rate (samples - 1) /
/// duration), with a straight-line position movement so that both systems do real work.
synthetic::SlerpFamily family(Eigen::Index samples, double duration);

/// One demonstration of `samples` samples over `duration` seconds, with analytic derivatives,
/// goal rotation 60 degrees about the family's axis.
Trajectory demo(Eigen::Index samples, double duration);

/// The sample rate of recordings, Hz: a demonstration of T samples lasts (T - 1) / 1000 s.
inline constexpr double kRecordingRate = 1000.0;
/// demo(samples, (samples - 1) / kRecordingRate).
Trajectory recording(Eigen::Index samples);

/// A DMP with N kernels fitted (recorded derivatives, no smoothing) to recording(2001): 2 s.
CartesianDmp fitted_dmp(int n_basis);

/// Remove `--quick` from the arguments; true when it was there. A program given --quick registers
/// smaller problems where the full ones take seconds to set up (the names say the sizes run).
bool take_quick_flag(int& argc, char** argv);

/// Google Benchmark's main, after the program registered its benchmarks.
int run_benchmarks(int argc, char** argv);

/// Bytes of heap in use now (glibc mallinfo2), to measure what a data structure holds.
std::size_t heap_in_use();

}  // namespace cdmp::bench
