// The tools' guard around every HDF5 read (io::Hdf5ReadWatch): a deadline, and a fault of the
// reading thread turned into one line naming the file. Process-wide (signal handlers, the alarm
// timer, _exit), so it lives with the tools, never in the library.
#pragma once

#include <cstdint>
#include <string>

namespace cdmp::cli {

/// While alive, ends the process with a one-line error naming `name` (exit status 1, or the one
/// set with set_exit_status) if the HDF5 library has not returned within `seconds`, or if the
/// reading thread faults (SIGSEGV, SIGBUS, SIGFPE, SIGILL): libhdf5 1.10 loops forever in its
/// global heap on some corrupted files and overruns its buffers on others (found by fuzz-hdf5;
/// fuzz/known-libhdf5/), and a library call cannot be interrupted or repaired any other way.
/// The faults are left to the sanitizer in a sanitizer build. install_hdf5_deadline puts one
/// around every HDF5 read of the io library. Uses SIGALRM and the fault signals; one at a time
/// per process.
class Hdf5Deadline {
 public:
  Hdf5Deadline(const std::string& name, unsigned seconds);
  ~Hdf5Deadline();
  Hdf5Deadline(const Hdf5Deadline&) = delete;
  Hdf5Deadline& operator=(const Hdf5Deadline&) = delete;
  /// The deadline for a file of `bytes`: 30 s plus 1 s per 10 MB (cdmp reads HDF5 at GB/s).
  static unsigned seconds_for(std::uintmax_t bytes);
  /// The exit status of those ends (the tool's failure status: run_main sets it).
  static void set_exit_status(int status);

  /// While alive, the running deadline (if any) is stopped, then restarted with the time it had
  /// left, and faults are not caught: for work between HDF5 calls that is not the library's
  /// (io::for_each_trajectory's sink). Without a deadline of this class it does nothing, so that
  /// another user of the process' alarm timer (libFuzzer's -timeout) keeps its timer.
  class Pause {
   public:
    Pause();
    ~Pause();
    Pause(const Pause&) = delete;
    Pause& operator=(const Pause&) = delete;

   private:
    unsigned left_ = 0;  // seconds; 0 when no deadline was running
  };
};

/// Installs, for the rest of the process, an io::Hdf5ReadWatch that puts an Hdf5Deadline of
/// Hdf5Deadline::seconds_for(bytes) around every HDF5 read and pauses it while the reader runs the
/// caller's sink; the process ends with `failure_status` when it expires or libhdf5 faults.
/// Called by run_main.
void install_hdf5_deadline(int failure_status);

}  // namespace cdmp::cli
