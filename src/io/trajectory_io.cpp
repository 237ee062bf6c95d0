// Format detection and the format-independent entry points of cdmp/io/trajectory_io.hpp.
#include "cdmp/io/trajectory_io.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <string_view>
#include <system_error>
#include <utility>

#include "cdmp/error.hpp"
#include "cdmp/io/file.hpp"
#include "input_stream.hpp"
#include "layouts.hpp"

namespace cdmp::io {

namespace {
// The HDF5 superblock signature. A file may have a user block before it, so the signature may
// also stand at 512, 1024, 2048, ... (HDF5 spec, "Format Signature").
constexpr std::string_view kHdf5Signature("\x89HDF\r\n\x1a\n", 8);
constexpr std::size_t kHdf5FirstUserBlock = 512;

bool has_hdf5_signature(std::string_view bytes) {
  for (std::size_t offset = 0; offset + kHdf5Signature.size() <= bytes.size();
       offset = offset == 0 ? kHdf5FirstUserBlock : 2 * offset) {
    if (bytes.substr(offset, kHdf5Signature.size()) == kHdf5Signature) return true;
  }
  return false;
}

// An HDF5 reader (of bytes in memory, or of a file by its path) under the installed
// Hdf5ReadWatch.
template <Database (*Read)(const std::string&, const std::string&, const ReadOptions&)>
Database watched(const std::string& bytes, const std::string& name, const ReadOptions& options) {
  const Hdf5WatchedRead watch(name, bytes.size());
  return Read(bytes, name, options);
}

template <void (*ReadEach)(const std::string&, const std::string&, const ReadOptions&,
                           const DemoSink&)>
void watched_file(const std::string& path, const std::string& name, const ReadOptions& options,
                  const DemoSink& sink) {
  std::error_code error;
  const std::uintmax_t size = std::filesystem::file_size(path, error);
  const Hdf5WatchedRead watch(name, error ? 0 : size);
  ReadEach(path, name, options, sink);
}

void write_hdf5_file_named(const std::string& path, const Database& db, const WriteOptions& options,
                           const std::string& name) {
  write_hdf5_file(path, db, options, name);
}

bool any_content(std::string_view) { return true; }

// robomimic datasets are HDF5: the HDF5 reader tells them from cdmp's own with the file open
// (hdf5.cpp); detection by the first bytes alone never picks this layout, --input-layout does.
bool never(std::string_view) { return false; }

// Whether `head`, an input's first bytes, is JSON: '{' or '[' after a BOM and blanks.
bool starts_json(std::string_view head) {
  const std::string_view body = without_utf8_bom(head);
  const std::size_t first = body.find_first_not_of(" \t\r\n");
  return first != std::string_view::npos && (body[first] == '{' || body[first] == '[');
}

// A CSV file starts with a comment or a header of column names; '{' or '[' is JSON, most likely a
// DMP parameter file given where trajectories are expected, and a ZIP archive's signature most
// likely NumPy's .npz (its error quoted the binary header as an unknown column). `head`: the
// file's first bytes.
void refuse_not_csv(std::string_view head, const std::string& name) {
  if (head.substr(0, 4) == std::string_view("PK\x03\x04", 4)) {
    throw DataError(name,
                    "this is a ZIP archive (a NumPy .npz?), not a trajectory file: save "
                    "each array with numpy.save as a .npy file and read that");
  }
  if (starts_json(head)) {
    throw DataError(name,
                    "this is JSON (a DMP parameter file?), not a trajectory file (CSV or HDF5)");
  }
}

Database read_csv_not_json(const std::string& bytes, const std::string& name,
                           const ReadOptions& options) {
  refuse_not_csv(bytes, name);
  return read_csv(bytes, name, options);
}

// The layouts, most specific first: the last one takes any content.
const std::vector<TrajectoryLayout> kLayouts = {
    {TrajectoryFormat::mcap,
     "mcap",
     {},
     has_mcap_signature,
     read_mcap,
     read_mcap_file_each,
     nullptr,
     nullptr,
     nullptr,
     nullptr},
    {TrajectoryFormat::db3,
     "db3",
     {},
     has_sqlite_signature,
     read_rosbag_sqlite,
     read_rosbag_sqlite_file_each,
     nullptr,
     nullptr,
     nullptr,
     nullptr},
    {TrajectoryFormat::npy,
     "npy",
     {},
     has_npy_signature,
     read_npy,
     nullptr,
     nullptr,
     nullptr,
     nullptr,
     nullptr},
    {TrajectoryFormat::robomimic,
     "robomimic",
     {},
     never,
     watched<read_robomimic>,
     watched_file<read_robomimic_file_each>,
     nullptr,
     nullptr,
     nullptr,
     nullptr},
    {TrajectoryFormat::hdf5,
     "hdf5",
     {".h5", ".hdf5"},
     has_hdf5_signature,
     watched<read_hdf5>,
     watched_file<read_hdf5_file_each>,
     nullptr,
     format_hdf5,
     write_hdf5_file_named,
     nullptr},
    {TrajectoryFormat::csv,
     "csv",
     {},
     any_content,
     read_csv_not_json,
     nullptr,
     nullptr,
     format_csv,
     nullptr,
     write_csv},
};

// The head of a regular file given by path, enough to tell a layout that reads by path (an HDF5
// signature at offset 0, where cdmp and most writers put it; a user block before it takes the
// in-memory path). Empty for stdin, devices and unreadable files.
std::string file_head(const std::string& path) {
  if (path == "-") return {};
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) return {};
  std::ifstream in(path, std::ios::binary);
  std::string head(kHdf5Signature.size(), '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  return in ? head : std::string();
}

bool ends_with_ignoring_case(const std::string& text, const std::string& suffix) {
  if (text.size() < suffix.size()) return false;
  for (std::size_t k = 0; k < suffix.size(); ++k) {
    const char c = text[text.size() - suffix.size() + k];
    if (std::tolower(static_cast<unsigned char>(c)) != suffix[k]) return false;
  }
  return true;
}
}  // namespace

const std::vector<TrajectoryLayout>& trajectory_layouts() { return kLayouts; }

const TrajectoryLayout& layout_of(TrajectoryFormat format) {
  for (const TrajectoryLayout& layout : kLayouts) {
    if (layout.format == format) return layout;
  }
  throw UsageError("no trajectory layout for this format (automatic must be resolved first)");
}

namespace {
const TrajectoryLayout& writable_layout(TrajectoryFormat format) {
  const TrajectoryLayout& layout = layout_of(format);
  if (layout.to_bytes == nullptr) {
    throw UsageError(fmt::format("cdmp reads {} files but does not write them", layout.name));
  }
  return layout;
}
}  // namespace

namespace {
TrajectoryFormat detect_layout(std::string_view bytes) {
  for (const TrajectoryLayout& layout : kLayouts) {
    if (layout.detect(bytes)) return layout.format;
  }
  return kLayouts.back().format;
}
}  // namespace

TrajectoryFormat detect_format(const std::string& bytes) { return detect_layout(bytes); }

Database read_trajectories_from_bytes(const std::string& bytes, const std::string& name,
                                      const ReadOptions& options) {
  return layout_of(detect_format(bytes)).read(bytes, name, options);
}

Database read_trajectories(const std::string& path, const ReadOptions& options) {
  Database db;
  for_each_trajectory(path, options, [&db](std::size_t, std::size_t count, Trajectory&& demo) {
    db.reserve(count);
    db.push_back(std::move(demo));
  });
  return db;
}

namespace {
// The layout that reads the regular file `path` by its path (its first bytes `head`), or null.
const TrajectoryLayout* file_layout(const std::string& path, const std::string& head,
                                    TrajectoryFormat forced) {
  if (head.empty()) return nullptr;
  for (const TrajectoryLayout& layout : kLayouts) {
    if (layout.read_file_each == nullptr) continue;
    if (forced != TrajectoryFormat::automatic) {
      if (layout.format == forced) return &layout;
      continue;
    }
    if (layout.detect_file != nullptr ? layout.detect_file(path, head) : layout.detect(head)) {
      return &layout;
    }
  }
  return nullptr;
}
}  // namespace

namespace {
// The bytes that tell the layout of an input read as it streams: the .npy signature, a CSV's
// first character, an HDF5 signature at 0 or after a user block of up to 2 KiB in the first
// bytes peeked; an HDF5 signature after a longer user block, up to 512 KiB, at its offset
// (peek_at: a regular file is not read up to there, a CSV file's bytes are then read once, as
// its parser goes).
constexpr std::size_t kHeadBytes = std::size_t{1} << 12;
constexpr std::size_t kLastUserBlock = std::size_t{1} << 19;

// The layout of the input `in` (peek_at may move its peeked bytes: views of them are old after it).
TrajectoryFormat detect_stream_layout(InputStream& in) {
  const std::string_view head = in.peek(kHeadBytes);
  const TrajectoryFormat format = detect_layout(head);
  if (format != kLayouts.back().format) return format;
  const std::size_t seen = head.size();
  for (std::size_t offset = kHdf5FirstUserBlock; offset <= kLastUserBlock; offset *= 2) {
    if (offset + kHdf5Signature.size() <= seen) continue;  // detect_layout saw it
    if (in.peek_at(offset, kHdf5Signature.size()) == kHdf5Signature) return TrajectoryFormat::hdf5;
  }
  return format;
}

// An input that has no layout reading it by its path (stdin, a pipe, a device, a file whose
// layout the first bytes do not tell at offset 0): CSV read as it streams; HDF5 and robomimic
// copied to a temporary file without a name and read by the file driver; .npy whole.
void read_stream(const std::string& path, const std::string& name, const ReadOptions& options,
                 const DemoSink& sink) {
  InputStream in(path);
  const TrajectoryFormat format =
      options.layout == TrajectoryFormat::automatic ? detect_stream_layout(in) : options.layout;
  const TrajectoryLayout& layout = layout_of(format);
  if (format == TrajectoryFormat::csv) {
    refuse_not_csv(in.peek(kHeadBytes), name);
    read_csv_each(in, name, options, sink);
  } else if (layout.read_file_each != nullptr) {
    SpooledInput spool(in);
    // The file is open by the first demo (or the error): its name goes then.
    layout.read_file_each(spool.path(), name, options,
                          [&](std::size_t i, std::size_t count, Trajectory&& demo) {
                            spool.drop_name();
                            sink(i, count, std::move(demo));
                          });
  } else {  // TrajectoryFormat::npy
    // A .npy array, whose header says how long it is: read that far (and a byte more, to tell a
    // longer stream), within the bound of a stream read whole.
    const std::uint64_t expected = npy_file_bytes(in.peek(npy_header_bytes(in.peek(12))), name);
    const std::uint64_t max_mib = stream_max_mib();
    if (expected > (max_mib << 20)) {
      throw IoError(
          fmt::format("{}: its .npy header declares {} bytes, more than the {} MiB a "
                      "stream is read to (CDMP_SPOOL_MAX_MIB)",
                      name, expected, max_mib));
    }
    std::string bytes;
    bytes.reserve(static_cast<std::size_t>(expected));
    for (std::string_view chunk = in.read(); !chunk.empty(); chunk = in.read()) {
      if (bytes.size() + chunk.size() > expected) {
        throw DataError(name, fmt::format("more bytes than the {} of the .npy array its header "
                                          "declares: not one .npy array",
                                          expected));
      }
      bytes += chunk;
    }
    Database db = layout.read(bytes, name, options);
    for (std::size_t i = 0; i < db.size(); ++i) sink(i, db.size(), std::move(db[i]));
  }
}
}  // namespace

void refuse_stream_before_copy(InputStream& in, const std::string& name, TrajectoryFormat layout) {
  const TrajectoryFormat format =
      layout == TrajectoryFormat::automatic ? detect_stream_layout(in) : layout;
  if (format != TrajectoryFormat::csv) return;
  refuse_not_csv(in.peek(kHeadBytes), name);
  refuse_csv_without_line_end(in, name);
}

namespace {
// Whether `head`, an input's first bytes, starts a text read by lines: not JSON (whose reader has
// no lines), HDF5 or .npy.
bool text_by_lines(std::string_view head) {
  return !starts_json(head) && detect_layout(head) == TrajectoryFormat::csv;
}

// Counts the lines of a text as it comes, chunk by chunk: refuses the first one longer than
// kMaxCsvLineBytes as the CSV reader does.
class LineLengths {
 public:
  explicit LineLengths(const std::string& name) : name_(name) {}
  void add(std::string_view chunk) {
    for (std::size_t end = chunk.find('\n'); end != std::string_view::npos;
         end = chunk.find('\n')) {
      check(end);
      ++line_;
      length_ = 0;
      chunk.remove_prefix(end + 1);
    }
    check(chunk.size());
    length_ += chunk.size();
  }

 private:
  void check(std::size_t more) const {
    if (length_ + more > kMaxCsvLineBytes) throw line_too_long(name_, line_);
  }
  const std::string& name_;
  std::size_t line_ = 1;
  std::size_t length_ = 0;
};
}  // namespace

std::string read_whole_input(const std::string& path) {
  InputStream in(path);
  const bool text = text_by_lines(in.peek(kHeadBytes));
  const std::uint64_t max_bytes = stream_max_mib() << 20;
  LineLengths lines(in.name());
  std::string data;
  data.reserve(in.size_hint());  // a regular file: no reallocation
  for (std::string_view chunk = in.read(); !chunk.empty(); chunk = in.read()) {
    if (text) lines.add(chunk);
    if (data.size() + chunk.size() > max_bytes)
      throw stream_too_long(in.name(), max_bytes >> 20, "read");
    data.append(chunk);
  }
  return data;
}

void for_each_trajectory(const std::string& path, const ReadOptions& options,
                         const DemoSink& sink) {
  for_each_trajectory_named(path, display_name(path), options, sink);
}

void for_each_trajectory_named(const std::string& path, const std::string& name,
                               const ReadOptions& options, const DemoSink& sink) {
  std::error_code error;
  if (path != "-" && std::filesystem::is_directory(path, error)) {
    read_recording_folder(path, name, options, sink);
    return;
  }
  const TrajectoryLayout* by_path = file_layout(path, file_head(path), options.layout);
  if (by_path != nullptr) {
    by_path->read_file_each(path, name, options, sink);
    return;
  }
  read_stream(path, name, options, sink);
}

void write_trajectories(const std::string& path, const Database& db, const WriteOptions& options) {
  const TrajectoryLayout& layout = writable_layout(resolve_format(options.format, path));
  if (layout.write_file == nullptr && layout.write_stream == nullptr) {
    write_file_atomically(path, layout.to_bytes(db, options));  // formatted before any file
    return;
  }
  AtomicOutput out(path);
  write_trajectories(out, db, options);
  out.commit();
}

void write_trajectories(AtomicOutput& out, const Database& db, const WriteOptions& options) {
  const TrajectoryLayout& layout = writable_layout(resolve_format(options.format, out.path()));
  // A layout written through a file of its own (write_file: libhdf5) is binary: never to a
  // terminal, where it would only garble the screen (issue 13, item 10).
  if (layout.write_file != nullptr && out.path() == "-" && ::isatty(STDOUT_FILENO) == 1) {
    throw UsageError(fmt::format(
        "<stdout> is a terminal: not writing {} (binary) to it; give an output file (-o FILE) or "
        "redirect stdout",
        layout.name));
  }
  if (layout.write_file != nullptr && out.replaces()) {
    // straight into the temporary file, with no image of the file in memory
    layout.write_file(out.temp_path(), db, options, out.path());
    return;
  }
  if (layout.write_stream != nullptr) {
    layout.write_stream(out.stream(), db, options);
    return;
  }
  const std::string bytes = layout.to_bytes(db, options);
  out.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::array<double, 4> quat_components(const Quat& q, QuatOrder order) {
  if (order == QuatOrder::xyzw) return {q.x(), q.y(), q.z(), q.w()};
  return {q.w(), q.x(), q.y(), q.z()};
}

TrajectoryFormat resolve_format(TrajectoryFormat format, const std::string& path) {
  if (format != TrajectoryFormat::automatic) return format;
  for (const TrajectoryLayout& layout : kLayouts) {
    for (const std::string& suffix : layout.suffixes) {
      if (ends_with_ignoring_case(path, suffix)) return layout.format;
    }
  }
  return TrajectoryFormat::csv;  // stdout and every other name
}

namespace {
std::atomic<Hdf5ReadWatch*> installed_watch{nullptr};
}  // namespace

Hdf5ReadWatch* set_hdf5_read_watch(Hdf5ReadWatch* watch) { return installed_watch.exchange(watch); }

Hdf5WatchedRead::Hdf5WatchedRead(const std::string& name, std::uintmax_t bytes)
    : watch_(installed_watch.load()) {
  if (watch_ != nullptr) watch_->begin(name, bytes);
}
Hdf5WatchedRead::~Hdf5WatchedRead() {
  if (watch_ != nullptr) watch_->end();
}
Hdf5WatchPause::Hdf5WatchPause() : watch_(installed_watch.load()) {
  if (watch_ != nullptr) watch_->pause();
}
Hdf5WatchPause::~Hdf5WatchPause() {
  if (watch_ != nullptr) watch_->resume();
}

}  // namespace cdmp::io
