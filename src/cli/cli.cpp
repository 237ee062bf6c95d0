#include "cdmp/cli.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <Eigen/Core>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <new>
#include <nlohmann/json.hpp>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wold-style-cast"
#include <H5public.h>
#pragma GCC diagnostic pop

#include "cdmp/error.hpp"
#include "cdmp/version.hpp"

namespace cdmp::cli {

namespace {

std::string error_text(int err) { return err != 0 ? std::strerror(err) : "unknown error"; }

/// "cannot write <what>: <reason>", the reason left out when the system gave none.
std::string write_failure(const std::string& what, int err) {
  return err != 0 ? fmt::format("cannot write {}: {}", what, std::strerror(err))
                  : fmt::format("cannot write {}", what);
}

/// Pushes what `stream` holds to the system, bypassing the stream's state (a stream that failed
/// earlier would skip the flush, and with it the reason). Returns 0 or the errno of the failure.
int push(std::ostream& stream) {
  errno = 0;
  const bool synced = stream.rdbuf()->pubsync() == 0;
  const int err = errno;
  if (synced && stream) return 0;
  return err != 0 ? err : -1;
}

// Characters that need no quoting in a POSIX shell word.
constexpr const char* kShellSafe =
    "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789@%+=:,./-_";

std::string shell_quote(const std::string& arg) {
  if (!arg.empty() && arg.find_first_not_of(kShellSafe) == std::string::npos) return arg;
  std::string out = "'";
  for (char c : arg) {
    if (c == '\'') {
      out += "'\\''";  // close the quote, an escaped quote, open again
    } else {
      out += c;
    }
  }
  return out + "'";
}

/// The command line: argv shell-quoted where needed. argv[0] is reduced to the tool's file name,
/// so that provenance does not depend on where the tool was installed.
std::string command_line(int argc, char** argv) {
  std::string out;
  for (int i = 0; i < argc; ++i) {
    std::string arg = argv[i];
    if (i == 0) arg = arg.substr(arg.find_last_of('/') + 1);
    if (i > 0) out += ' ';
    out += shell_quote(arg);
  }
  return out;
}

/// `message` on one line: line breaks (CLI11 uses some) become "; ".
std::string one_line(std::string message) {
  while (!message.empty() && message.back() == '\n') message.pop_back();
  for (std::size_t pos = message.find('\n'); pos != std::string::npos;
       pos = message.find('\n', pos)) {
    message.replace(pos, 1, "; ");
  }
  return message;
}

int report(const std::string& tool, int status, const std::string& message) {
  std::cout.flush();  // data before the diagnostic
  std::cerr << tool << ": error: " << one_line(message) << '\n';
  return status;
}

int report_usage(const std::string& tool, const std::string& message) {
  return report(tool, kExitUsage, fmt::format("{}; see '{} --help'", one_line(message), tool));
}

/// Flushes and closes stdout; a failure (a full disk, /dev/full) is an error of the tool, reported
/// unless an error line was already printed (`reported`): one line on stderr.
int finish_stdout(const std::string& tool, int status, int failure_status, bool reported) {
  int err = push(std::cout);
  if (err == 0 && std::ferror(stdout)) err = -1;
  errno = 0;
  if (std::fclose(stdout) != 0 && err == 0) err = errno != 0 ? errno : -1;
  if (err == 0) return status;
  if (reported) return status;
  std::cerr << tool << ": error: " << write_failure("<stdout>", err > 0 ? err : 0) << '\n';
  return failure_status;
}

/// The value name of an option without the validator descriptions CLI11 appends ("FORMAT", not
/// "FORMAT:{auto,csv,hdf5}").
std::string value_name(const CLI::Option& option) {
  const std::string full = option.get_type_name();
  return full.substr(0, full.find(':'));
}

/// The choices of an option made by add_choice_option: its validator describes them as "{a,b}".
std::vector<std::string> choices_of(CLI::Option& option) {
  std::vector<std::string> out;
  CLI::Validator* validator = nullptr;
  try {
    validator = option.get_validator(kChoicesValidator);
  } catch (const CLI::OptionNotFound&) {
    return out;
  }
  std::string set = validator->get_description();
  if (set.size() < 2 || set.front() != '{' || set.back() != '}') return out;
  set = set.substr(1, set.size() - 2);
  std::size_t start = 0;
  while (start <= set.size()) {
    const std::size_t comma = std::min(set.find(',', start), set.size());
    out.push_back(set.substr(start, comma - start));
    start = comma + 1;
  }
  return out;
}

nlohmann::json app_json(CLI::App& app) {
  nlohmann::json out{{"name", app.get_name()},
                     {"description", app.get_description()},
                     {"options", nlohmann::json::array()},
                     {"positionals", nlohmann::json::array()},
                     {"subcommands", nlohmann::json::array()}};
  for (CLI::Option* option : app.get_options()) {
    const bool flag = option->get_items_expected_max() == 0;
    nlohmann::json entry{
        {"value", flag ? nlohmann::json(nullptr) : nlohmann::json(value_name(*option))},
        {"choices", choices_of(*option)},
        {"description", option->get_description()}};
    if (option->nonpositional()) {
      entry["short"] = option->get_snames();
      entry["long"] = option->get_lnames();
      out["options"].push_back(entry);
    } else if (option->get_positional()) {
      entry["name"] = option->get_name(true);
      out["positionals"].push_back(entry);
    }
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    out["subcommands"].push_back(app_json(*sub));
  }
  return out;
}

}  // namespace

std::string options_json(CLI::App& app) { return app_json(app).dump(2) + "\n"; }

std::string version_text(const std::string& tool) {
  unsigned h5_major = 0, h5_minor = 0, h5_release = 0;
  H5get_libversion(&h5_major, &h5_minor, &h5_release);
  return fmt::format(
      "{} (cdmp) {}\nEigen {}.{}.{}, HDF5 {}.{}.{}, CLI11 {}, nlohmann-json {}.{}.{}, fmt {}.{}.{}",
      tool, kVersion, EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION, h5_major,
      h5_minor, h5_release, CLI11_VERSION, NLOHMANN_JSON_VERSION_MAJOR, NLOHMANN_JSON_VERSION_MINOR,
      NLOHMANN_JSON_VERSION_PATCH, FMT_VERSION / 10000, FMT_VERSION / 100 % 100, FMT_VERSION % 100);
}

int run_main(const std::string& tool, const std::string& description, int argc, char** argv,
             const std::function<void(CLI::App&, Invocation&)>& configure,
             const std::function<int(const Invocation&)>& run, int failure_status) {
  tune_allocator();
  io::Hdf5Deadline::set_exit_status(failure_status);
  std::signal(SIGPIPE, SIG_DFL);
  int status = kExitOk;
  bool reported = false;  // an error line is on stderr
  try {
    Invocation invocation;
    invocation.tool = tool;
    invocation.command_line = command_line(argc, argv);
    CLI::App app(description, tool);
    app.set_version_flag("--version", [&tool] { return version_text(tool); });
    bool no_provenance = false;
    app.add_flag("--no-provenance", no_provenance,
                 "write outputs without the tool, version and command line that made them");
    configure(app, invocation);
    if (argc == 2 && std::strcmp(argv[1], "--cdmp-options-json") == 0) {
      std::cout << options_json(app);
      return finish_stdout(tool, kExitOk, failure_status, false);
    }
    bool parsed = false;
    try {
      app.parse(argc, argv);
      parsed = true;
    } catch (const CLI::ParseError& e) {
      if (e.get_exit_code() != 0) {
        return finish_stdout(tool, report_usage(tool, e.what()), failure_status, true);
      }
      app.exit(e, std::cout, std::cerr);  // --help, --version: to stdout, status 0
    }
    if (parsed) {
      invocation.provenance = !no_provenance;
      status = run(invocation);
    }
  } catch (const UsageError& e) {
    status = report_usage(tool, e.what());
    reported = true;
  } catch (const Error& e) {
    status = report(tool, failure_status, e.what());
    reported = true;
  } catch (const std::bad_alloc&) {
    status = report(tool, kExitFailure, "out of memory");
    reported = true;
  } catch (const std::exception& e) {
    status = report(tool, kExitFailure, e.what());
    reported = true;
  }
  return finish_stdout(tool, status, failure_status, reported);
}

std::string read_all(const std::string& path) {
  const bool use_stdin = path == "-";
  const int fd = use_stdin ? STDIN_FILENO : ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw IoError(fmt::format("cannot open {}: {}", path, error_text(errno)));
  std::string data;
  struct stat info {};
  if (::fstat(fd, &info) == 0 && S_ISREG(info.st_mode)) {
    data.reserve(static_cast<std::size_t>(info.st_size));
  }
  // Read through a small reused buffer and append: the string's pages are touched once, by the
  // copy, with no zero-filling resize first and, for a regular file, no reallocation (its size is
  // reserved). On a virtual machine every first touch of a page is an expensive fault, so a 4 MB
  // input read this way costs about a third of resizing first (measured in bench/README.md).
  constexpr std::size_t kChunk = 1 << 16;
  std::unique_ptr<char[]> chunk(new char[kChunk]);
  while (true) {
    const ssize_t got = ::read(fd, chunk.get(), kChunk);
    if (got == 0) break;
    if (got < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      if (!use_stdin) ::close(fd);
      throw IoError(fmt::format("cannot read {}: {}", display_name(path), error_text(err)));
    }
    data.append(chunk.get(), static_cast<std::size_t>(got));
  }
  if (!use_stdin) ::close(fd);
  return data;
}

std::vector<std::string> provenance_lines(const Invocation& inv) {
  if (!inv.provenance) return {};
  return {fmt::format("{} {}", inv.tool, kVersion), fmt::format("command: {}", inv.command_line)};
}

std::string name_list(const std::vector<std::string>& names, std::size_t shown) {
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < shown; ++i) {
    if (i > 0) out += ", ";
    out += '"' + names[i] + '"';
  }
  if (names.size() > shown) out += fmt::format(" and {} more", names.size() - shown);
  return out;
}

std::string display_name(const std::string& path, bool output) {
  if (path == "-") return output ? "<stdout>" : "<stdin>";
  return path;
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
    while (n > 0 && error_ == 0) {
      const ssize_t written = ::write(fd_, data, n);
      if (written < 0) {
        if (errno != EINTR) error_ = errno;
        continue;
      }
      data += written;
      n -= static_cast<std::size_t>(written);
    }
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
    if (fd_ < 0) throw IoError(fmt::format("cannot open {}: {}", path_, error_text(errno)));
  } else {
    const std::size_t slash = path_.find_last_of('/');
    const std::string folder = slash == std::string::npos ? "" : path_.substr(0, slash + 1);
    const std::string base = slash == std::string::npos ? path_ : path_.substr(slash + 1);
    std::string name = folder + "." + base + ".tmp.XXXXXX";
    fd_ = ::mkostemp(name.data(), O_CLOEXEC);
    if (fd_ < 0) throw IoError(fmt::format("cannot create {}: {}", path_, error_text(errno)));
    temp_path_ = name;
    // mkstemp makes the file 0600; give it the permissions of a file created the usual way.
    const mode_t mask = ::umask(0);
    ::umask(mask);
    if (::fchmod(fd_, 0666 & ~mask) != 0) {
      const int err = errno;
      ::close(fd_);
      ::unlink(temp_path_.c_str());
      throw IoError(fmt::format("cannot create {}: {}", path_, error_text(err)));
    }
  }
  buffer_ = std::make_unique<FdBuffer>(fd_);
  stream_ = std::make_unique<std::ostream>(buffer_.get());
}

AtomicOutput::~AtomicOutput() {
  if (fd_ >= 0 && fd_ != STDOUT_FILENO) ::close(fd_);
  if (!committed_ && !temp_path_.empty()) ::unlink(temp_path_.c_str());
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
    throw IoError(fmt::format("cannot replace {}: {}", path_, error_text(errno)));
  }
  committed_ = true;
}

void write_file_atomically(const std::string& path, const std::string& data) {
  AtomicOutput output(path);
  output.stream().write(data.data(), static_cast<std::streamsize>(data.size()));
  output.commit();
}

Progress::Progress(std::ostream& out, bool enabled, std::string tool, std::string what,
                   std::size_t total)
    : out_(&out),
      enabled_(enabled && total >= 2),
      tool_(std::move(tool)),
      what_(std::move(what)),
      total_(total) {}

Progress Progress::on_stderr(std::string tool, std::string what, std::size_t total, bool wanted) {
  return Progress(std::cerr, wanted && ::isatty(STDERR_FILENO) == 1, std::move(tool),
                  std::move(what), total);
}

Progress::Progress(Progress&& other) noexcept
    : out_(other.out_),
      enabled_(other.enabled_),
      tool_(std::move(other.tool_)),
      what_(std::move(other.what_)),
      total_(other.total_),
      last_(other.last_),
      drawn_(other.drawn_) {
  other.enabled_ = false;
  other.drawn_ = false;
}

Progress::~Progress() {
  if (drawn_) *out_ << "\r\033[K" << std::flush;  // clear the line for what comes next
}

void Progress::update(std::size_t done) {
  if (!enabled_) return;
  constexpr double kRedrawSeconds = 0.1;  // often enough to look alive, rarely enough to be cheap
  const double now =
      std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  if (drawn_ && done < total_ && now - last_ < kRedrawSeconds) return;
  last_ = now;
  drawn_ = true;
  *out_ << fmt::format("\r{}: {} {}/{}\033[K", tool_, what_, done, total_) << std::flush;
}

CLI::Option* add_output_option(CLI::App& app, std::string& path, const std::string& what) {
  if (path.empty()) path = "-";
  return app.add_option("-o,--output", path, what + " ('-' is stdout)")
      ->type_name("FILE")
      ->capture_default_str();
}

namespace {
// Names of choices, in the order help and errors list them.
const std::vector<std::pair<std::string, io::TrajectoryFormat>> kFormats = {
    {"auto", io::TrajectoryFormat::automatic},
    {"csv", io::TrajectoryFormat::csv},
    {"hdf5", io::TrajectoryFormat::hdf5}};
const std::vector<std::pair<std::string, io::QuatOrder>> kQuatOrders = {
    {"wxyz", io::QuatOrder::wxyz}, {"xyzw", io::QuatOrder::xyzw}};
}  // namespace

CLI::Option* add_format_option(CLI::App& app, io::TrajectoryFormat& format) {
  return add_choice_option(
             app, "--format", format, kFormats,
             "output format: auto (HDF5 for an output name ending in .h5 or .hdf5, else "
             "CSV), csv or hdf5")
      ->type_name("FORMAT")
      ->default_str("auto");
}

io::TrajectoryFormat resolve_format(io::TrajectoryFormat format, const std::string& path) {
  if (format != io::TrajectoryFormat::automatic) return format;
  auto ends_with = [&](const std::string& suffix) {
    if (path.size() < suffix.size()) return false;
    for (std::size_t k = 0; k < suffix.size(); ++k) {
      const char c = path[path.size() - suffix.size() + k];
      if (std::tolower(static_cast<unsigned char>(c)) != suffix[k]) return false;
    }
    return true;
  };
  return ends_with(".h5") || ends_with(".hdf5") ? io::TrajectoryFormat::hdf5
                                                : io::TrajectoryFormat::csv;
}

CLI::Option* add_quat_order_option(CLI::App& app, io::QuatOrder& order) {
  return add_choice_option(
             app, "--quat-order", order, kQuatOrders,
             "order of generic quaternion columns q0,q1,q2,q3 in CSV input: wxyz or xyzw "
             "(never guessed; columns qw,qx,qy,qz need no order)")
      ->type_name("ORDER");
}

}  // namespace cdmp::cli
