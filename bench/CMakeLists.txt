# Benchmarks (Google Benchmark): one program per part of the library, all sharing the synthetic
# inputs of bench_common. scripts/bench.sh runs them and writes the table; tests/cli/bench_quick.sh
# runs them for a minimal time to prove they still work.
find_package(benchmark REQUIRED)

add_library(cdmp_bench_common STATIC bench_common.cpp)
target_link_libraries(cdmp_bench_common PUBLIC cdmp::io benchmark::benchmark
                      PRIVATE cdmp_warnings)

foreach(part core fit io generalize)
  add_executable(cdmp_bench_${part} bench_${part}.cpp)
  target_link_libraries(cdmp_bench_${part} PRIVATE cdmp_bench_common cdmp_warnings)
endforeach()

# Not a Google Benchmark program (scripts/bench.sh runs cdmp_bench_*): bench/memory.sh's measure
# of a prepared database's own size.
add_executable(cdmp_prepared_bytes prepared_bytes.cpp)
target_link_libraries(cdmp_prepared_bytes PRIVATE cdmp_bench_common cdmp_tools_common cdmp_warnings)
