// Format detection and the format-independent entry points of cdmp/io/trajectory_io.hpp.
#include "cdmp/io/trajectory_io.hpp"

#include <filesystem>
#include <fstream>
#include <string_view>
#include <system_error>
#include <utility>

#include "cdmp/cli.hpp"
#include "cdmp/error.hpp"

namespace cdmp::io {

namespace {
// The HDF5 superblock signature. A file may have a user block before it, so the signature may
// also stand at 512, 1024, 2048, ... (HDF5 spec, "Format Signature").
constexpr std::string_view kHdf5Signature("\x89HDF\r\n\x1a\n", 8);
constexpr std::size_t kHdf5FirstUserBlock = 512;
}  // namespace

TrajectoryFormat detect_format(const std::string& bytes) {
  const std::string_view view(bytes);
  for (std::size_t offset = 0; offset + kHdf5Signature.size() <= view.size();
       offset = offset == 0 ? kHdf5FirstUserBlock : 2 * offset) {
    if (view.substr(offset, kHdf5Signature.size()) == kHdf5Signature) {
      return TrajectoryFormat::hdf5;
    }
  }
  return TrajectoryFormat::csv;
}

Database read_trajectories_from_bytes(const std::string& bytes, const std::string& name,
                                      const ReadOptions& options) {
  if (detect_format(bytes) == TrajectoryFormat::hdf5) {
    const Hdf5Deadline deadline(name, Hdf5Deadline::seconds_for(bytes.size()));
    return read_hdf5(bytes, name, options);
  }
  // A CSV file starts with a comment or a header of column names; '{' or '[' is JSON, most
  // likely a DMP parameter file given where trajectories are expected.
  const std::size_t first = bytes.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && (bytes[first] == '{' || bytes[first] == '[')) {
    throw DataError(name,
                    "this is JSON (a DMP parameter file?), not a trajectory file (CSV or HDF5)");
  }
  return read_csv(bytes, name, options);
}

namespace {
// Whether `path` is a regular file that starts with the HDF5 signature (offset 0, where cdmp and
// most writers put it; a user block before it takes the in-memory path).
bool is_hdf5_file(const std::string& path) {
  if (path == "-") return false;
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) return false;
  std::ifstream in(path, std::ios::binary);
  std::string head(kHdf5Signature.size(), '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  return in && std::string_view(head) == kHdf5Signature;
}
}  // namespace

Database read_trajectories(const std::string& path, const ReadOptions& options) {
  Database db;
  for_each_trajectory(path, options, [&db](std::size_t, std::size_t count, Trajectory&& demo) {
    db.reserve(count);
    db.push_back(std::move(demo));
  });
  return db;
}

void for_each_trajectory(const std::string& path, const ReadOptions& options,
                         const DemoSink& sink) {
  const std::string name = cli::display_name(path);
  if (is_hdf5_file(path)) {
    std::error_code error;
    const std::uintmax_t size = std::filesystem::file_size(path, error);
    const Hdf5Deadline deadline(name, Hdf5Deadline::seconds_for(error ? 0 : size));
    read_hdf5_file_each(path, name, options, sink);
    return;
  }
  Database db = read_trajectories_from_bytes(cli::read_all(path), name, options);
  for (std::size_t i = 0; i < db.size(); ++i) sink(i, db.size(), std::move(db[i]));
}

void write_trajectories(const std::string& path, const Database& db, const WriteOptions& options) {
  if (cli::resolve_format(options.format, path) != TrajectoryFormat::hdf5) {
    cli::write_file_atomically(path, format_csv(db, options));  // formatted before any file
    return;
  }
  cli::AtomicOutput out(path);
  write_trajectories(out, db, options);
  out.commit();
}

void write_trajectories(cli::AtomicOutput& out, const Database& db, const WriteOptions& options) {
  const bool hdf5 = cli::resolve_format(options.format, out.path()) == TrajectoryFormat::hdf5;
  if (hdf5 && out.replaces()) {
    write_hdf5_file(out.temp_path(), db, options, out.path());  // no image of the file in memory
    return;
  }
  const std::string bytes = hdf5 ? format_hdf5(db, options) : format_csv(db, options);
  out.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace cdmp::io
