// The heap a prepared database holds (cdmp/prepared_database.hpp), for bench/memory.sh: reads the
// trajectory file given, prepares it with lwr-generalize's default options and prints the bytes
// the PreparedDatabase added to the heap (mallinfo2, in use after minus before), one integer;
// with N, with -N N instead of --basis auto.
//   cdmp_prepared_bytes DATABASE [N]
#include <cstdio>
#include <exception>
#include <memory>

#include "bench_common.hpp"
#include "cdmp/io/trajectory_io.hpp"
#include "cdmp/prepared_database.hpp"
#include "common/fit_options.hpp"

int main(int argc, char** argv) {
  if (argc != 2 && argc != 3) {
    std::fprintf(stderr, "usage: cdmp_prepared_bytes DATABASE [N]\n");
    return 2;
  }
  try {
    std::unique_ptr<cdmp::Database> db =
        std::make_unique<cdmp::Database>(cdmp::io::read_trajectories(argv[1]));
    cdmp::PrepareOptions options;
    cdmp::cli::FitArgs fit;  // lwr-generalize's defaults
    if (argc == 3) fit.basis = argv[2];
    options.fit = fit.resolve();
    const std::size_t before = cdmp::bench::heap_in_use();
    const auto prepared = std::make_unique<cdmp::PreparedDatabase>(*db, options, argv[1]);
    const std::size_t after = cdmp::bench::heap_in_use();
    std::printf("%zu\n", after - before);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cdmp_prepared_bytes: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
