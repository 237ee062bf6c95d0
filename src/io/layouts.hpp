// The content detection of the trajectory layouts beyond CSV and HDF5, for the layout table
// (src/io/trajectory_io.cpp; robomimic datasets are told apart by the HDF5 reader, which opens
// the file once), the CSV reader of a stream and the reader of a file under another name.
// Private to src/io.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cdmp/error.hpp"
#include "cdmp/io/trajectory_io.hpp"

namespace cdmp::io {

class InputStream;

/// Whether `bytes` start with the .npy signature "\x93NUMPY" (src/io/npy.cpp).
bool has_npy_signature(std::string_view bytes);
/// Whether `bytes` start with the MCAP signature "\x89MCAP0\r\n" (src/io/mcap.cpp).
bool has_mcap_signature(std::string_view bytes);
/// Whether `bytes` start with the SQLite signature "SQLite format 3\0" (src/io/rosbag_sqlite.cpp).
bool has_sqlite_signature(std::string_view bytes);
/// The folder `path` of a ROS 2 recording (ros2 bag record's: metadata.yaml and the .mcap or .db3
/// files of a recording, split or not): its files read as one recording, one demo for `sink`; a
/// folder without such files is a DataError naming `name` (src/io/ros_poses.cpp).
void read_recording_folder(const std::string& path, const std::string& name,
                           const ReadOptions& options, const DemoSink& sink);

/// How many of a .npy file's first bytes `head` it takes to hold its whole header, or enough of a
/// header longer than the reader takes (64 KiB) to refuse it: 10 or 12 until the header's length
/// is in `head` (src/io/npy.cpp).
std::size_t npy_header_bytes(std::string_view head);
/// The size of the .npy file whose first bytes `head` hold its whole header: the header and the
/// data its shape and dtype need. Throws DataError naming `name` for a header the reader refuses.
std::uint64_t npy_file_bytes(std::string_view head, const std::string& name);

/// The longest line the CSV reader takes from a stream: far beyond a row of every column (under
/// 1 KiB) and the header of a million columns (cli.hostile, 8 MiB) (src/io/csv.cpp).
inline constexpr std::size_t kMaxCsvLineBytes = std::size_t{16} << 20;
/// The CSV reader's error for line `line` of `name`, longer than kMaxCsvLineBytes.
DataError line_too_long(const std::string& name, std::size_t line);
/// Throws line_too_long for `in` when its first kMaxCsvLineBytes + 1 bytes hold no line end: the
/// CSV reader would refuse it there, and a stream with no line end (/dev/zero) may never end.
void refuse_csv_without_line_end(InputStream& in, const std::string& name);

/// read_csv of an input read as it streams, each demo handed to `sink` as soon as it is read and
/// checked, with count 0 (src/io/csv.cpp).
void read_csv_each(InputStream& in, const std::string& name, const ReadOptions& options,
                   const DemoSink& sink);

/// A table of numbers without text, whose columns have names (a .npy array's): `value(m, j, f)`
/// is field f of sample j of demo m, `demo_name(m)` demo m's name ("" for a table of one unnamed
/// demo), `place(m, j)` where sample j of demo m is for messages (j < 0: the demo).
struct NumericTable {
  std::vector<std::string> names;
  std::size_t demos = 0;
  std::size_t samples = 0;
  std::function<double(std::size_t, std::size_t, std::size_t)> value;
  /// The same field as an integer, exactly, where it is one (an int64 stamp beyond 2^53), else
  /// nothing; may be empty (no field is).
  std::function<std::optional<std::int64_t>(std::size_t, std::size_t, std::size_t)> integer;
  std::function<std::string(std::size_t)> demo_name;
  std::function<std::string(std::size_t, std::ptrdiff_t)> place;
};
/// The demos of `table`, its columns read as a CSV header of its names is (ReadOptions::columns,
/// the quaternion order, the time columns and units, --rate): not yet validated
/// (src/io/csv.cpp). Errors name `name` (the header) or table.place.
Database read_numeric_table(const NumericTable& table, const std::string& name,
                            const ReadOptions& options);

/// Refuses, from its first bytes, a stream about to be copied whole (ReplayableInputs) that its
/// layout (`layout`, else told from them) would refuse there: JSON, a ZIP archive or a first line
/// longer than kMaxCsvLineBytes for CSV, so that /dev/zero is not copied until the copy's bound
/// (src/io/trajectory_io.cpp).
void refuse_stream_before_copy(InputStream& in, const std::string& name, TrajectoryFormat layout);

/// for_each_trajectory of the file `path`, named `name` in messages: a copy of an input read
/// from there (ReplayableInputs' spooled stdin) reads as the input itself would, named as it is
/// (src/io/trajectory_io.cpp).
void for_each_trajectory_named(const std::string& path, const std::string& name,
                               const ReadOptions& options, const DemoSink& sink);

}  // namespace cdmp::io
