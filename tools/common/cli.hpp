// The code every tool shares: running a main with one error policy, `-` for stdin/stdout,
// atomic output files, provenance, and the options that mean the same in every tool.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "cdmp/alignment.hpp"
#include "cdmp/io/file.hpp"
#include "cdmp/io/trajectory_io.hpp"

namespace cdmp::cli {

/// Exit statuses (README "Conventions"): 0 success, 1 the work failed, 2 usage error.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

/// What a tool's run() may want to know about its own invocation.
struct Invocation {
  std::string tool;          ///< "cdmp-fit"
  std::string command_line;  ///< the whole command line, shell-quoted where needed
  bool provenance = true;    ///< false after --no-provenance: outputs carry no tool/command line
};

/// The invocation run_main makes: `tool`, the command line of argv (its argv[0] reduced to the
/// file name, arguments shell-quoted where needed) and `provenance`.
Invocation make_invocation(const std::string& tool, int argc, const char* const* argv,
                           bool provenance = true);

class Progress;

/// What a tool's run() writes to besides its files: `out` for data meant for stdout (a summary,
/// quat-diff's), `err` for diagnostics that are not errors (a bandwidth, residuals), and the
/// invocation for provenance. Outputs named "-" go to the process's stdout through
/// io::AtomicOutput, which flushes std::cout first. run_main gives std::cout and std::cerr; a
/// test may give string streams.
struct Streams {
  std::ostream& out;
  std::ostream& err;
  Invocation invocation;
  bool err_is_terminal = false;  ///< progress is drawn on `err` only when it is a terminal

  /// Progress of `total` items called `what` on `err`, shown when err_is_terminal and `wanted`.
  Progress progress(std::string what, std::size_t total, bool wanted = true) const;
};

/// Thrown by parse_command_line when the command line is `tool --cdmp-options-json`: run_main
/// then prints the option table (options_json) instead of running the tool.
struct OptionsJsonRequest {};

/// Parses argv with `app`, into which the tool put its options: the one place a tool's parse()
/// hands the command line to CLI11. Throws CLI::ParseError (--help and --version too, with exit
/// code 0) and OptionsJsonRequest; does nothing when `app` has parsed already.
void parse_command_line(CLI::App& app, int argc, const char* const* argv);

/// The options every tool has, added by run_main before the tool's own: --version (the text of
/// version_text) and --no-provenance (sets `no_provenance`).
void add_common_options(CLI::App& app, const std::string& tool, bool& no_provenance);

/// The provenance comment lines of a CSV or HDF5 output: "<tool> <version>" and "command: <command
/// line>"; none after --no-provenance.
std::vector<std::string> provenance_lines(const Invocation& inv);

/// Run a tool: build the CLI11 app with `configure` (which may parse it too, through
/// parse_command_line), parse, then call `run`, which returns the exit status. Adds --version and
/// --no-provenance. Maps errors to one line on stderr and a status: CLI11 parse errors and
/// cdmp::UsageError give 2, cdmp::Error gives `failure_status` (1; quat-diff uses 2 for trouble,
/// like diff), anything else 1. --help goes to stdout, exit 0. Checks that stdout was written and
/// closed without error (a failure is an error with `failure_status`); stdout is closed when it
/// returns, so call it once, from main. Restores SIGPIPE's default so that `tool | head` ends
/// quietly. Invocation::command_line starts with the file name of argv[0] (not the folder it ran
/// from), so provenance does not name the machine. `tool --cdmp-options-json` (the only argument;
/// not in --help) prints the configured app as JSON (options_json) and exits 0:
/// scripts/gen-completions.py makes the shell completions and scripts/gen-man-options.py the man
/// pages' OPTIONS sections from it, so they follow the tools' own option tables.
int run_main(const std::string& tool, const std::string& description, int argc, char** argv,
             const std::function<void(CLI::App&, Invocation&)>& configure,
             const std::function<int(const Invocation&)>& run, int failure_status = kExitFailure);

/// std::cout and std::cerr as a tool's Streams, with `invocation`; err_is_terminal from isatty.
Streams standard_streams(const Invocation& invocation);

/// Tunes glibc's allocator for what the tools do: read a file, build large arrays once, write,
/// exit. Requests up to 32 MB come from the heap (not a mapping each), freed memory is kept for
/// reuse, and the heap is grown once by 1 GB of address space (not memory: pages are only
/// backed when touched) that is marked for transparent huge pages
/// (madvise MADV_HUGEPAGE). On a virtual machine the first touch of every 4 KiB page is an
/// expensive fault (bench/README.md has the cost): a 2 MiB page takes one fault
/// instead of 512. Called by run_main before anything else. Does nothing, and returns false, when
/// the environment has CDMP_HUGEPAGES=0 (the baseline of scripts/bench.sh), without glibc, or
/// under a sanitizer (which has its own allocator); returns true when the region was marked.
bool tune_allocator();

/// The options, positionals and subcommands of a configured app as JSON (one object: name,
/// description, options [{short, long, value, choices, checks, default, repeatable, required,
/// excludes, description}], positionals [{name, and the same from value on}], subcommands [same
/// shape]). `value` is the option's value name ("FILE") or null for a flag; `choices` the names of
/// an add_choice_option, else empty; `checks` the descriptions of its other validators as --help
/// shows them ("INT in [2 - 100000]", "POSITIVE"); `default` the default --help shows ("50"), or
/// null; `repeatable` whether it may be given several times; `excludes` the options it cannot go
/// with ("--queries"). scripts/gen-completions.py makes the completions from it and
/// scripts/gen-man-options.py the OPTIONS sections of the man pages.
std::string options_json(CLI::App& app);

/// Name of the validator add_choice_option attaches; options_json reads the choices from it.
inline constexpr const char* kChoicesValidator = "cdmp-choices";

/// cli::kPositiveNumber and cli::kNonNegativeNumber with a message that says what is wanted
/// ("--dt: expected a finite number > 0, got '0'"; CLI11's said "Value 0 not in range 0.000000
/// to " and the 309 digits of the largest double). Their descriptions are CLI11's, "POSITIVE"
/// and "NONNEGATIVE", so --help, the man pages and the completions stay as they are.
extern const CLI::Validator kPositiveNumber;
extern const CLI::Validator kNonNegativeNumber;

/// The text of --version: the project version and the versions of the libraries it uses.
std::string version_text(const std::string& tool);

/// Progress of long batch work (many queries, many demos) on one line of stderr, redrawn in place
/// ("lwr-generalize: query 12/40"), at most every 0.1 s, and cleared when destroyed. Shown only
/// when enabled and there are at least two items, or a total of 0: not known ahead (a CSV read
/// as it streams: "cdmp-fit: demo 12"); Progress::on_stderr enables it only when stderr is a
/// terminal, so logs and pipes never get it.
class Progress {
 public:
  Progress(std::ostream& out, bool enabled, std::string tool, std::string what, std::size_t total);
  /// On std::cerr, enabled when stderr is a terminal and `wanted` (e.g. not --quiet).
  static Progress on_stderr(std::string tool, std::string what, std::size_t total,
                            bool wanted = true);
  ~Progress();
  Progress(Progress&& other) noexcept;
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  Progress& operator=(Progress&&) = delete;

  /// `done` items of `total` are finished.
  void update(std::size_t done);

 private:
  std::ostream* out_;
  bool enabled_;
  std::string tool_, what_;
  std::size_t total_;
  double last_ = -1.0;  // seconds (steady clock) of the last redraw
  bool drawn_ = false;
};

/// One tool, as tools/<tool>/<tool_name>.hpp declares it (kTool): its name ("cdmp-fit"), its
/// --help description, `parse` (its option table into the app, CLI11's parse, the usage checks
/// that come before any work), `run` (the work, with its Streams) and the status of a cdmp::Error.
template <typename Args>
struct Tool {
  const char* name;
  const char* description;
  Args (*parse)(CLI::App& app, int argc, const char* const* argv);
  int (*run)(const Args& args, Streams& streams);
  int failure_status = kExitFailure;

  /// `parse` with an app of its own made as run_main makes it (description, --version,
  /// --no-provenance), for tests and other in-process callers. --no-provenance is accepted and
  /// has no effect here: provenance is the caller's Invocation's.
  Args parse_alone(int argc, const char* const* argv) const {
    CLI::App app(description, name);
    bool no_provenance = false;
    add_common_options(app, name, no_provenance);
    return parse(app, argc, argv);
  }
};

/// run_main for a Tool, with std::cout, std::cerr and the invocation as its Streams: what each
/// tools/<tool>/main.cpp calls.
template <typename Args>
int run_main(const Tool<Args>& tool, int argc, char** argv) {
  std::unique_ptr<Args> args;
  return run_main(
      tool.name, tool.description, argc, argv,
      [&](CLI::App& app, Invocation&) {
        args = std::make_unique<Args>(tool.parse(app, argc, argv));
      },
      [&](const Invocation& invocation) {
        Streams streams = standard_streams(invocation);
        return tool.run(*args, streams);
      },
      tool.failure_status);
}

// Options shared by several tools, spelled and meaning the same in each.

/// An option `name` whose value is one of `choices` (its name on the command line, the value it
/// sets): help shows the names, and another value is a usage error that lists them. The choice
/// `value` holds when the option is declared is its default, shown by --help (none when `value`
/// holds none of them, as --quat-order's "unstated").
template <typename Value>
CLI::Option* add_choice_option(CLI::App& app, const std::string& name, Value& value,
                               std::vector<std::pair<std::string, Value>> choices,
                               const std::string& description) {
  std::vector<std::string> names;
  std::string current;
  for (const auto& choice : choices) {
    names.push_back(choice.first);
    if (current.empty() && choice.second == value) current = choice.first;
  }
  return app
      .add_option_function<std::string>(
          name,
          [&value, choices](const std::string& given) {
            for (const auto& choice : choices) {
              if (given == choice.first) value = choice.second;
            }
          },
          description)
      ->check(CLI::IsMember(names).name(kChoicesValidator))
      ->default_str(current);
}

/// An option `name` whose value is a number, shown as `type` in --help ("RAD"), with its default
/// shown and checked by `check` (cli::kNonNegativeNumber, CLI::Range(1, 64), ...).
template <typename Number>
CLI::Option* add_number_option(CLI::App& app, const std::string& name, Number& value,
                               const std::string& description, const std::string& type,
                               const CLI::Validator& check) {
  return app.add_option(name, value, description)
      ->type_name(type)
      ->capture_default_str()
      ->check(check);
}

/// --align none|dtw (`what` completes "Align ... by dynamic time warping") and
/// add_align_scale_option.
void add_align_options(CLI::App& app, TimeAlignment& align, double& scale, const std::string& what);

/// --align-scale LENGTH: the length (m) that counts as much as 1 rad of rotation in the distance
/// of dynamic time warping (cdmp/alignment.hpp), > 0; `used` says where it applies.
CLI::Option* add_align_scale_option(CLI::App& app, double& scale, const std::string& used);

/// -o/--output FILE, default "-" (stdout).
CLI::Option* add_output_option(CLI::App& app, std::string& path, const std::string& what);

/// --format auto|csv|hdf5 for output trajectories. `auto` picks HDF5 for an output name ending
/// in .h5/.hdf5, else CSV (stdout included).
CLI::Option* add_format_option(CLI::App& app, io::TrajectoryFormat& format);

/// --quat-order wxyz|xyzw: quaternion component order of CSV input (never guessed), and, when
/// `also` is not empty, of what it names ("the --trajectory output").
CLI::Option* add_quat_order_option(CLI::App& app, io::QuatOrder& order,
                                   const std::string& also = "");

/// --quat-order wxyz|xyzw for a tool that writes quaternions but reads none from trajectory
/// files: the order of `what` ("the output and of --goal-orientation"); the default is the
/// value `order` holds (wxyz).
CLI::Option* add_output_quat_order_option(CLI::App& app, io::QuatOrder& order,
                                          const std::string& what);

}  // namespace cdmp::cli
