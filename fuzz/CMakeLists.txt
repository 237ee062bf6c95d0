# libFuzzer targets for the readers (preset `fuzz`, clang): fuzz-csv, fuzz-json, fuzz-hdf5,
# fuzz-npy, fuzz-robomimic, fuzz-mcap.
# scripts/fuzz.sh runs each for a bounded time.
foreach(reader csv json hdf5 npy robomimic mcap)
  add_executable(fuzz-${reader} fuzz_${reader}.cpp)
  target_link_libraries(fuzz-${reader} PRIVATE cdmp::io)
  target_compile_options(fuzz-${reader} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz-${reader} PRIVATE -fsanitize=fuzzer)
endforeach()
