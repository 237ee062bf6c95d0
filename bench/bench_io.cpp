// Trajectory files in memory: format_csv / read_csv and format_hdf5 / read_hdf5 of a 10 s, 1 kHz
// trajectory with every derivative (the size the pipeline target names), in MB/s of the
// file's bytes. Baselines in the same run: std::strtod over the same CSV text (the floor of any
// parser that converts every number) and std::to_chars (shortest round-trip digits) of the same
// numbers (the floor of a bit-exact formatter).
#include <benchmark/benchmark.h>

#include <charconv>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench_common.hpp"
#include "cdmp/io/trajectory_io.hpp"

namespace {

const cdmp::Database& database() {
  static const cdmp::Database db{cdmp::bench::recording(10001)};
  return db;
}

const std::string& csv_text() {
  static const std::string text = cdmp::io::format_csv(database(), cdmp::io::WriteOptions{});
  return text;
}

const std::string& hdf5_bytes() {
  static const std::string bytes = [] {
    cdmp::io::WriteOptions options;
    options.format = cdmp::io::TrajectoryFormat::hdf5;
    return cdmp::io::format_hdf5(database(), options);
  }();
  return bytes;
}

void bytes(benchmark::State& state, std::size_t n) {
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(n));
  state.counters["file_MB"] = static_cast<double>(n) / 1e6;
}

void BM_format_csv(benchmark::State& state) {
  const cdmp::Database& db = database();
  std::size_t n = 0;
  for (auto _ : state) {
    const std::string text = cdmp::io::format_csv(db, cdmp::io::WriteOptions{});
    n = text.size();
    benchmark::DoNotOptimize(text.data());
  }
  bytes(state, n);
}
BENCHMARK(BM_format_csv)->Unit(benchmark::kMillisecond);

void BM_read_csv(benchmark::State& state) {
  const std::string& text = csv_text();
  for (auto _ : state) {
    const cdmp::Database db = cdmp::io::read_csv(text, "bench.csv", cdmp::io::ReadOptions{});
    benchmark::DoNotOptimize(db.front().ps.data());
  }
  bytes(state, text.size());
}
BENCHMARK(BM_read_csv)->Unit(benchmark::kMillisecond);

void BM_format_hdf5(benchmark::State& state) {
  const cdmp::Database& db = database();
  cdmp::io::WriteOptions options;
  options.format = cdmp::io::TrajectoryFormat::hdf5;
  std::size_t n = 0;
  for (auto _ : state) {
    const std::string image = cdmp::io::format_hdf5(db, options);
    n = image.size();
    benchmark::DoNotOptimize(image.data());
  }
  bytes(state, n);
}
BENCHMARK(BM_format_hdf5)->Unit(benchmark::kMillisecond);

void BM_read_hdf5(benchmark::State& state) {
  const std::string& image = hdf5_bytes();
  for (auto _ : state) {
    const cdmp::Database db = cdmp::io::read_hdf5(image, "bench.h5", cdmp::io::ReadOptions{});
    benchmark::DoNotOptimize(db.front().ps.data());
  }
  bytes(state, image.size());
}
BENCHMARK(BM_read_hdf5)->Unit(benchmark::kMillisecond);

// Every number of the CSV text through std::strtod, separators skipped, comment and header lines
// skipped: no validation, no storage.
void BM_baseline_strtod(benchmark::State& state) {
  const std::string& text = csv_text();
  for (auto _ : state) {
    double sum = 0.0;
    const char* p = text.c_str();
    const char* end = p + text.size();
    while (p < end) {
      if (*p == '#' || (*p >= 'a' && *p <= 'z')) {  // comment or header line
        while (p < end && *p != '\n') ++p;
        ++p;
        continue;
      }
      char* next = nullptr;
      sum += std::strtod(p, &next);
      p = next;
      while (p < end && (*p == ',' || *p == '\n')) ++p;
    }
    benchmark::DoNotOptimize(sum);
  }
  bytes(state, text.size());
}
BENCHMARK(BM_baseline_strtod)->Unit(benchmark::kMillisecond);

// The same count of numbers (the trajectory's) as shortest round-trip digits with std::to_chars,
// comma separated, into one string.
void BM_baseline_to_chars(benchmark::State& state) {
  const cdmp::Trajectory& traj = database().front();
  std::vector<double> values;
  for (Eigen::Index j = 0; j < traj.size(); ++j) {
    values.push_back(traj.ts(j));
    for (int k = 0; k < 3; ++k) values.push_back(traj.ps(j, k));
    values.push_back(traj.qs[static_cast<std::size_t>(j)].w());
    values.push_back(traj.qs[static_cast<std::size_t>(j)].x());
    values.push_back(traj.qs[static_cast<std::size_t>(j)].y());
    values.push_back(traj.qs[static_cast<std::size_t>(j)].z());
    for (int k = 0; k < 3; ++k) {
      values.push_back((*traj.vs)(j, k));
      values.push_back((*traj.as)(j, k));
      values.push_back((*traj.omegas_world)(j, k));
      values.push_back((*traj.domegas_world)(j, k));
    }
  }
  std::size_t n = 0;
  for (auto _ : state) {
    std::string out;
    out.reserve(values.size() * 24);
    char buf[32];
    for (const double v : values) {
      const auto r = std::to_chars(buf, buf + sizeof buf, v);
      out.append(buf, r.ptr);
      out.push_back(',');
    }
    n = out.size();
    benchmark::DoNotOptimize(out.data());
  }
  bytes(state, n);
}
BENCHMARK(BM_baseline_to_chars)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  cdmp::bench::take_quick_flag(argc, argv);  // every benchmark here is small
  return cdmp::bench::run_benchmarks(argc, argv);
}
