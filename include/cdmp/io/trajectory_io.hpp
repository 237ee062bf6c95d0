// Reading and writing trajectory files: CSV and HDF5, as man/cdmp-formats.5 describes them. Every
// reader validates what it read (cdmp/trajectory.hpp) and throws DataError naming the file and the
// line (CSV) or the object path (HDF5).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "cdmp/trajectory.hpp"

namespace cdmp::io {
class AtomicOutput;
}  // namespace cdmp::io

namespace cdmp::io {

/// The layouts of trajectory files (man/cdmp-formats.5): cdmp's CSV and HDF5, which it reads and
/// writes, and the foreign layouts it reads: robomimic HDF5 datasets, NumPy .npy arrays and ROS 2
/// recordings in MCAP and SQLite (.db3) files.
enum class TrajectoryFormat { automatic, csv, hdf5, robomimic, npy, mcap, db3 };

/// Order of generic quaternion columns q0,q1,q2,q3 in CSV input. Columns named qw,qx,qy,qz need
/// no order. `unstated` (the default) makes generic columns an error: the order is never guessed.
enum class QuatOrder { unstated, wxyz, xyzw };

/// How the columns of a CSV file's header map to cdmp's (man/cdmp-formats.5, "COLUMN MAPPING").
/// A mapped column is read as the cdmp column it names; beside cdmp's own column names the
/// targets `t.ns` (integer nanoseconds), `t.sec` and `t.nanosec` (integer seconds and
/// nanoseconds, combined into seconds) give the time. A column that is neither cdmp's, mapped
/// nor ignored is an error.
struct ColumnMap {
  std::vector<std::pair<std::string, std::string>> names;  ///< file column -> cdmp column
  /// The presets named (kColumnPresets): their mappings apply to the columns a file has.
  std::vector<std::string> presets;
  std::vector<std::string> ignored;  ///< columns skipped
  bool ignore_all = false;           ///< every column that is not cdmp's or mapped is skipped
  bool empty() const { return names.empty() && presets.empty() && ignored.empty() && !ignore_all; }
};

/// The names of the column presets: "ros-pose" (geometry_msgs/PoseStamped as `rostopic echo -p`,
/// `ros2 topic echo --csv` and bagpy write it) and "ros-transform" (geometry_msgs/TransformStamped
/// the same ways).
std::vector<std::string> column_presets();

/// The --columns text "NAME=CDMP,...", items without '=' naming presets ("ros-pose"), added to
/// `map`. Throws UsageError naming the item: no name, a target that is not a cdmp column, a
/// column mapped twice, an unknown preset. A mapped name a file does not have is no error (the
/// options apply to every input of a tool).
void add_column_mapping(ColumnMap& map, const std::string& text);
/// The --ignore-columns text "NAME,..." or "all", added to `map`.
void add_ignored_columns(ColumnMap& map, const std::string& text);

/// What a reader skipped, for the tools' notes (ReadOptions::notes).
struct ReadNotes {
  /// The rows of a CSV whose unnamed first column, or of a structured .npy array whose field
  /// `pandas_index_column`, was pandas' index (0, 1, 2, ...), skipped.
  std::size_t pandas_index_rows = 0;
  std::string pandas_index_column;  ///< "" for a CSV's unnamed first column
  /// The topic of a ROS 2 recording whose header stamps were all zero: its messages' recording
  /// times were used ("" for none).
  std::string recording_time_topic;
};

struct ReadOptions {
  QuatOrder quat_order = QuatOrder::unstated;
  ColumnMap columns;  ///< --columns, --ignore-columns
  /// The layout of the input; automatic: detected from the content (--input-layout).
  TrajectoryFormat layout = TrajectoryFormat::automatic;
  /// Units of the file's time stamps in a second (1 for s, 1e3 ms, 1e6 us, 1e9 ns): the stamps
  /// are divided by it as they are read.
  double time_units_per_second = 1.0;
  /// Samples per second of a file without time stamps (a CSV without column t, a .npy array, a
  /// robomimic dataset): sample j is at j / rate s. 0: the file must have time stamps (a .npy
  /// array then is a UsageError; robomimic's 20 Hz is taken). A rate for a file with time stamps
  /// (a t column, a cdmp HDF5 demo) is a UsageError.
  double rate = 0.0;
  ValidationOptions validation;
  /// The topic of a ROS 2 recording whose poses are read (--topic); "": the one topic of a pose
  /// type it has.
  std::string topic;
  /// When set, the reader says there what it skipped.
  ReadNotes* notes = nullptr;
};

struct WriteOptions {
  TrajectoryFormat format = TrajectoryFormat::csv;  ///< automatic is resolved by the caller
  /// Provenance lines: CSV `# ` comment lines, HDF5 root attribute `command`. Empty = none.
  std::vector<std::string> provenance;
  bool derivatives = true;  ///< write vs/as/omegas/domegas where the trajectory has them
  /// Order of the quaternion components written: w,x,y,z (unstated, wxyz) or x,y,z,w (xyzw). A
  /// CSV names its columns accordingly (qx,qy,qz,qw), an HDF5 file says it in its root attribute
  /// quaternion_order; the readers of both take either.
  QuatOrder quat_order = QuatOrder::unstated;
};

/// The components of `q` in the order `order` names (unstated: w,x,y,z, cdmp's own).
std::array<double, 4> quat_components(const Quat& q, QuatOrder order);

/// The format of a file's content: HDF5 when it starts with the HDF5 signature (at offset 0,
/// 512, 1024, ...), else CSV. Never decided by the file name.
TrajectoryFormat detect_format(const std::string& bytes);

/// The format `format` resolves to for output path `path`.
TrajectoryFormat resolve_format(TrajectoryFormat format, const std::string& path);

/// Read all demonstrations from `path` ("-" = stdin), format detected from the content.
/// `path` is used in messages.
Database read_trajectories(const std::string& path, const ReadOptions& options = {});

/// read_all of `path` ("-" = stdin) for a reader that needs all of an input at once and may not
/// read it twice (cdmp-plot), refused as it is read where the readers of a stream refuse it
/// before its end (an input may have none: /dev/zero): a text (not JSON, HDF5 or .npy by its
/// first bytes) at its first line longer than 16 MiB, as the CSV reader (DataError "NAME:LINE");
/// any input beyond the bound of a stream's copy (16 GiB, CDMP_SPOOL_MAX_MIB; IoError).
std::string read_whole_input(const std::string& path);

/// Read from bytes already in memory; `name` is the file name for messages.
Database read_trajectories_from_bytes(const std::string& bytes, const std::string& name,
                                      const ReadOptions& options = {});
Database read_csv(const std::string& text, const std::string& name, const ReadOptions& options);
Database read_hdf5(const std::string& bytes, const std::string& name, const ReadOptions& options);
/// A NumPy .npy array (T x 7) or (M x T x 7): position x, y, z, then the quaternion in
/// options.quat_order (required), samples at options.rate (required); M demos are named demo_0,
/// demo_1, ...
Database read_npy(const std::string& bytes, const std::string& name, const ReadOptions& options);
/// A robomimic HDF5 dataset: per group data/demo_N, obs/robot0_eef_pos (T x 3) and
/// obs/robot0_eef_quat (T x 4, x y z w), samples at options.rate (default robomimic's 20 Hz),
/// demos named by their groups in numerical order (demo_2 before demo_10).
Database read_robomimic(const std::string& bytes, const std::string& name,
                        const ReadOptions& options);
/// A ROS 2 recording in an MCAP file (ros2 bag record's default storage): the poses of
/// options.topic, or of its one topic of geometry_msgs/msg/PoseStamped, PoseWithCovarianceStamped,
/// TransformStamped, Pose or nav_msgs/msg/Odometry, at their header stamps (man/cdmp-formats.5).
Database read_mcap(const std::string& bytes, const std::string& name, const ReadOptions& options);
/// read_mcap for a ROS 2 recording in an SQLite file (.db3, ros2 bag record's storage before Iron).
Database read_rosbag_sqlite(const std::string& bytes, const std::string& name,
                            const ReadOptions& options);
/// The default rate of robomimic datasets, which store no time stamps.
inline constexpr double kRobomimicRate = 20.0;
/// A watch over libhdf5 while it reads a file: libhdf5 1.10 loops forever in its global heap on
/// some corrupted files and overruns its buffers on others (found by fuzz-hdf5;
/// fuzz/known-libhdf5/), and a library call cannot be interrupted or repaired from inside. The
/// library installs no watch and never handles a signal itself; a program that wants a deadline
/// or a fault guard installs one (the tools do: tools/common/hdf5_deadline.hpp).
/// read_trajectories, read_trajectories_from_bytes and for_each_trajectory call begin() before
/// and end() after every HDF5 read, and pause() / resume() around the time a reader spends in the
/// caller's sink, which is not libhdf5's. All calls come from the reading thread, in order.
class Hdf5ReadWatch {
 public:
  virtual ~Hdf5ReadWatch() = default;
  /// libhdf5 is about to read the file `name` (its name in messages) of `bytes` bytes (0 when
  /// unknown).
  virtual void begin(const std::string& name, std::uintmax_t bytes) = 0;
  /// The read of the last begin() has ended, normally or by an exception.
  virtual void end() noexcept = 0;
  /// The reader runs the caller's work until resume().
  virtual void pause() noexcept = 0;
  virtual void resume() noexcept = 0;
};

/// Installs `watch` (not owned; it must outlive every read) for the HDF5 reads of this process;
/// nullptr removes it. Returns the watch that was installed before.
Hdf5ReadWatch* set_hdf5_read_watch(Hdf5ReadWatch* watch);

/// The version of the HDF5 library cdmp is built with, "1.10.8" (for --version).
std::string hdf5_version();

/// begin() and end() of the installed Hdf5ReadWatch, if any, around a scope.
class Hdf5WatchedRead {
 public:
  Hdf5WatchedRead(const std::string& name, std::uintmax_t bytes);
  ~Hdf5WatchedRead();
  Hdf5WatchedRead(const Hdf5WatchedRead&) = delete;
  Hdf5WatchedRead& operator=(const Hdf5WatchedRead&) = delete;

 private:
  Hdf5ReadWatch* watch_;
};
/// pause() and resume() of the installed Hdf5ReadWatch, if any, around a scope.
class Hdf5WatchPause {
 public:
  Hdf5WatchPause();
  ~Hdf5WatchPause();
  Hdf5WatchPause(const Hdf5WatchPause&) = delete;
  Hdf5WatchPause& operator=(const Hdf5WatchPause&) = delete;

 private:
  Hdf5ReadWatch* watch_;
};

/// Called with each demo of a file as soon as it is read and checked: its index in the file, the
/// number of demos in the file when it is known before the first demo (an HDF5 file's groups;
/// 0 for a CSV file, read as it streams, and for several files), and the demo, which the sink may
/// keep.
using DemoSink = std::function<void(std::size_t index, std::size_t count, Trajectory&& demo)>;

/// One trajectory file layout: how it is recognized, read and written. The readers and writers
/// below dispatch through trajectory_layouts(), so a new layout is one source file with these
/// functions and one line in that table (src/io/trajectory_io.cpp).
struct TrajectoryLayout {
  TrajectoryFormat format;
  const char* name;                   ///< "csv", "hdf5", "robomimic", "npy"
  std::vector<std::string> suffixes;  ///< output names that choose it under --format auto
  /// Whether a file's content (or, for read_file_each, its first bytes) is in this layout.
  bool (*detect)(std::string_view bytes);
  /// The demos of a whole file's content; `name` names it in messages.
  Database (*read)(const std::string& bytes, const std::string& name, const ReadOptions& options);
  /// Reading a regular file by its path with the layout's own file access, each demo handed to
  /// the sink as read; null when the layout reads the whole content.
  void (*read_file_each)(const std::string& path, const std::string& name,
                         const ReadOptions& options, const DemoSink& sink);
  /// Whether the regular file `path`, whose first bytes are `head`, is in this layout, for a
  /// layout that the first bytes cannot tell (it looks inside); null: detect(head) decides.
  bool (*detect_file)(const std::string& path, std::string_view head);
  /// The bytes of a file in this layout; null for a layout that is only read.
  std::string (*to_bytes)(const Database& db, const WriteOptions& options);
  /// Writing straight into the (temporary) file `path` whose target is `name`; null when the
  /// layout's bytes are formatted first.
  void (*write_file)(const std::string& path, const Database& db, const WriteOptions& options,
                     const std::string& name);
  /// Writing to_bytes's bytes to a stream piece by piece, everything checked first; null when
  /// they are formatted whole first.
  void (*write_stream)(std::ostream& stream, const Database& db, const WriteOptions& options);
};

/// Every layout, most specific first; the last one (CSV) takes any content.
const std::vector<TrajectoryLayout>& trajectory_layouts();
/// The layout of `format` (not automatic). Throws UsageError for automatic.
const TrajectoryLayout& layout_of(TrajectoryFormat format);

/// read_trajectories, but each demo goes to `sink` as soon as it is read and checked, so that
/// work on it can overlap the reading of the next and the file is never held whole in memory
/// (cdmp-fit): the memory is of the order of the largest demo. The checks, their errors and their
/// order are read_trajectories'; an error ends the reading (the demos before it have been handed
/// over). A CSV file or stream is read in chunks and parsed line by line; an HDF5 file given by
/// its path is read one demo group at a time, and the sink's time is paused out of the
/// Hdf5ReadWatch; HDF5 on stdin or from a pipe is first copied to a temporary file without a name
/// ($TMPDIR, else /tmp; gone when the reading ends, however the process ends) and then read by
/// HDF5's file driver in the same way. The layout of stdin is told from its first MiB. A .npy
/// array is read whole.
void for_each_trajectory(const std::string& path, const ReadOptions& options, const DemoSink& sink);

/// Read an HDF5 file by its path, through HDF5's own file driver: only the datasets come into
/// memory, not the whole file next to them as read_hdf5 needs (the peak of a large database).
Database read_hdf5_file(const std::string& path, const std::string& name,
                        const ReadOptions& options);
/// read_mcap of the file `path`, read one record at a time (a recording's images are skipped, not
/// held), its one demo handed to `sink`.
void read_mcap_file_each(const std::string& path, const std::string& name,
                         const ReadOptions& options, const DemoSink& sink);
/// read_rosbag_sqlite of the file `path`, opened read-only by SQLite.
void read_rosbag_sqlite_file_each(const std::string& path, const std::string& name,
                                  const ReadOptions& options, const DemoSink& sink);
/// read_hdf5_file, each demo handed to `sink` as it is read (for_each_trajectory).
void read_hdf5_file_each(const std::string& path, const std::string& name,
                         const ReadOptions& options, const DemoSink& sink);
/// read_robomimic of the file `path` through HDF5's file driver, each demo handed to `sink`.
void read_robomimic_file_each(const std::string& path, const std::string& name,
                              const ReadOptions& options, const DemoSink& sink);

/// One input file of a tool that reads several (man/cdmp-formats.5, "MANY FILES AND
/// MANIFESTS"), with what the command line or a manifest says of its demo.
struct InputFile {
  std::string path;       ///< "-" = stdin
  std::string name;       ///< the name of its one demo (--name, a manifest's name); "" none
  Eigen::VectorXd query;  ///< the query of its one demo (a manifest's s0, s1, ...); empty none
  std::string place;      ///< the manifest row that lists it ("m.csv:3"); "" the command line
};

/// The files a manifest lists (man/cdmp-formats.5, "MANY FILES AND MANIFESTS"): a CSV with a
/// column `file` (paths relative to the manifest's folder), optionally `name`, and optionally
/// query columns s0, s1, ... Throws DataError naming the manifest and the line.
std::vector<InputFile> read_manifest(const std::string& path);

/// The demos of several files as one database, in the order of the files: a file (a single one
/// too) of one unnamed demo takes its file name's stem as name (stdin alone none), an input's
/// name and query are given to its file's one demo, names must be unique and queries of one
/// dimension (DataError naming both files). One file with nothing said of it is
/// for_each_trajectory(path), read as it streams; else each file is read whole and its demos go to
/// the sink before the next is read.
void for_each_trajectory(const std::vector<InputFile>& inputs, const ReadOptions& options,
                         const DemoSink& sink);
Database read_trajectories(const std::vector<InputFile>& inputs, const ReadOptions& options);
class SpooledInput;

/// Inputs read more than once, for work in passes (lwr-generalize's preparation with a basis
/// search: each demo's N first, then the fits with the largest): each input that is not a regular
/// file or folder (stdin, a pipe, a device) is copied once, when the object is made, to a
/// temporary file in $TMPDIR (else /tmp; removed with the object, or by the signal handlers of
/// cdmp's tools), which every read then takes as the input, named as given in messages and in the
/// names of its demos. Regular files are read from their paths each time. An input that its
/// layout (`layout`, else told from its first bytes) refuses from them (JSON, a CSV's first line
/// over 16 MiB: /dev/zero) is refused before it is copied (DataError); a copy longer than the
/// bound of SpooledInput (16 GiB, man/cdmp-formats.5) is an IoError naming the input.
class ReplayableInputs {
 public:
  explicit ReplayableInputs(std::vector<InputFile> inputs,
                            TrajectoryFormat layout = TrajectoryFormat::automatic);
  ~ReplayableInputs();
  ReplayableInputs(const ReplayableInputs&) = delete;
  ReplayableInputs& operator=(const ReplayableInputs&) = delete;
  /// for_each_trajectory(inputs, options, sink) of the inputs (their copies where made).
  void for_each_trajectory(const ReadOptions& options, const DemoSink& sink) const;

 private:
  std::vector<InputFile> inputs_;
  std::vector<std::string> sources_;  // where input i is read: its copy's path, or "" its own
  std::vector<std::unique_ptr<SpooledInput>> spools_;
};

/// The inputs' names for messages: "a.csv, b.csv".
std::string inputs_name(const std::vector<InputFile>& inputs);

/// Write a database to `path` ("-" = stdout) atomically, in options.format.
void write_trajectories(const std::string& path, const Database& db, const WriteOptions& options);
/// write_trajectories into an open output, which the caller commits (make-synthetic commits it
/// with its query table). HDF5 for a file that is replaced at the end
/// (AtomicOutput::replaces) is written by write_hdf5_file into the temporary file; for
/// stdout and devices its image is made in memory first.
void write_trajectories(AtomicOutput& out, const Database& db, const WriteOptions& options);

/// The bytes of the file write_trajectories would write.
std::string format_csv(const Database& db, const WriteOptions& options);
/// format_csv's bytes written to `stream` in pieces, each demo checked before the first byte.
void write_csv(std::ostream& stream, const Database& db, const WriteOptions& options);
/// `text` as one field of a CSV line, as format_csv writes a demo name: in double quotes (inner
/// quotes doubled) when it holds a comma, a quote or a line break, starts with '#' or has blanks
/// around it, so that the CSV reader reads it back as itself; else as it is.
std::string csv_field(const std::string& text);
std::string format_hdf5(const Database& db, const WriteOptions& options);
/// format_hdf5 written straight into the file `path` (created, or truncated) by libhdf5's file
/// driver, with no image of the file in memory; not atomic by itself (write_trajectories gives it
/// the temporary file of AtomicOutput). Throws like format_hdf5; messages name the file
/// `name` (the target of that temporary file), or `path` when it is empty.
void write_hdf5_file(const std::string& path, const Database& db, const WriteOptions& options,
                     const std::string& name = "");

/// A query table (man/cdmp-formats.5, QUERY TABLES): CSV whose header names a key column, `demo`
/// or `name`, and one column per query dimension (any names, kept in order); each row gives the
/// query of the demo or the query named by its key. The same format gives a CSV database its
/// queries (lwr-generalize --query-table, make-synthetic --query-table) and lists queries to
/// answer (lwr-generalize --queries, where the key column may be left out).
struct QueryRow {
  std::string name;       ///< the key, as written (empty when the table has no key column)
  Eigen::VectorXd query;  ///< one value per query column
  std::size_t line = 0;   ///< of the file, 1-based, for messages about this row
};
struct QueryTable {
  std::string key;                             ///< "demo", "name", or "" (no key column)
  std::vector<std::string> columns;            ///< names of the query dimensions
  std::vector<QueryRow> rows;                  ///< in the order of the file
  std::map<std::string, std::size_t> by_name;  ///< key -> index into rows
  /// The row keyed `name`, or nullptr.
  const QueryRow* find(const std::string& name) const;
};
/// Whether a query table must have a key column.
enum class QueryKey { required, optional };
/// Reads the query table `path` ("-" = stdin). Throws DataError naming the file and the line: no
/// header, no query column, two key columns, a column twice, an empty key, a key twice, a field
/// that is not a finite number, a row of the wrong length, no rows.
QueryTable read_query_table(const std::string& path, QueryKey key = QueryKey::required);
/// The text of a query table keyed `demo` for the demos of `db` (make-synthetic --query-table):
/// provenance as '#' comment lines, names as csv_field writes them, numbers as format_csv does.
std::string format_query_table(const Database& db, const std::vector<std::string>& columns,
                               const std::vector<std::string>& provenance);

}  // namespace cdmp::io
