// Reading and writing trajectory files: CSV and HDF5, as ../shared/design.md and man/cdmp-formats.5
// describe them. Every reader validates what it read (cdmp/trajectory.hpp) and throws DataError
// naming the file and the line (CSV) or the object path (HDF5).
#pragma once

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

#include "cdmp/trajectory.hpp"

namespace cdmp::cli {
class AtomicOutput;
}  // namespace cdmp::cli

namespace cdmp::io {

enum class TrajectoryFormat { automatic, csv, hdf5 };

/// Order of generic quaternion columns q0,q1,q2,q3 in CSV input. Columns named qw,qx,qy,qz need
/// no order. `unstated` (the default) makes generic columns an error: the order is never guessed.
enum class QuatOrder { unstated, wxyz, xyzw };

struct ReadOptions {
  QuatOrder quat_order = QuatOrder::unstated;
  ValidationOptions validation;
};

struct WriteOptions {
  TrajectoryFormat format = TrajectoryFormat::csv;  ///< automatic is resolved by the caller
  /// Provenance lines: CSV `# ` comment lines, HDF5 root attribute `command`. Empty = none.
  std::vector<std::string> provenance;
  bool derivatives = true;  ///< write vs/as/omegas/domegas where the trajectory has them
};

/// The format of a file's content: HDF5 when it starts with the HDF5 signature (at offset 0,
/// 512, 1024, ...), else CSV. Never decided by the file name.
TrajectoryFormat detect_format(const std::string& bytes);

/// Read all demonstrations from `path` ("-" = stdin), format detected from the content.
/// `path` is used in messages.
Database read_trajectories(const std::string& path, const ReadOptions& options = {});

/// Read from bytes already in memory; `name` is the file name for messages.
Database read_trajectories_from_bytes(const std::string& bytes, const std::string& name,
                                      const ReadOptions& options = {});
Database read_csv(const std::string& text, const std::string& name, const ReadOptions& options);
Database read_hdf5(const std::string& bytes, const std::string& name, const ReadOptions& options);
/// While alive, ends the process with a one-line error naming `name` (exit status 1, or the one
/// set with set_exit_status) if the HDF5 library has not returned within `seconds`, or if the
/// reading thread faults (SIGSEGV, SIGBUS, SIGFPE, SIGILL): libhdf5 1.10 loops forever in its
/// global heap on some corrupted files and overruns its buffers on others (found by fuzz-hdf5;
/// fuzz/known-libhdf5/), and a library call cannot be interrupted or repaired any other way.
/// The faults are left to the sanitizer in a sanitizer build. read_trajectories,
/// read_trajectories_from_bytes and for_each_trajectory put one around every HDF5 read. Uses
/// SIGALRM and the fault signals; one at a time per process.
class Hdf5Deadline {
 public:
  Hdf5Deadline(const std::string& name, unsigned seconds);
  ~Hdf5Deadline();
  Hdf5Deadline(const Hdf5Deadline&) = delete;
  Hdf5Deadline& operator=(const Hdf5Deadline&) = delete;
  /// The deadline for a file of `bytes`: 30 s plus 1 s per 10 MB (cdmp reads HDF5 at GB/s).
  static unsigned seconds_for(std::uintmax_t bytes);
  /// The exit status of those ends (the tool's failure status: cli::run_main sets it).
  static void set_exit_status(int status);

  /// While alive, the running deadline (if any) is stopped, then restarted with the time it had
  /// left, and faults are not caught: for work between HDF5 calls that is not the library's
  /// (for_each_trajectory's sink). Without a deadline of this class it does nothing, so that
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

/// Called with each demo of a file as soon as it is read and checked: its index in the file, the
/// number of demos in the file, and the demo, which the sink may keep.
using DemoSink = std::function<void(std::size_t index, std::size_t count, Trajectory&& demo)>;

/// read_trajectories, but each demo goes to `sink` as soon as it is read and checked, so that
/// work on it can overlap the reading of the next and the file need not be held whole in memory
/// (cdmp-fit). The checks, their errors and their order are read_trajectories'; an error ends
/// the reading (the demos before it have been handed over). An HDF5 file given by its path is
/// read one demo group at a time, and the sink's time does not count towards its Hdf5Deadline;
/// other inputs are parsed whole first, then handed over one by one.
void for_each_trajectory(const std::string& path, const ReadOptions& options, const DemoSink& sink);

/// Read an HDF5 file by its path, through HDF5's own file driver: only the datasets come into
/// memory, not the whole file next to them as read_hdf5 needs (the peak of a large database).
Database read_hdf5_file(const std::string& path, const std::string& name,
                        const ReadOptions& options);
/// read_hdf5_file, each demo handed to `sink` as it is read (for_each_trajectory).
void read_hdf5_file_each(const std::string& path, const std::string& name,
                         const ReadOptions& options, const DemoSink& sink);

/// Write a database to `path` ("-" = stdout) atomically, in options.format.
void write_trajectories(const std::string& path, const Database& db, const WriteOptions& options);
/// write_trajectories into an open output, which the caller commits (make-synthetic commits it
/// with its query table). HDF5 for a file that is replaced at the end
/// (cli::AtomicOutput::replaces) is written by write_hdf5_file into the temporary file; for
/// stdout and devices its image is made in memory first.
void write_trajectories(cli::AtomicOutput& out, const Database& db, const WriteOptions& options);

/// The bytes of the file write_trajectories would write.
std::string format_csv(const Database& db, const WriteOptions& options);
/// `text` as one field of a CSV line, as format_csv writes a demo name: in double quotes (inner
/// quotes doubled) when it holds a comma, a quote or a line break, starts with '#' or has blanks
/// around it, so that the CSV reader reads it back as itself; else as it is.
std::string csv_field(const std::string& text);
std::string format_hdf5(const Database& db, const WriteOptions& options);
/// format_hdf5 written straight into the file `path` (created, or truncated) by libhdf5's file
/// driver, with no image of the file in memory; not atomic by itself (write_trajectories gives it
/// the temporary file of cli::AtomicOutput). Throws like format_hdf5; messages name the file
/// `name` (the target of that temporary file), or `path` when it is empty.
void write_hdf5_file(const std::string& path, const Database& db, const WriteOptions& options,
                     const std::string& name = "");

/// A query table: CSV with a `demo` column and one column per query dimension (any names, kept
/// in order). Returns demo name -> query, plus the column names.
struct QueryTable {
  std::vector<std::string> columns;             ///< names of the query dimensions
  std::map<std::string, Eigen::VectorXd> rows;  ///< demo name -> query
};
QueryTable read_query_table(const std::string& path);

}  // namespace cdmp::io
