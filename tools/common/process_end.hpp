// How a tool's process ends, once run_main has returned its exit status (issue 18, item 2).
#pragma once

namespace cdmp::cli {

/// Ends the process with `status` without running the exit handlers: the HDF5 C++ library's
/// H5close and the destructors of static objects took 15 % of the instructions of
/// `cdmp-fit --version` (valgrind --tool=callgrind; bench/README.md, "Start-up"), and nothing of
/// them is output: run_main has flushed and closed stdout, and every file a tool writes is closed
/// where it is written, before run returns (atomic outputs; HDF5 files, also by path). Flushes the
/// C and C++ streams first. A sanitizer build exits normally, for LeakSanitizer's report.
[[noreturn]] void end_process(int status);

}  // namespace cdmp::cli
