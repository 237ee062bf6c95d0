// Generalization (Kramberger 2016, Sec. IV): preparing a database once and answering one query,
// which includes the re-fit of the orientation DMP at servo rate.
//  - paper size: 11 demos x 1000 samples (2 s), N = 30, 1-D queries (BM_prepare_paper,
//    BM_query_paper);
//  - scaling: 11/12, 100, 1000/1024 and 10000 demos of 201 samples (2 s at 100 Hz, DMPs
//    integrated densely at 5 ms so that 10000 demos fit in memory), 1-D queries and 2-D grids,
//    with the default bandwidth (2 x the median spacing: about 3 demos inside the kernel in 1-D,
//    about 12 in 2-D). The per-query time of the 10000-demo database is read against the
//    100-demo one of the same run.
// Counters of the scaling queries: neighbours (demos with K > 0), prepare_ms (one preparation,
// timed once), raw_MB (heap held by the database of trajectories) and prepared_MB (heap held by
// the prepared database), both measured with mallinfo2.
#include <benchmark/benchmark.h>

#include <chrono>
#include <memory>

#include "bench_common.hpp"
#include "cdmp/generalize.hpp"

namespace {

constexpr int kBasis = 30;
constexpr double kAngleMax = 90.0;  // degrees: the paper's valve range

cdmp::PrepareOptions prepare_options(double dense_dt) {
  cdmp::PrepareOptions options;
  options.fit.n_basis = kBasis;
  options.dense_dt = dense_dt;
  return options;
}

// The database: `count` demos along the first query dimension, `count2` along the second
// (0 = 1-D queries), each of `samples` samples over 2 s.
cdmp::Database make_database(int count, int count2, Eigen::Index samples) {
  cdmp::synthetic::DatabaseSpec spec;
  spec.count = count;
  spec.count2 = count2;
  spec.angle_max = kAngleMax;
  spec.angle2_max = kAngleMax;
  return cdmp::synthetic::slerp_database(cdmp::bench::family(samples, 2.0), spec);
}

// A query between the grid points, so that no demo is hit exactly.
Eigen::VectorXd query_of(int dims) {
  Eigen::VectorXd q(dims);
  q(0) = 40.1234;
  if (dims == 2) q(1) = 50.4321;
  return q;
}

// ---- paper size ------------------------------------------------------------------------------

const cdmp::Database& paper_database() {
  static const cdmp::Database db = make_database(11, 0, 1000);
  return db;
}

void BM_prepare_paper(benchmark::State& state) {
  const cdmp::Database& db = paper_database();
  const cdmp::PrepareOptions options = prepare_options(0.001);
  for (auto _ : state) {
    const cdmp::PreparedDatabase prepared(db, options, "bench");
    benchmark::DoNotOptimize(&prepared);
  }
}
BENCHMARK(BM_prepare_paper)->Unit(benchmark::kMillisecond);

void BM_query_paper(benchmark::State& state) {
  const cdmp::PreparedDatabase prepared(paper_database(), prepare_options(0.001), "bench");
  const Eigen::VectorXd query = query_of(1);
  const cdmp::GeneralizeOptions options;
  for (auto _ : state) {
    const cdmp::CartesianDmp dmp = cdmp::generalize(prepared, query, options, "query");
    benchmark::DoNotOptimize(dmp.weights_o.data());
  }
}
BENCHMARK(BM_query_paper)->Unit(benchmark::kMillisecond);

// ---- scaling ---------------------------------------------------------------------------------

struct Scaled {
  int count = 0, count2 = 0;
  std::unique_ptr<cdmp::PreparedDatabase> prepared;
  double prepare_ms = 0.0;
  double raw_mb = 0.0;
  double prepared_mb = 0.0;
};

// One prepared database at a time is kept (the benchmarks run in order), so the 10000-demo ones
// never coexist.
const Scaled& scaled(int count, int count2) {
  static Scaled current;
  if (current.prepared && current.count == count && current.count2 == count2) return current;
  current = Scaled{};
  const std::size_t heap0 = cdmp::bench::heap_in_use();
  const cdmp::Database db = make_database(count, count2, 201);
  const std::size_t heap1 = cdmp::bench::heap_in_use();
  const auto start = std::chrono::steady_clock::now();
  current.prepared = std::make_unique<cdmp::PreparedDatabase>(db, prepare_options(0.005), "bench");
  const auto stop = std::chrono::steady_clock::now();
  const std::size_t heap2 = cdmp::bench::heap_in_use();
  current.count = count;
  current.count2 = count2;
  current.prepare_ms = std::chrono::duration<double, std::milli>(stop - start).count();
  current.raw_mb = static_cast<double>(heap1 - heap0) / 1e6;
  current.prepared_mb = static_cast<double>(heap2 - heap1) / 1e6;
  return current;
}

// Args: demos along the first dimension, along the second (0 = 1-D queries).
void BM_query_scaling(benchmark::State& state) {
  const int count = static_cast<int>(state.range(0));
  const int count2 = static_cast<int>(state.range(1));
  const Scaled& s = scaled(count, count2);
  const Eigen::VectorXd query = query_of(count2 > 0 ? 2 : 1);
  const cdmp::GeneralizeOptions options;
  cdmp::GeneralizeDiagnostics diagnostics;
  for (auto _ : state) {
    const cdmp::CartesianDmp dmp =
        cdmp::generalize(*s.prepared, query, options, "query", -1, &diagnostics);
    benchmark::DoNotOptimize(dmp.weights_o.data());
  }
  state.counters["demos"] = static_cast<double>(s.prepared->size());
  state.counters["neighbours"] = static_cast<double>(diagnostics.neighbours.size());
  state.counters["prepare_ms"] = s.prepare_ms;
  state.counters["raw_MB"] = s.raw_mb;
  state.counters["prepared_MB"] = s.prepared_mb;
}

// 1-D databases of M demos and 2-D grids of n x n demos; --quick stops at 1000 demos (the
// 10000-demo databases take seconds to prepare).
void register_scaling(bool quick) {
  auto* b = benchmark::RegisterBenchmark("BM_query_scaling", BM_query_scaling);
  b->ArgNames({"n1", "n2"})->Unit(benchmark::kMillisecond);
  for (const int m : {11, 100, 1000, 10000}) {
    if (!quick || m <= 1000) b->Args({m, 0});
  }
  b->Args({4, 3});
  b->Args({10, 10});
  b->Args({32, 32});
  if (!quick) b->Args({100, 100});
}

}  // namespace

int main(int argc, char** argv) {
  register_scaling(cdmp::bench::take_quick_flag(argc, argv));
  return cdmp::bench::run_benchmarks(argc, argv);
}
