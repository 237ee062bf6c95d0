#include "common/cli.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <new>
#include <nlohmann/json.hpp>

#include "cdmp/detail/printable.hpp"
#include "cdmp/error.hpp"
#include "cdmp/io/file.hpp"
#include "cdmp/version.hpp"
#include "common/hdf5_deadline.hpp"
#include "common/output_safety.hpp"

namespace cdmp::cli {

namespace {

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
std::string command_line(int argc, const char* const* argv) {
  std::string out;
  for (int i = 0; i < argc; ++i) {
    std::string arg = argv[i];
    if (i == 0) arg = arg.substr(arg.find_last_of('/') + 1);
    if (i > 0) out += ' ';
    out += shell_quote(arg);
  }
  return out;
}

/// `message` on one line: line breaks (CLI11 uses some) become "; ", and any other control
/// character left (a file name, a value typed with one) is escaped (detail::escaped), so that
/// no message moves a terminal's cursor or sets its colours.
std::string one_line(std::string message) {
  while (!message.empty() && message.back() == '\n') message.pop_back();
  for (std::size_t pos = message.find('\n'); pos != std::string::npos;
       pos = message.find('\n', pos)) {
    message.replace(pos, 1, "; ");
  }
  return detail::escaped(message);
}

/// `line` (with its line end), formatted first and written to stderr with one write(2) (more
/// only after a partial write): two failing tools of a pipeline sharing stderr then never
/// interleave inside a line (issue 13, item 1).
void write_stderr_line(const std::string& line) {
  std::cerr.flush();  // anything the tool wrote before comes first
  const char* data = line.data();
  std::size_t left = line.size();
  while (left > 0) {
    const ssize_t written = ::write(STDERR_FILENO, data, left);
    if (written < 0) {
      if (errno == EINTR) continue;
      return;  // stderr itself is gone: there is nowhere left to say so
    }
    data += written;
    left -= static_cast<std::size_t>(written);
  }
}

void write_error_line(const std::string& tool, const std::string& message) {
  write_stderr_line(fmt::format("{}: error: {}\n", tool, one_line(message)));
}

/// The tool whose name the stdin notice gives (an io::StdinReadHook is a plain function).
std::string& stdin_notice_tool() {
  static std::string tool;
  return tool;
}

/// io's stdin hook: a tool about to read stdin from a terminal says so, once (issue 13, item
/// 10), so that a user who forgot the file name does not wait before a silent prompt.
void notice_terminal_stdin() {
  static bool said = false;
  if (said || ::isatty(STDIN_FILENO) != 1) return;
  said = true;
  const std::string& tool = stdin_notice_tool();
  write_stderr_line(fmt::format(
      "{}: note: reading standard input from the terminal: paste the data and end it with "
      "Ctrl-D, or give a file name (see '{} --help')\n",
      tool, tool));
}

void install_terminal_stdin_notice(const std::string& tool) {
  stdin_notice_tool() = tool;
  io::set_stdin_read_hook(&notice_terminal_stdin);
}

int report(const std::string& tool, int status, const std::string& message) {
  std::cout.flush();  // data before the diagnostic
  write_error_line(tool, message);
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
  write_error_line(tool, io::write_failure("<stdout>", err > 0 ? err : 0));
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

// A validator of one finite number above (`strict`) or at least 0, as CLI11's ranges take it.
CLI::Validator number_check(bool strict, const char* description) {
  const std::string wanted = strict ? "a finite number > 0" : "a finite number >= 0";
  return CLI::Validator(
      [strict, wanted](std::string& text) -> std::string {
        char* end = nullptr;
        errno = 0;
        const double value = std::strtod(text.c_str(), &end);
        const bool whole = !text.empty() && end == text.c_str() + text.size() && errno == 0;
        if (whole && std::isfinite(value) && (strict ? value > 0.0 : value >= 0.0)) return {};
        return fmt::format("expected {}, got '{}'", wanted, detail::printable(text));
      },
      description);
}

/// The descriptions of an option's validators other than its choices, as --help appends them to
/// the value name: "INT in [2 - 100000]" (CLI::Range), "POSITIVE", "NONNEGATIVE".
std::vector<std::string> checks_of(CLI::Option& option) {
  std::vector<std::string> out;
  for (int index = 0;; ++index) {
    CLI::Validator* validator = nullptr;
    try {
      validator = option.get_validator(index);
    } catch (const CLI::OptionNotFound&) {
      return out;
    }
    if (validator->get_name() == kChoicesValidator) continue;
    const std::string text = validator->get_description();
    if (!text.empty()) out.push_back(text);
  }
}

/// The names of the options `option` cannot go with ("--queries"), sorted.
std::vector<std::string> excludes_of(const CLI::Option& option) {
  std::vector<std::string> out;
  for (const CLI::Option* other : option.get_excludes()) out.push_back(other->get_name());
  std::sort(out.begin(), out.end());
  return out;
}

/// What options and positionals share: the value, what it may be, its default, the description.
nlohmann::json entry_json(CLI::Option& option) {
  const bool flag = option.get_items_expected_max() == 0;
  const std::string default_value = option.get_default_str();
  return {{"value", flag ? nlohmann::json(nullptr) : nlohmann::json(value_name(option))},
          {"choices", choices_of(option)},
          {"checks", checks_of(option)},
          {"default",
           flag || default_value.empty() ? nlohmann::json(nullptr) : nlohmann::json(default_value)},
          // --help marks such an option "NAME ..." (CLI11's Formatter::make_option_opts)
          {"repeatable", option.get_expected_max() >= CLI::detail::expected_max_vector_size},
          {"required", option.get_required()},
          {"excludes", excludes_of(option)},
          {"description", option.get_description()}};
}

nlohmann::json app_json(CLI::App& app) {
  nlohmann::json out{{"name", app.get_name()},
                     {"description", app.get_description()},
                     {"options", nlohmann::json::array()},
                     {"positionals", nlohmann::json::array()},
                     {"subcommands", nlohmann::json::array()}};
  for (CLI::Option* option : app.get_options()) {
    nlohmann::json entry = entry_json(*option);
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

const CLI::Validator kPositiveNumber = number_check(true, "POSITIVE");
const CLI::Validator kNonNegativeNumber = number_check(false, "NONNEGATIVE");

std::string options_json(CLI::App& app) { return app_json(app).dump(2) + "\n"; }

std::string version_text(const std::string& tool) {
  return fmt::format(
      "{} (cdmp) {}\nEigen {}.{}.{}, HDF5 {}, CLI11 {}, nlohmann-json {}.{}.{}, fmt {}.{}.{}", tool,
      kVersion, EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION, io::hdf5_version(),
      CLI11_VERSION, NLOHMANN_JSON_VERSION_MAJOR, NLOHMANN_JSON_VERSION_MINOR,
      NLOHMANN_JSON_VERSION_PATCH, FMT_VERSION / 10000, FMT_VERSION / 100 % 100, FMT_VERSION % 100);
}

int run_main(const std::string& tool, const std::string& description, int argc, char** argv,
             const std::function<void(CLI::App&, Invocation&)>& configure,
             const std::function<int(const Invocation&)>& run, int failure_status) {
  tune_allocator();
  install_hdf5_deadline(failure_status);
  install_interrupt_cleanup();
  install_terminal_stdin_notice(tool);
  std::signal(SIGPIPE, SIG_DFL);
  int status = kExitOk;
  bool reported = false;  // an error line is on stderr
  try {
    Invocation invocation = make_invocation(tool, argc, argv);
    CLI::App app(description, tool);
    bool no_provenance = false;
    add_common_options(app, tool, no_provenance);
    bool parsed = false;
    try {
      configure(app, invocation);
      parse_command_line(app, argc, argv);
      parsed = true;
    } catch (const OptionsJsonRequest&) {
      std::cout << options_json(app);
      return finish_stdout(tool, kExitOk, failure_status, false);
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

Invocation make_invocation(const std::string& tool, int argc, const char* const* argv,
                           bool provenance) {
  return Invocation{tool, command_line(argc, argv), provenance};
}

void add_common_options(CLI::App& app, const std::string& tool, bool& no_provenance) {
  app.set_version_flag("--version", [tool] { return version_text(tool); });
  app.footer(
      fmt::format("The manual: man {} (the method, every option, examples); the file\n"
                  "formats: man 5 cdmp-formats.",
                  tool));
  app.add_flag("--no-provenance", no_provenance,
               "write outputs without the tool, version and command line that made them");
}

void parse_command_line(CLI::App& app, int argc, const char* const* argv) {
  if (app.parsed()) return;
  if (argc == 2 && std::strcmp(argv[1], "--cdmp-options-json") == 0) throw OptionsJsonRequest{};
  app.parse(argc, argv);
}

Streams standard_streams(const Invocation& invocation) {
  return Streams{std::cout, std::cerr, invocation, ::isatty(STDERR_FILENO) == 1};
}

Progress Streams::progress(std::string what, std::size_t total, bool wanted) const {
  return Progress(err, wanted && err_is_terminal, invocation.tool, std::move(what), total);
}

std::vector<std::string> provenance_lines(const Invocation& inv) {
  if (!inv.provenance) return {};
  return {fmt::format("{} {}", inv.tool, kVersion), fmt::format("command: {}", inv.command_line)};
}

Progress::Progress(std::ostream& out, bool enabled, std::string tool, std::string what,
                   std::size_t total)
    : out_(&out),
      enabled_(enabled && total != 1),  // 0: a total not known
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
  if (drawn_ && (total_ == 0 || done < total_) && now - last_ < kRedrawSeconds) return;
  last_ = now;
  drawn_ = true;
  const std::string of = total_ == 0 ? std::string() : fmt::format("/{}", total_);
  *out_ << fmt::format("\r{}: {} {}{}\033[K", tool_, what_, done, of) << std::flush;
}

void add_align_options(CLI::App& app, TimeAlignment& align, double& scale,
                       const std::string& what) {
  add_choice_option<TimeAlignment>(
      app, "--align", align, {{"none", TimeAlignment::none}, {"dtw", TimeAlignment::dtw}},
      "Align " + what +
          " by dynamic time warping (Sakoe and Chiba 1978, slope constraint P = 1) on the "
          "rotation angle (Eq. 9) plus the position distance over --align-scale; none: do not");
  add_align_scale_option(app, scale, "With --align dtw");
}

CLI::Option* add_align_scale_option(CLI::App& app, double& scale, const std::string& used) {
  return add_number_option(app, "--align-scale", scale,
                           used +
                               ": the length (m) that counts as much as 1 rad of rotation in the "
                               "distance of the dynamic time warping",
                           "LENGTH", cli::kPositiveNumber);
}

CLI::Option* add_output_option(CLI::App& app, std::string& path, const std::string& what) {
  if (path.empty()) path = "-";
  return app.add_option("-o,--output", path, what + " ('-' is stdout)")
      ->type_name("FILE")
      ->capture_default_str();
}

namespace {
// Names of choices, in the order help and errors list them.
// The --format choices: auto, then every layout of io's dispatch table that is written, by name
// (sorted), so that a new layout is a choice without a change here.
std::vector<std::pair<std::string, io::TrajectoryFormat>> format_choices() {
  std::vector<std::pair<std::string, io::TrajectoryFormat>> layouts;
  for (const io::TrajectoryLayout& layout : io::trajectory_layouts()) {
    if (layout.to_bytes != nullptr) layouts.emplace_back(layout.name, layout.format);  // written
  }
  std::sort(layouts.begin(), layouts.end());
  layouts.insert(layouts.begin(), {"auto", io::TrajectoryFormat::automatic});
  return layouts;
}
const std::vector<std::pair<std::string, io::QuatOrder>> kQuatOrders = {
    {"wxyz", io::QuatOrder::wxyz}, {"xyzw", io::QuatOrder::xyzw}};
}  // namespace

CLI::Option* add_format_option(CLI::App& app, io::TrajectoryFormat& format) {
  const auto choices = format_choices();
  std::string names;  // "csv or hdf5"
  for (std::size_t i = 1; i < choices.size(); ++i) {
    names += (i == 1 ? "" : i + 1 == choices.size() ? " or " : ", ") + choices[i].first;
  }
  return add_choice_option(
             app, "--format", format, choices,
             "output format: auto (HDF5 for an output name ending in .h5 or .hdf5, else "
             "CSV), " +
                 names)
      ->type_name("FORMAT")
      ->default_str("auto");
}

CLI::Option* add_quat_order_option(CLI::App& app, io::QuatOrder& order, const std::string& also) {
  std::string description =
      "order of generic quaternion columns q0,q1,q2,q3 in CSV input: wxyz or xyzw (never "
      "guessed; columns qw,qx,qy,qz need no order)";
  if (!also.empty()) description += "; also the order of " + also;
  CLI::Option* option =
      add_choice_option(app, "--quat-order", order, kQuatOrders, description)->type_name("ORDER");
  // Unstated by default: --help shows it as "none" (generic columns are then refused).
  if (order == io::QuatOrder::unstated) option->default_str("none");
  return option;
}

CLI::Option* add_output_quat_order_option(CLI::App& app, io::QuatOrder& order,
                                          const std::string& what) {
  return add_choice_option(app, "--quat-order", order, kQuatOrders,
                           "quaternion order of " + what + ": wxyz or xyzw")
      ->type_name("ORDER");
}

}  // namespace cdmp::cli
