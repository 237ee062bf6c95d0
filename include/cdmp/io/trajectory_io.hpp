// Reading and writing trajectory files: CSV and HDF5, as ../shared/design.md and man/cdmp-formats.5
// describe them. Every reader validates what it read (cdmp/trajectory.hpp) and throws DataError
// naming the file and the line (CSV) or the object path (HDF5).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

#include "cdmp/trajectory.hpp"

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
/// While alive, ends the process with a one-line error naming `name` (exit status 1) if the HDF5
/// library has not returned within `seconds`: libhdf5 1.10 loops forever in its global heap on some
/// corrupted files (found by fuzz-hdf5) and a library call cannot be interrupted any other way.
/// read_trajectories and read_trajectories_from_bytes put one around every HDF5 read. Uses SIGALRM;
/// one at a time per process.
class Hdf5Deadline {
 public:
  Hdf5Deadline(const std::string& name, unsigned seconds);
  ~Hdf5Deadline();
  Hdf5Deadline(const Hdf5Deadline&) = delete;
  Hdf5Deadline& operator=(const Hdf5Deadline&) = delete;
  /// The deadline for a file of `bytes`: 30 s plus 1 s per 10 MB (cdmp reads HDF5 at GB/s).
  static unsigned seconds_for(std::uintmax_t bytes);
};

/// Read an HDF5 file by its path, through HDF5's own file driver: only the datasets come into
/// memory, not the whole file next to them as read_hdf5 needs (the peak of a large database).
Database read_hdf5_file(const std::string& path, const std::string& name,
                        const ReadOptions& options);

/// Write a database to `path` ("-" = stdout) atomically, in options.format.
void write_trajectories(const std::string& path, const Database& db, const WriteOptions& options);

/// The bytes of the file write_trajectories would write.
std::string format_csv(const Database& db, const WriteOptions& options);
std::string format_hdf5(const Database& db, const WriteOptions& options);

/// A query table: CSV with a `demo` column and one column per query dimension (any names, kept
/// in order). Returns demo name -> query, plus the column names.
struct QueryTable {
  std::vector<std::string> columns;             ///< names of the query dimensions
  std::map<std::string, Eigen::VectorXd> rows;  ///< demo name -> query
};
QueryTable read_query_table(const std::string& path);

}  // namespace cdmp::io
