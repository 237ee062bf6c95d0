// Files as every reader and writer of cdmp uses them: a whole input read at once, `-` for stdin
// and stdout resolved in one place, the names used for them in messages, and output files that
// appear only when everything was written (an atomic output; a failed close is a
// failure).
#pragma once

#include <memory>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace cdmp::io {

/// The reason of a failed system call, strerror(err), or "unknown error" for 0.
std::string error_text(int err);

/// "cannot write <what>: <reason>", the reason left out when err is 0.
std::string write_failure(const std::string& what, int err);

/// The whole content of a file, or of stdin when `path` is "-". Throws IoError naming the file.
/// Before it reads stdin it calls the hook set by set_stdin_read_hook, if any.
std::string read_all(const std::string& path);

/// A function read_all calls just before it reads standard input (path "-"). The library prints
/// nothing itself: a program may install one that tells its user, when stdin is a terminal, that
/// it now waits for input there (the tools' run_main does, tools/common/cli.cpp).
using StdinReadHook = void (*)();

/// Sets the hook read_all calls before reading stdin (nullptr: none, the default) and returns the
/// previous one. Not thread-safe against a concurrent read_all: set it before reading.
StdinReadHook set_stdin_read_hook(StdinReadHook hook);

/// `text` without the UTF-8 byte-order mark (EF BB BF) it may start with: spreadsheets write
/// one before a CSV's header, and the readers accept it (man/cdmp-formats.5).
inline std::string_view without_utf8_bom(std::string_view text) {
  constexpr std::string_view kBom = "\xEF\xBB\xBF";
  return text.substr(0, kBom.size()) == kBom ? text.substr(kBom.size()) : text;
}

/// The name to use for `path` in messages: "<stdin>"/"<stdout>" for "-", else the path with its
/// control characters, invisible code points and invalid UTF-8 escaped (detail::escaped: a
/// newline is "\x0a"), so that an error naming a file stays one line that changes no terminal.
std::string display_name(const std::string& path, bool output = false);

/// Names for a message, quoted and comma-separated: the first `shown`, then "and K more", so a
/// database of thousands of demos still gives a one-line error of readable length.
std::string name_list(const std::vector<std::string>& names, std::size_t shown = 8);

/// An output file that appears only when everything was written: data goes to a temporary file
/// in the target's folder, commit() checks the stream, closes and renames it over the target.
/// Destroyed without commit() (an error was thrown), it removes the temporary and leaves any
/// existing target untouched. With path "-" it writes to stdout's file descriptor (std::cout is
/// flushed first) and commit() flushes it. Write failures keep their reason ("No space left on
/// device") for the error commit() throws. A target
/// that exists and is not a regular file (a device such as /dev/null, a FIFO) is written in
/// place: renaming over it would replace the device. The temporary file gets the permissions a
/// newly created file would get (0666 & ~umask). While it exists, the temporary file is also
/// known to remove_temporary_files_from_signal.
class AtomicOutput {
 public:
  explicit AtomicOutput(std::string path);
  ~AtomicOutput();
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  std::ostream& stream();
  void commit();
  const std::string& path() const { return path_; }
  /// True when the text goes to a temporary file renamed over the target by commit(), so that
  /// nothing reaches the target before: a writer may then send its output on piece by piece.
  /// False for stdout and for targets written in place, which see every write at once.
  bool replaces() const { return !temp_path_.empty(); }
  /// The temporary file commit() renames over the target, when replaces(): a writer that needs a
  /// path of its own (libhdf5) writes there instead of into stream(). Empty otherwise.
  const std::string& temp_path() const { return temp_path_; }

 private:
  class FdBuffer;  // a stream buffer over a file descriptor that keeps the errno of a failure
  std::string path_;
  std::string temp_path_;
  int fd_ = -1;
  std::unique_ptr<FdBuffer> buffer_;
  std::unique_ptr<std::ostream> stream_;
  bool committed_ = false;
  int temp_slot_ = -1;  // its place among the temporary files a signal removes, or -1
};

/// Removes the temporary file of every AtomicOutput not yet committed or destroyed, using only
/// async-signal-safe calls (unlink(2)): for a handler of SIGINT, SIGTERM or SIGHUP that a program
/// installs (the library installs none; the tools' run_main does, tools/common/output_safety.hpp),
/// so that an interrupted program leaves no temporary file and its targets as they were. The
/// process is expected to end after it: the outputs it removed stay unusable.
void remove_temporary_files_from_signal() noexcept;

/// Write `data` to `path` ("-" = stdout) atomically.
void write_file_atomically(const std::string& path, const std::string& data);

}  // namespace cdmp::io
