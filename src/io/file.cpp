#include "cdmp/io/file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <utility>

#include "cdmp/detail/printable.hpp"
#include "cdmp/error.hpp"
#include "input_stream.hpp"

namespace cdmp::io {

namespace {

// The temporary files of live AtomicOutputs, for remove_temporary_files_from_signal. A signal
// handler may not allocate, lock or follow a std::string another thread may free, so each path is
// copied into a fixed slot whose state says who may touch it: the registering thread fills a
// free slot, the handler claims a live one before reading it, and a slot the handler claimed is
// never written again (the process is ending).
enum SlotState : int { kFree, kFilling, kLive, kRemoving, kRemoved };
constexpr std::size_t kTemporarySlots = 16;      // a tool has at most three outputs open at once
constexpr std::size_t kTemporaryPathMax = 4096;  // PATH_MAX on Linux
static_assert(std::atomic<int>::is_always_lock_free, "the handler's atomics must not lock");
// States and paths apart and without initializers: objects of static storage are zeroed (kFree)
// before the program starts, so neither array is written at start-up. (A struct with an
// initialized state made g++ write all 16 states at start, one fresh 4 KiB page each.)
static_assert(kFree == 0, "the slots' states start zeroed");
std::atomic<int> slot_states[kTemporarySlots];
char slot_paths[kTemporarySlots][kTemporaryPathMax];

/// The slot now holding `path`, or -1 when it is too long or every slot is taken (the file is
/// then still removed by ~AtomicOutput, only not by a signal).
int register_temporary(const std::string& path) {
  if (path.size() >= kTemporaryPathMax) return -1;
  for (std::size_t k = 0; k < kTemporarySlots; ++k) {
    int expected = kFree;
    if (slot_states[k].compare_exchange_strong(expected, kFilling)) {
      std::memcpy(slot_paths[k], path.c_str(), path.size() + 1);
      slot_states[k].store(kLive);
      return static_cast<int>(k);
    }
  }
  return -1;
}

/// Frees the slot of a temporary file that was renamed or removed.
void forget_temporary(int slot) {
  if (slot < 0) return;
  std::atomic<int>& state = slot_states[slot];
  int expected = kLive;
  if (state.compare_exchange_strong(expected, kFree)) return;
  expected = kRemoved;  // removed by the handler already; kRemoving: the handler is at work
  state.compare_exchange_strong(expected, kFree);
}

}  // namespace

void remove_temporary_files_from_signal() noexcept {
  for (std::size_t k = 0; k < kTemporarySlots; ++k) {
    int expected = kLive;
    if (slot_states[k].compare_exchange_strong(expected, kRemoving)) {
      ::unlink(slot_paths[k]);
      slot_states[k].store(kRemoved);
    }
  }
}

std::string error_text(int err) { return err != 0 ? std::strerror(err) : "unknown error"; }

std::string write_failure(const std::string& what, int err) {
  return err != 0 ? fmt::format("cannot write {}: {}", what, std::strerror(err))
                  : fmt::format("cannot write {}", what);
}

namespace {
StdinReadHook stdin_read_hook = nullptr;

/// Writes all `n` bytes to `fd`; returns 0, or the errno of the failure.
int write_fully(int fd, const char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t written = ::write(fd, data, n);
    if (written < 0) {
      if (errno != EINTR) return errno;
      continue;
    }
    data += written;
    n -= static_cast<std::size_t>(written);
  }
  return 0;
}

std::string temporary_folder() {
  const char* folder = std::getenv("TMPDIR");
  return folder != nullptr && *folder != '\0' ? folder : "/tmp";
}

// A name in `folder` that no file has yet, for linkat (the process id and a count make it unique
// among cdmp's processes; EEXIST makes the caller try the next).
std::string spool_name(const std::string& folder) {
  static std::atomic<unsigned> count{0};
  return fmt::format("{}/.cdmp-spool.{}.{}", folder, ::getpid(), count++);
}
}  // namespace

// The most bytes of a stream copied to a temporary file (SpooledInput) or read whole
// (read_whole_input), in MiB: 16 GiB, or
// $CDMP_SPOOL_MAX_MIB (man/cdmp-formats.5). Far beyond a database of demonstrations (a CSV sample
// line of make-synthetic is about 220 bytes: 16 GiB are some 78 million samples, 21 hours at
// 1 kHz), and reached by an endless stream (a device, a program that never stops writing) in
// seconds (about 1 s per GiB from /dev/zero on the development machine), before it fills the disk.
constexpr std::uint64_t kSpoolMaxMiB = std::uint64_t{16} << 10;

std::uint64_t stream_max_mib() {
  const char* setting = std::getenv("CDMP_SPOOL_MAX_MIB");
  if (setting == nullptr || *setting == '\0') return kSpoolMaxMiB;
  std::uint64_t mib = 0;
  const char* end = setting + std::strlen(setting);
  const auto [rest, err] = std::from_chars(setting, end, mib);
  if (err != std::errc() || rest != end || mib == 0 || mib > (std::uint64_t{1} << 40)) {
    throw UsageError(fmt::format("CDMP_SPOOL_MAX_MIB='{}' is not a number of MiB (an integer >= 1)",
                                 detail::printable(setting)));
  }
  return mib;
}

IoError stream_too_long(const std::string& name, std::uint64_t max_mib, const std::string& where) {
  return IoError(
      fmt::format("{}: longer than {} MiB, the most of a stream {} (CDMP_SPOOL_MAX_MIB): "
                  "an endless input?",
                  name, max_mib, where));
}

SpooledInput::SpooledInput(InputStream& in) {
  const std::string folder = temporary_folder();
  // Without a name while it is written (O_TMPFILE); where the file system has none, a mkstemp
  // file whose name the signal handler knows.
  fd_ = ::open(folder.c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0600);
  if (fd_ < 0 && (errno == EOPNOTSUPP || errno == EISDIR || errno == EINVAL)) {
    path_ = folder + "/.cdmp-spool.XXXXXX";
    fd_ = ::mkostemp(path_.data(), O_CLOEXEC);
    if (fd_ >= 0) slot_ = register_temporary(path_);
  }
  if (fd_ < 0) {
    throw IoError(fmt::format("cannot create a temporary file in {} for {}: {}", folder, in.name(),
                              error_text(errno)));
  }
  try {
    const std::uint64_t max_mib = stream_max_mib();
    std::uint64_t copied = 0;
    for (std::string_view chunk = in.read(); !chunk.empty(); chunk = in.read()) {
      copied += chunk.size();
      if (copied > (max_mib << 20)) {
        throw stream_too_long(in.name(), max_mib, "copied to a temporary file in " + folder);
      }
      const int err = write_fully(fd_, chunk.data(), chunk.size());
      if (err != 0) {
        throw IoError(fmt::format("cannot copy {} to a temporary file in {}: {}", in.name(), folder,
                                  error_text(err)));
      }
    }
    if (path_.empty()) link_name(folder);
  } catch (...) {
    release();
    throw;
  }
}

// libhdf5 opens a file by a name it resolves (a /proc/self/fd link does not resolve to a file
// that has none): the written file gets one now, known to the signal handler until drop_name().
void SpooledInput::link_name(const std::string& folder) {
  const std::string fd_path = fmt::format("/proc/self/fd/{}", fd_);
  for (int attempt = 0; attempt < 100; ++attempt) {
    std::string name = spool_name(folder);
    slot_ = register_temporary(name);
    if (::linkat(AT_FDCWD, fd_path.c_str(), AT_FDCWD, name.c_str(), AT_SYMLINK_FOLLOW) == 0) {
      path_ = std::move(name);
      return;
    }
    const int err = errno;
    forget_temporary(slot_);
    slot_ = -1;
    if (err != EEXIST) {
      throw IoError(fmt::format("cannot name a temporary file in {}: {}", folder, error_text(err)));
    }
  }
  throw IoError(fmt::format("cannot name a temporary file in {}", folder));
}

void SpooledInput::drop_name() noexcept {
  if (path_.empty() || named_dropped_) return;
  ::unlink(path_.c_str());
  forget_temporary(slot_);  // after the unlink: a signal before it still removes the file
  slot_ = -1;
  named_dropped_ = true;
}

void SpooledInput::release() noexcept {
  drop_name();
  ::close(fd_);
}

SpooledInput::~SpooledInput() { release(); }

StdinReadHook set_stdin_read_hook(StdinReadHook hook) {
  const StdinReadHook previous = stdin_read_hook;
  stdin_read_hook = hook;
  return previous;
}

InputStream::InputStream(const std::string& path) : name_(display_name(path)) {
  const bool use_stdin = path == "-";
  if (use_stdin && stdin_read_hook != nullptr) stdin_read_hook();
  fd_ = use_stdin ? STDIN_FILENO : ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw IoError(fmt::format("cannot open {}: {}", name_, error_text(errno)));
  owned_ = !use_stdin;
  struct stat info {};
  if (::fstat(fd_, &info) == 0 && S_ISREG(info.st_mode)) {
    size_hint_ = static_cast<std::size_t>(info.st_size);
    start_ = ::lseek(fd_, 0, SEEK_CUR);
  }
}

InputStream::~InputStream() {
  if (owned_) ::close(fd_);
}

std::string_view InputStream::peek(std::size_t n) {
  // Room for all of it at once (a regular file: its size, if smaller): a string grown by
  // doubling would copy the bytes into every larger block, each page of it a first touch.
  peeked_.reserve(size_hint_ > 0 ? std::min(n, size_hint_) : n);
  while (!peeked_out_ && peeked_.size() < n) {
    const std::string_view got = read_fd();
    if (got.empty()) break;
    peeked_.append(got);
  }
  return peeked_;
}

std::string_view InputStream::peek_at(std::size_t offset, std::size_t n) {
  if (start_ >= 0 && !peeked_out_) {
    window_.resize(n);
    while (true) {
      const ssize_t got = ::pread(fd_, window_.data(), n,
                                  static_cast<off_t>(start_ + static_cast<long long>(offset)));
      if (got >= 0) return std::string_view(window_.data(), static_cast<std::size_t>(got));
      if (errno != EINTR) break;  // a file that cannot be read at an offset: as a stream
    }
  }
  const std::string_view head = peek(offset + n);
  return head.size() > offset ? head.substr(offset, n) : std::string_view();
}

// Reads through a small reused buffer: a caller appending the chunks touches its pages once, by
// the copy, with no zero-filling resize first. On a virtual machine every first touch of a page is
// an expensive fault (bench/README.md has the figure).
std::string_view InputStream::read_fd() {
  constexpr std::size_t kChunk = 1 << 16;
  if (ended_) return {};  // a terminal's end of file is read once: reading again would wait
  chunk_.resize(kChunk);
  while (true) {
    const ssize_t got = ::read(fd_, chunk_.data(), kChunk);
    ended_ = got == 0;
    if (got >= 0) return std::string_view(chunk_.data(), static_cast<std::size_t>(got));
    if (errno != EINTR) {
      throw IoError(fmt::format("cannot read {}: {}", name_, error_text(errno)));
    }
  }
}

std::string_view InputStream::read() {
  if (!peeked_out_) {
    peeked_out_ = true;
    if (!peeked_.empty()) return peeked_;
  }
  return read_fd();
}

std::string read_all(const std::string& path) {
  InputStream in(path);
  std::string data;
  data.reserve(in.size_hint());  // a regular file: no reallocation
  for (std::string_view chunk = in.read(); !chunk.empty(); chunk = in.read()) data.append(chunk);
  return data;
}

std::string name_list(const std::vector<std::string>& names, std::size_t shown) {
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < shown; ++i) {
    if (i > 0) out += ", ";
    out += '"' + detail::printable(names[i]) + '"';  // names from a file: maybe hostile
  }
  if (names.size() > shown) out += fmt::format(" and {} more", names.size() - shown);
  return out;
}

std::string display_name(const std::string& path, bool output) {
  if (path == "-") return output ? "<stdout>" : "<stdin>";
  return detail::escaped(path);
}

/// Buffers output to a file descriptor and writes it with write(2), keeping the errno of the first
/// failure: std::ofstream and stdio lose it by the time a stream's state is checked.
class AtomicOutput::FdBuffer : public std::streambuf {
 public:
  explicit FdBuffer(int fd) : fd_(fd), buffer_(kSize) {
    setp(buffer_.data(), buffer_.data() + buffer_.size());
  }
  /// The errno of the first failed write, or 0.
  int error() const { return error_; }

 protected:
  int_type overflow(int_type ch) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(ch, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(ch);
      pbump(1);
    }
    return traits_type::not_eof(ch);
  }
  std::streamsize xsputn(const char* data, std::streamsize n) override {
    if (n < static_cast<std::streamsize>(kSize)) return std::streambuf::xsputn(data, n);
    // Large blocks (a whole formatted file) go out directly, without a copy into the buffer.
    if (!drain() || !write_all(data, static_cast<std::size_t>(n))) return 0;
    return n;
  }
  int sync() override { return drain() ? 0 : -1; }

 private:
  static constexpr std::size_t kSize = 1 << 16;

  bool drain() {
    const bool ok = write_all(pbase(), static_cast<std::size_t>(pptr() - pbase()));
    setp(buffer_.data(), buffer_.data() + buffer_.size());
    return ok;
  }
  bool write_all(const char* data, std::size_t n) {
    if (error_ == 0) error_ = write_fully(fd_, data, n);
    return error_ == 0;
  }

  int fd_;
  std::vector<char> buffer_;
  int error_ = 0;
};

AtomicOutput::AtomicOutput(std::string path) : path_(std::move(path)) {
  struct stat info {};
  if (path_ == "-") {
    std::cout.flush();  // what the tool wrote to std::cout comes first
    fd_ = STDOUT_FILENO;
  } else if (::stat(path_.c_str(), &info) == 0 && !S_ISREG(info.st_mode)) {
    // A device, a FIFO, /dev/stdout: there is no file to replace, and renaming over it would
    // replace the device itself. Write to it in place.
    fd_ = ::open(path_.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd_ < 0)
      throw IoError(
          fmt::format("cannot open {}: {}", display_name(path_, true), error_text(errno)));
  } else {
    const std::size_t slash = path_.find_last_of('/');
    const std::string folder = slash == std::string::npos ? "" : path_.substr(0, slash + 1);
    const std::string base = slash == std::string::npos ? path_ : path_.substr(slash + 1);
    std::string name = folder + "." + base + ".tmp.XXXXXX";
    fd_ = ::mkostemp(name.data(), O_CLOEXEC);
    if (fd_ < 0)
      throw IoError(
          fmt::format("cannot create {}: {}", display_name(path_, true), error_text(errno)));
    temp_path_ = name;
    temp_slot_ = register_temporary(temp_path_);
    // mkstemp makes the file 0600; give it the permissions of a file created the usual way.
    const mode_t mask = ::umask(0);
    ::umask(mask);
    if (::fchmod(fd_, 0666 & ~mask) != 0) {
      const int err = errno;
      ::close(fd_);
      ::unlink(temp_path_.c_str());
      forget_temporary(temp_slot_);
      throw IoError(
          fmt::format("cannot create {}: {}", display_name(path_, true), error_text(err)));
    }
  }
  buffer_ = std::make_unique<FdBuffer>(fd_);
  stream_ = std::make_unique<std::ostream>(buffer_.get());
}

AtomicOutput::~AtomicOutput() {
  if (fd_ >= 0 && fd_ != STDOUT_FILENO) ::close(fd_);
  if (!committed_ && !temp_path_.empty()) ::unlink(temp_path_.c_str());
  forget_temporary(temp_slot_);  // after the unlink: a signal before it still removes the file
}

std::ostream& AtomicOutput::stream() { return *stream_; }

void AtomicOutput::commit() {
  if (committed_) throw IoError(fmt::format("{}: committed twice", display_name(path_, true)));
  stream_->flush();
  int err = buffer_->error();
  if (err == 0 && !*stream_) err = -1;  // a failure of the stream itself (badbit set by a caller)
  if (fd_ != STDOUT_FILENO) {
    if (::close(fd_) != 0 && err == 0) err = errno;
    fd_ = -1;
  }
  if (err != 0) throw IoError(write_failure(display_name(path_, true), err > 0 ? err : 0));
  if (!temp_path_.empty() && std::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    throw IoError(
        fmt::format("cannot replace {}: {}", display_name(path_, true), error_text(errno)));
  }
  committed_ = true;
  forget_temporary(temp_slot_);  // renamed: the name is the target's now
  temp_slot_ = -1;
}

void write_file_atomically(const std::string& path, const std::string& data) {
  AtomicOutput output(path);
  output.stream().write(data.data(), static_cast<std::streamsize>(data.size()));
  output.commit();
}

}  // namespace cdmp::io
