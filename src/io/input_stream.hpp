// An input read piece by piece instead of whole (src/io/file.cpp): a file by its path or stdin
// ("-"), its first bytes peeked for the detection of its layout, and the spool that gives an
// input without a path of its own (stdin, a pipe) one that libhdf5 can open. Private to src/io.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "cdmp/error.hpp"

namespace cdmp::io {

/// A file or stdin, read in chunks. Opening "-" calls the stdin read hook (set_stdin_read_hook),
/// as read_all does; the errors are read_all's ("cannot open PATH: ...", "cannot read NAME: ...").
class InputStream {
 public:
  explicit InputStream(const std::string& path);
  ~InputStream();
  InputStream(const InputStream&) = delete;
  InputStream& operator=(const InputStream&) = delete;

  /// The first bytes of the input: at least `n` unless it is shorter, read once and handed out
  /// again by the first read(). Before the first read() only.
  std::string_view peek(std::size_t n);
  /// The `n` bytes at `offset` of the input (fewer at its end), before the first read() only.
  /// From a regular file by pread(2), so that what lies before them is not read into memory;
  /// from a stream (a pipe, a terminal) peeked like the first bytes. Valid until the next call.
  std::string_view peek_at(std::size_t offset, std::size_t n);
  /// The next bytes, the peeked ones first; empty at the end of the input. Valid until the next
  /// call.
  std::string_view read();
  /// The size of a regular file, else 0 (a hint for a caller that reads all of it).
  std::size_t size_hint() const { return size_hint_; }
  /// The name of the input in messages ("<stdin>" for "-").
  const std::string& name() const { return name_; }

 private:
  std::string_view read_fd();
  std::string name_;
  int fd_ = -1;
  bool owned_ = false;  // a file this object opened (closed by it), not stdin
  std::size_t size_hint_ = 0;
  long long start_ = -1;  // a regular file's offset when opened (stdin may be past its start)
  std::string window_;    // peek_at's bytes of a regular file
  std::string peeked_;
  bool peeked_out_ = false;  // read() handed out peeked_
  bool ended_ = false;       // read(2) returned 0
  std::string chunk_;
};

/// The most MiB of a stream copied or read whole: 16 GiB, or $CDMP_SPOOL_MAX_MIB (src/io/file.cpp
/// says why). Throws UsageError for a setting that is not a positive integer.
std::uint64_t stream_max_mib();
/// The error for the stream `name` found longer than `max_mib` MiB; `where` says where it went
/// ("copied to a temporary file in /tmp", "read").
IoError stream_too_long(const std::string& name, std::uint64_t max_mib, const std::string& where);

/// The rest of `in` copied into a temporary file in $TMPDIR (else /tmp), for a reader that needs a
/// file by its path (libhdf5). The file has no name while it is written (O_TMPFILE), then one,
/// path(), until drop_name() or the destructor, the time libhdf5 takes to open it; while it has
/// a name, remove_temporary_files_from_signal knows it. (Where the file system has no O_TMPFILE,
/// a mkstemp file has its name, so known, from the start.) The space is freed when the object is
/// destroyed and the file closed, and by the kernel when the process ends.
class SpooledInput {
 public:
  explicit SpooledInput(InputStream& in);
  ~SpooledInput();
  SpooledInput(const SpooledInput&) = delete;
  SpooledInput& operator=(const SpooledInput&) = delete;
  const std::string& path() const { return path_; }
  /// Removes the name once the reader has the file open.
  void drop_name() noexcept;

 private:
  void link_name(const std::string& folder);
  void release() noexcept;
  int fd_ = -1;
  std::string path_;
  int slot_ = -1;  // its place among the files a signal removes, or -1
  bool named_dropped_ = false;
};

}  // namespace cdmp::io
