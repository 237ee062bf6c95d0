// The shared CLI layer: run_main's error policy and stdout checks (run in a forked child, since
// run_main closes stdout), atomic output files, read_all and the shared options.
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cdmp/detail/printable.hpp"
#include "cdmp/error.hpp"
#include "cdmp/version.hpp"
#include "common/cli.hpp"
#include "common/numbers.hpp"
#include "common/output_safety.hpp"
#include "common/sanitizers.hpp"
#include "scratch.hpp"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using Catch::Matchers::EndsWith;
using Catch::Matchers::Equals;
using Catch::Matchers::StartsWith;
using cdmp::cli::Invocation;
using cdmp_test::Scratch;
using cdmp_test::slurp;

namespace {

struct Outcome {
  int status = -1;  // exit status, or -signal when killed
  std::string out;
  std::string err;
};

using Configure = std::function<void(CLI::App&, Invocation&)>;
using Run = std::function<int(const Invocation&)>;

/// run_main("tool", ...) in a child process with stdout and stderr captured in files (or stdout
/// sent to `stdout_path`), as a tool's main would run it.
Outcome run_tool(const std::vector<std::string>& args, const Configure& configure, const Run& run,
                 int failure_status = cdmp::cli::kExitFailure, const std::string& stdout_path = "",
                 const std::string& stdin_path = "/dev/null", bool ignore_sigpipe = false) {
  Scratch scratch;
  const fs::path out_path = stdout_path.empty() ? scratch.dir / "out" : fs::path(stdout_path);
  const fs::path err_path = scratch.dir / "err";
  std::cout.flush();
  std::fflush(nullptr);  // nothing of the parent's buffers may reach the child's files
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const int in = ::open(stdin_path.c_str(), O_RDONLY);
    const int out = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (in < 0 || out < 0 || err < 0) ::_exit(99);
    ::dup2(in, 0);
    ::dup2(out, 1);
    ::dup2(err, 2);
    if (ignore_sigpipe) std::signal(SIGPIPE, SIG_IGN);
    std::vector<std::string> argv_text = {"/some/folder/tool"};
    argv_text.insert(argv_text.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& arg : argv_text) argv.push_back(arg.data());
    argv.push_back(nullptr);
    const int status =
        cdmp::cli::run_main("tool", "A tool for tests.", static_cast<int>(argv_text.size()),
                            argv.data(), configure, run, failure_status);
    std::cerr.flush();
    ::_exit(status);
  }
  int wait_status = 0;
  REQUIRE(::waitpid(pid, &wait_status, 0) == pid);
  Outcome outcome;
  outcome.status = WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : -WTERMSIG(wait_status);
  if (stdout_path.empty()) outcome.out = slurp(out_path);
  outcome.err = slurp(err_path);
  return outcome;
}

const Configure kNoOptions = [](CLI::App&, Invocation&) {};

Run throwing(std::function<void()> thrower) {
  return [thrower](const Invocation&) {
    std::cout << "partial data\n";
    thrower();
    return 0;
  };
}

}  // namespace

TEST_CASE("run_main: --help and --version go to stdout with status 0", "[cli]") {
  const Outcome help = run_tool({"--help"}, kNoOptions, [](const Invocation&) { return 7; });
  CHECK(help.status == 0);
  CHECK_THAT(help.out,
             Contains("A tool for tests.") && Contains("--no-provenance") && Contains("--version"));
  CHECK(help.err.empty());

  const Outcome version = run_tool({"--version"}, kNoOptions, [](const Invocation&) { return 7; });
  CHECK(version.status == 0);
  CHECK_THAT(version.out, StartsWith(std::string("tool (cdmp) ") + cdmp::kVersion + "\nEigen 3."));
  CHECK_THAT(version.out, Contains(", HDF5 1.") && Contains(", CLI11 2.") &&
                              Contains(", nlohmann-json 3.") && Contains(", fmt "));
  CHECK(std::count(version.out.begin(), version.out.end(), '\n') == 2);
  CHECK(version.err.empty());
}

TEST_CASE("run_main: usage errors are one line and status 2", "[cli]") {
  const Outcome unknown = run_tool({"--bogus"}, kNoOptions, [](const Invocation&) { return 0; });
  CHECK(unknown.status == 2);
  CHECK_THAT(unknown.err, StartsWith("tool: error: ") && Contains("--bogus") &&
                              EndsWith("; see 'tool --help'\n"));
  CHECK(std::count(unknown.err.begin(), unknown.err.end(), '\n') == 1);

  const Outcome thrown =
      run_tool({}, kNoOptions, throwing([] { throw cdmp::UsageError("--query has 2 values"); }));
  CHECK(thrown.status == 2);
  CHECK(thrown.err == "tool: error: --query has 2 values; see 'tool --help'\n");
  CHECK(thrown.out == "partial data\n");  // flushed before the diagnostic

  int value = 0;
  const Configure required = [&value](CLI::App& app, Invocation&) {
    app.add_option("--count", value, "how many")->required();
  };
  const Outcome missing = run_tool({}, required, [](const Invocation&) { return 0; });
  CHECK(missing.status == 2);
  CHECK_THAT(missing.err, Equals("tool: error: --count is required; see 'tool --help'\n"));
}

TEST_CASE("run_main: data errors give the failure status", "[cli]") {
  const Run data_error =
      throwing([] { throw cdmp::DataError("demo.csv:17", "quaternion norm 0.62 is not 1"); });
  const Outcome one = run_tool({}, kNoOptions, data_error);
  CHECK(one.status == 1);
  CHECK(one.err == "tool: error: demo.csv:17: quaternion norm 0.62 is not 1\n");
  const Outcome two = run_tool({}, kNoOptions, data_error, 2);  // quat-diff: 2 is trouble
  CHECK(two.status == 2);
  const Outcome other =
      run_tool({}, kNoOptions, throwing([] { throw std::runtime_error("boom"); }));
  CHECK(other.status == 1);
  CHECK(other.err == "tool: error: boom\n");
  const Outcome returned = run_tool({}, kNoOptions, [](const Invocation&) { return 1; });
  CHECK(returned.status == 1);
  CHECK(returned.err.empty());
}

TEST_CASE("run_main: invocation, provenance and quoting", "[cli]") {
  const Run print = [](const Invocation& invocation) {
    std::cout << invocation.tool << "|" << invocation.provenance << "|" << invocation.command_line;
    return 0;
  };
  std::vector<std::string> positional;
  const Configure take_all = [&positional](CLI::App& app, Invocation&) {
    app.add_option("args", positional);
  };
  const Outcome plain = run_tool({"a.csv", "x=1,y/2"}, take_all, print);
  CHECK(plain.status == 0);
  CHECK(plain.out == "tool|1|tool a.csv x=1,y/2");
  const Outcome quoted =
      run_tool({"--no-provenance", "--", "a b", "it's", "", "$HOME"}, take_all, print);
  CHECK(quoted.status == 0);
  CHECK(quoted.out == "tool|0|tool --no-provenance -- 'a b' 'it'\\''s' '' '$HOME'");
}

TEST_CASE("run_main: a failed write of stdout is an error", "[cli]") {
  const Run hello = [](const Invocation&) {
    std::cout << "hello\n";
    return 0;
  };
  const Outcome full = run_tool({}, kNoOptions, hello, 1, "/dev/full");
  CHECK(full.status == 1);
  CHECK(full.err == "tool: error: cannot write <stdout>: No space left on device\n");
  const Outcome trouble = run_tool({}, kNoOptions, hello, 2, "/dev/full");
  CHECK(trouble.status == 2);
}

TEST_CASE("AtomicOutput keeps the reason of a failed write, one line from run_main", "[cli]") {
  const Run big = [](const Invocation&) {
    cdmp::io::write_file_atomically("-", std::string(1 << 20, 'x'));  // more than any buffer
    return 0;
  };
  const Outcome full = run_tool({}, kNoOptions, big, 1, "/dev/full");
  CHECK(full.status == 1);
  CHECK(full.err == "tool: error: cannot write <stdout>: No space left on device\n");

  // A FIFO whose reader went away: EPIPE (SIGPIPE ignored here, as a tool's caller may).
  Scratch scratch;
  const std::string fifo = (scratch.dir / "pipe").string();
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  REQUIRE(reader >= 0);
  const auto old_handler = std::signal(SIGPIPE, SIG_IGN);
  {
    cdmp::io::AtomicOutput output(fifo);
    ::close(reader);
    output.stream() << std::string(1 << 17, 'y');
    CHECK_THROWS_WITH(output.commit(), Equals("cannot write " + fifo + ": Broken pipe"));
  }
  std::signal(SIGPIPE, old_handler);
  CHECK(scratch.entries() == std::vector<std::string>{"pipe"});
}

TEST_CASE("run_main: a closed pipe ends the tool quietly by SIGPIPE", "[cli]") {
  int fds[2];
  REQUIRE(::pipe(fds) == 0);
  ::close(fds[0]);  // nobody reads
  const std::string write_end = "/dev/fd/" + std::to_string(fds[1]);
  const Run lots = [](const Invocation&) {
    const std::string line(1000, 'x');
    for (int k = 0; k < 1000; ++k) std::cout << line << '\n';
    return 0;
  };
  const Outcome outcome = run_tool({}, kNoOptions, lots, 1, write_end, "/dev/null", true);
  ::close(fds[1]);
  CHECK(outcome.status == -SIGPIPE);
  CHECK(outcome.err.empty());
}

TEST_CASE("shared options: --format, --quat-order, -o", "[cli]") {
  using cdmp::io::QuatOrder;
  using cdmp::io::TrajectoryFormat;
  auto parse = [](std::vector<std::string> args, TrajectoryFormat& format, QuatOrder& order,
                  std::string& output) {
    CLI::App app("test");
    cdmp::cli::add_format_option(app, format);
    cdmp::cli::add_quat_order_option(app, order);
    cdmp::cli::add_output_option(app, output, "the output");
    std::reverse(args.begin(), args.end());
    app.parse(args);
  };
  TrajectoryFormat format = TrajectoryFormat::automatic;
  QuatOrder order = QuatOrder::unstated;
  std::string output;
  parse({}, format, order, output);
  CHECK(format == TrajectoryFormat::automatic);
  CHECK(order == QuatOrder::unstated);
  CHECK(output == "-");
  parse({"--format", "hdf5", "--quat-order", "xyzw", "-o", "x.h5"}, format, order, output);
  CHECK(format == TrajectoryFormat::hdf5);
  CHECK(order == QuatOrder::xyzw);
  CHECK(output == "x.h5");
  parse({"--format=csv", "--quat-order=wxyz"}, format, order, output);
  CHECK(format == TrajectoryFormat::csv);
  CHECK(order == QuatOrder::wxyz);
  try {
    parse({"--format", "xml"}, format, order, output);
    FAIL("--format xml was accepted");
  } catch (const CLI::ValidationError& e) {
    CHECK_THAT(e.what(),
               Contains("xml") && Contains("auto") && Contains("csv") && Contains("hdf5"));
  }
  CHECK_THROWS_AS(parse({"--quat-order", "zyxw"}, format, order, output), CLI::ValidationError);

  using cdmp::io::resolve_format;
  CHECK(resolve_format(TrajectoryFormat::automatic, "db.h5") == TrajectoryFormat::hdf5);
  CHECK(resolve_format(TrajectoryFormat::automatic, "out/DB.HDF5") == TrajectoryFormat::hdf5);
  CHECK(resolve_format(TrajectoryFormat::automatic, "db.csv") == TrajectoryFormat::csv);
  CHECK(resolve_format(TrajectoryFormat::automatic, "-") == TrajectoryFormat::csv);
  CHECK(resolve_format(TrajectoryFormat::automatic, "h5") == TrajectoryFormat::csv);
  CHECK(resolve_format(TrajectoryFormat::csv, "db.h5") == TrajectoryFormat::csv);
  CHECK(resolve_format(TrajectoryFormat::hdf5, "-") == TrajectoryFormat::hdf5);
}

TEST_CASE("AtomicOutput: commit replaces the target, leaves no temporary", "[cli]") {
  Scratch scratch;
  const std::string target = (scratch.dir / "out.csv").string();
  { std::ofstream(target) << "old\n"; }
  const mode_t old_mask = ::umask(022);
  {
    cdmp::io::AtomicOutput output(target);
    output.stream() << "new\n";
    CHECK(slurp(target) == "old\n");  // nothing visible before commit
    CHECK(scratch.entries().size() == 2);
    output.commit();
  }
  ::umask(old_mask);
  CHECK(slurp(target) == "new\n");
  CHECK(scratch.entries() == std::vector<std::string>{"out.csv"});
  struct stat info {};
  REQUIRE(::stat(target.c_str(), &info) == 0);
  CHECK((info.st_mode & 0777) == 0644);  // 0666 & ~022, not mkstemp's 0600

  cdmp::io::write_file_atomically(target, std::string("a\0b", 3));
  CHECK(slurp(target) == std::string("a\0b", 3));
  CHECK(scratch.entries() == std::vector<std::string>{"out.csv"});
}

TEST_CASE("AtomicOutput: without commit or on failure the old file stays", "[cli]") {
  Scratch scratch;
  const std::string target = (scratch.dir / "out.csv").string();
  { std::ofstream(target) << "old\n"; }
  try {
    cdmp::io::AtomicOutput output(target);
    output.stream() << "half";
    throw cdmp::DataError("in.csv:3", "bad");  // an error before commit
  } catch (const cdmp::DataError&) {
  }
  CHECK(slurp(target) == "old\n");
  CHECK(scratch.entries() == std::vector<std::string>{"out.csv"});
  {
    cdmp::io::AtomicOutput output(target);
    output.stream() << "broken";
    output.stream().setstate(std::ios::badbit);  // as a failed write leaves it
    CHECK_THROWS_AS(output.commit(), cdmp::IoError);
  }
  CHECK(slurp(target) == "old\n");
  CHECK(scratch.entries() == std::vector<std::string>{"out.csv"});
  CHECK_THROWS_WITH(cdmp::io::AtomicOutput((scratch.dir / "no/such/out.csv").string()),
                    StartsWith("cannot create ") && Contains("No such file or directory"));
}

TEST_CASE("remove_temporary_files_from_signal removes the live temporaries only", "[cli]") {
  Scratch scratch;
  const std::string kept = (scratch.dir / "kept.csv").string();
  const std::string open = (scratch.dir / "open.csv").string();
  { std::ofstream(open) << "old\n"; }
  cdmp::io::write_file_atomically(kept, "done\n");  // committed: its slot is free again
  {
    cdmp::io::AtomicOutput output(open);
    output.stream() << "half";
    output.stream().flush();
    REQUIRE(scratch.entries().size() == 3);  // kept.csv, open.csv and the temporary
    cdmp::io::remove_temporary_files_from_signal();
    CHECK(scratch.entries() == std::vector<std::string>{"kept.csv", "open.csv"});
  }  // its destructor finds the file gone, and frees the slot
  CHECK(slurp(open) == "old\n");
  CHECK(slurp(kept) == "done\n");
  // Every slot is free again: more outputs than there are slots, one after the other, all work.
  for (int k = 0; k < 40; ++k) cdmp::io::write_file_atomically(kept, std::to_string(k));
  CHECK(slurp(kept) == "39");
  cdmp::io::remove_temporary_files_from_signal();  // nothing live: removes nothing
  CHECK(scratch.entries() == std::vector<std::string>{"kept.csv", "open.csv"});
}

TEST_CASE("check_outputs: an output that is an input or another output is refused", "[cli]") {
  using cdmp::cli::check_outputs;
  Scratch scratch;
  const std::string in = (scratch.dir / "in.csv").string();
  { std::ofstream(in) << "data\n"; }
  const std::string hard = (scratch.dir / "hard.csv").string();
  const std::string soft = (scratch.dir / "soft.csv").string();
  REQUIRE(::link(in.c_str(), hard.c_str()) == 0);
  REQUIRE(::symlink("in.csv", soft.c_str()) == 0);
  const std::string dotted = (scratch.dir / "." / "in.csv").string();
  const std::string fresh = (scratch.dir / "new.json").string();
  const std::string fresh_dotted = (scratch.dir / "." / "new.json").string();

  CHECK_THROWS_WITH(
      check_outputs({{"", in}}, {{"-o", in}}),
      "output '" + in + "' (-o) is the input '" + in + "'; choose another output name");
  for (const std::string& other : {dotted, hard, soft}) {
    INFO(other);
    CHECK_THROWS_AS(check_outputs({{"", in}}, {{"-o", other}}), cdmp::UsageError);
    CHECK_THROWS_AS(check_outputs({{"--queries", other}}, {{"-o", "-"}, {"--trajectory", in}}),
                    cdmp::UsageError);
  }
  CHECK_THROWS_WITH(
      check_outputs({{"A", soft}}, {{"--per-sample", hard}}),
      Contains("output '" + hard + "' (--per-sample) is the input '" + soft + "' (A)"));
  // Two outputs, neither existing yet, that are one entry of one folder.
  CHECK_THROWS_WITH(
      check_outputs({}, {{"-o", fresh}, {"--query-table", fresh_dotted}}),
      Contains("output '" + fresh_dotted + "' (--query-table) is the output '" + fresh + "' (-o)"));
  CHECK(scratch.entries().size() == 3);  // nothing was created

  // Allowed: "-" and options not given, distinct files, a new file, devices written in place.
  CHECK_NOTHROW(check_outputs({{"", "-"}, {"--queries", ""}}, {{"-o", "-"}, {"--trajectory", ""}}));
  CHECK_NOTHROW(check_outputs({{"", in}}, {{"-o", fresh}, {"--residuals-file", "-"}}));
  CHECK_NOTHROW(check_outputs({{"", in}}, {{"-o", "/dev/null"}, {"--trajectory", "/dev/null"}}));
  CHECK_NOTHROW(check_outputs({{"", in}, {"--queries", in}}, {}));  // one file read twice
}

TEST_CASE("AtomicOutput writes a FIFO in place instead of renaming over it", "[cli]") {
  Scratch scratch;
  const std::string fifo = (scratch.dir / "pipe").string();
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);  // so that opening to write
  REQUIRE(reader >= 0);                                            // does not block
  cdmp::io::write_file_atomically(fifo, "through the pipe\n");
  char buffer[64] = {};
  const ssize_t got = ::read(reader, buffer, sizeof buffer);
  ::close(reader);
  CHECK(std::string(buffer, got > 0 ? static_cast<std::size_t>(got) : 0) == "through the pipe\n");
  struct stat info {};
  REQUIRE(::stat(fifo.c_str(), &info) == 0);
  CHECK(S_ISFIFO(info.st_mode));
  CHECK(scratch.entries() == std::vector<std::string>{"pipe"});
}

TEST_CASE("read_all reads files and stdin whole, binary-safe", "[cli]") {
  Scratch scratch;
  const fs::path path = scratch.dir / "in.bin";
  std::string bytes;
  for (int k = 0; k < 200000; ++k) bytes += static_cast<char>(k % 256);  // NULs included
  { std::ofstream(path, std::ios::binary) << bytes; }
  CHECK(cdmp::io::read_all(path.string()) == bytes);
  CHECK_THROWS_WITH(cdmp::io::read_all((scratch.dir / "missing").string()),
                    StartsWith("cannot open ") && EndsWith("No such file or directory"));
  CHECK_THROWS_AS(cdmp::io::read_all(scratch.dir.string()), cdmp::IoError);  // a folder

  const Run echo_size = [](const Invocation&) {
    std::cout << cdmp::io::read_all("-").size();
    return 0;
  };
  const Outcome from_stdin = run_tool({}, kNoOptions, echo_size, 1, "", path.string());
  CHECK(from_stdin.out == std::to_string(bytes.size()));

  // Through a pipe: no size known in advance, many reads of at most 64 KiB.
  const fs::path fifo = scratch.dir / "fifo";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  // The writer is a process, not a thread: run_tool forks, and a child forked while another
  // thread holds the allocator's lock (ASan's) waits for it forever.
  const pid_t writer = ::fork();
  REQUIRE(writer >= 0);
  if (writer == 0) {
    const int fd = ::open(fifo.c_str(), O_WRONLY);
    std::size_t done = 0;
    while (fd >= 0 && done < bytes.size()) {
      const ssize_t got = ::write(fd, bytes.data() + done, bytes.size() - done);
      if (got <= 0) break;
      done += static_cast<std::size_t>(got);
    }
    ::_exit(done == bytes.size() ? 0 : 1);
  }
  const Outcome from_pipe = run_tool({}, kNoOptions, echo_size, 1, "", fifo.string());
  int writer_status = 0;
  REQUIRE(::waitpid(writer, &writer_status, 0) == writer);
  CHECK(WIFEXITED(writer_status));
  CHECK(WEXITSTATUS(writer_status) == 0);
  CHECK(from_pipe.out == std::to_string(bytes.size()));

  CHECK(cdmp::io::display_name("-") == "<stdin>");
  CHECK(cdmp::io::display_name("-", true) == "<stdout>");
  CHECK(cdmp::io::display_name("a.csv") == "a.csv");
}

TEST_CASE("Progress draws only when enabled, and clears its line") {
  std::ostringstream off;
  {
    cdmp::cli::Progress progress(off, false, "tool", "query", 10);
    progress.update(1);
  }
  CHECK(off.str().empty());
  std::ostringstream on;
  {
    cdmp::cli::Progress progress(on, true, "tool", "query", 10);
    progress.update(1);
    progress.update(10);  // the last item is always drawn
  }
  CHECK(on.str().find("tool: query 1/10") != std::string::npos);
  CHECK(on.str().find("tool: query 10/10") != std::string::npos);
  CHECK(on.str().substr(on.str().size() - 4) == "\r\033[K");
  std::ostringstream single;
  {
    cdmp::cli::Progress progress(single, true, "tool", "query", 1);  // one item: no progress
    progress.update(1);
  }
  CHECK(single.str().empty());
  std::ostringstream unknown;
  {
    cdmp::cli::Progress progress(unknown, true, "tool", "demo", 0);  // a total not known ahead
    progress.update(1);
  }
  CHECK(unknown.str().find("tool: demo 1\033[K") != std::string::npos);
}

TEST_CASE("name_list quotes the first names and counts the rest", "[cli]") {
  using cdmp::io::name_list;
  CHECK(name_list({}).empty());
  CHECK(name_list({"a"}) == "\"a\"");
  CHECK(name_list({"a", "b", "c"}, 3) == "\"a\", \"b\", \"c\"");
  CHECK(name_list({"a", "b", "c", "d"}, 2) == "\"a\", \"b\" and 2 more");
  const std::vector<std::string> many(5000, "demo_0000");
  CHECK(name_list(many).size() < 120);
}

TEST_CASE("Text from hostile files is quoted on one short line") {
  using cdmp::detail::printable;
  CHECK(printable("px") == "px");
  CHECK(printable("Bewegung \xc3\xbc") == "Bewegung \xc3\xbc");  // valid UTF-8 stays
  CHECK(printable(std::string("a\0b\n\xff", 5)) == "a\\x00b\\x0a\\xff");
  // Invisible code points, valid UTF-8 or not: a byte-order mark, a zero-width space, a C1 control.
  CHECK(printable("\xef\xbb\xbfpx") == "\\xef\\xbb\\xbfpx");
  CHECK(printable("a\xe2\x80\x8b"
                  "b") == "a\\xe2\\x80\\x8bb");
  CHECK(printable("\xc2\x85") == "\\xc2\\x85");
  CHECK(printable("\xc2\xa0\xe2\x82\xac") == "\xc2\xa0\xe2\x82\xac");  // no-break space, euro
  const std::string megabyte(1 << 20, '1');
  const std::string quoted = printable(megabyte);
  CHECK(quoted.size() < 100);
  CHECK(quoted.find("(1048576 bytes)") != std::string::npos);
}

TEST_CASE("A file name in a message is escaped whole and never cut") {
  using cdmp::detail::escaped;
  const std::string long_name = std::string(100, 'd') + "/demo\n\x1b[31m\t.csv";
  CHECK(escaped(long_name) == std::string(100, 'd') + "/demo\\x0a\\x1b[31m\\x09.csv");
  CHECK(escaped(escaped(long_name)) == escaped(long_name));  // escaped again: unchanged
  CHECK(cdmp::io::display_name("a\nb.csv") == "a\\x0ab.csv");
  CHECK(cdmp::io::display_name("-") == "<stdin>");
}

namespace {

// Kilobytes of transparent huge pages in this process (/proc/self/smaps_rollup), or -1.
long anon_huge_kb() {
  std::ifstream in("/proc/self/smaps_rollup");
  const std::string key = "AnonHugePages:";
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(key, 0) == 0) return std::stol(line.substr(key.size()));
  }
  return -1;
}

// tune_allocator() in a fresh process (it changes the process' allocator for good, and a forked
// child of this test binary inherits a heap that earlier tests left with free memory, which could
// serve the block from small pages): this binary again, running only the hidden test case below.
// Returns its exit status: 0 when the result matched `expect_huge`.
int tuned_child(bool expect_huge, const char* setting) {
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    if (setting != nullptr) ::setenv("CDMP_HUGEPAGES", setting, 1);
    ::setenv("CDMP_TEST_EXPECT_HUGE", expect_huge ? "1" : "0", 1);
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) ::dup2(null, STDOUT_FILENO);  // the child's Catch report; failures say so
    ::execl("/proc/self/exe", "cdmp_unit_tests", "[.tune_allocator_child]", nullptr);
    ::_exit(127);
  }
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 100 + WTERMSIG(status);
}

[[maybe_unused]] std::string thp_mode() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  std::getline(in, line);
  return line;
}

}  // namespace

// Run only by tuned_child, in a process of its own: tune_allocator(), then 8 MB allocated and
// touched; huge pages in use after it returned true.
TEST_CASE("tune_allocator child", "[.tune_allocator_child]") {
  const char* expect = std::getenv("CDMP_TEST_EXPECT_HUGE");
  REQUIRE(expect != nullptr);
  const bool expect_huge = std::string(expect) == "1";
  const long before = anon_huge_kb();
  const bool marked = cdmp::cli::tune_allocator();
  std::vector<char> block(8 << 20, 1);
  const long after = anon_huge_kb();
  REQUIRE(before >= 0);
  CHECK(marked == expect_huge);
  // Without the tuning the block may still get huge pages (THP "always"): only checked with it.
  if (expect_huge) CHECK(after - before >= 2048);
  CHECK(block[12345] == 1);
}

TEST_CASE("tune_allocator puts the tools' large arrays on huge pages", "[cli]") {
  // CDMP_HUGEPAGES=0 turns it off, for the baselines of scripts/bench.sh.
  CHECK(tuned_child(false, "0") == 0);
#ifdef CDMP_SANITIZED
  CHECK(tuned_child(false, nullptr) == 0);  // the sanitizer's allocator is left alone
#else
  const std::string mode = thp_mode();
  if (mode.find("[never]") != std::string::npos || mode.empty()) {
    WARN("this kernel gives no transparent huge pages (" << mode
                                                         << "): only the off switch "
                                                            "was checked");
  } else {
    CHECK(tuned_child(true, nullptr) == 0);
    CHECK(tuned_child(true, "1") == 0);
  }
#endif
}

TEST_CASE("options_json: value, choices, checks, default, repetition, exclusions", "[cli]") {
  enum class Shape { round, square };
  CLI::App app("test", "tool");
  int count = 7;
  Shape shape = Shape::square;
  cdmp::io::QuatOrder order = cdmp::io::QuatOrder::unstated;
  std::vector<std::string> names;
  std::string one, many;
  bool flag = false;
  app.add_option("-n,--count", count, "how many")->capture_default_str()->check(CLI::Range(2, 9));
  cdmp::cli::add_choice_option(app, "--shape", shape,
                               {{"round", Shape::round}, {"square", Shape::square}}, "the shape");
  cdmp::cli::add_quat_order_option(app, order);
  app.add_option("--name", names, "a name")->type_name("NAME");
  CLI::Option* first = app.add_option("--one", one, "one");
  app.add_option("--many", many, "many")->excludes(first);
  app.add_flag("--flag", flag, "a flag");
  const auto json = nlohmann::json::parse(cdmp::cli::options_json(app));
  auto option = [&json](const std::string& name) {
    for (const auto& entry : json["options"]) {
      if (entry["long"] == std::vector<std::string>{name}) return entry;
    }
    FAIL("no option --" << name);
    return nlohmann::json();
  };
  CHECK(option("count")["short"] == std::vector<std::string>{"n"});
  CHECK(option("count")["value"] == "INT");
  CHECK(option("count")["default"] == "7");
  CHECK(option("count")["checks"] == std::vector<std::string>{"INT in [2 - 9]"});
  CHECK(option("count")["repeatable"] == false);
  // An add_choice_option shows the choice its variable holds as the default.
  CHECK(option("shape")["choices"] == std::vector<std::string>{"round", "square"});
  CHECK(option("shape")["default"] == "square");
  CHECK(option("shape")["checks"].empty());
  // ... and --quat-order, whose variable holds none of the choices (unstated), shows "none":
  // every enumerated option names its default (issue 13, item 10).
  CHECK(option("quat-order")["default"] == "none");
  CHECK(option("name")["repeatable"] == true);
  CHECK(option("name")["default"].is_null());
  CHECK(option("many")["excludes"] == std::vector<std::string>{"--one"});
  CHECK(option("flag")["value"].is_null());
  CHECK(option("flag")["default"].is_null());
}

TEST_CASE("parse_number_list: the one parser of numbers given on the command line", "[cli]") {
  using cdmp::cli::parse_number_list;
  using cdmp::cli::parse_numbers;
  CHECK(parse_number_list("35,10", "--query") == std::vector<double>{35.0, 10.0});
  CHECK(parse_number_list(" -1.5e3 ,\t2", "--query") == std::vector<double>{-1500.0, 2.0});
  CHECK(parse_number_list("1e-400", "--query") == std::vector<double>{0.0});  // underflow
  CHECK(parse_numbers("0.1,0.2,0.3", "--goal-position", 3, "x,y,z") ==
        Eigen::Vector3d(0.1, 0.2, 0.3));
  const auto refused = [](const std::string& text, const std::string& item) {
    CHECK_THROWS_AS(parse_number_list(text, "--scale"), cdmp::UsageError);
    CHECK_THROWS_WITH(parse_number_list(text, "--scale"),
                      Equals("--scale '" + text + "': '" + item + "' is not a finite number"));
  };
  refused("", "");
  refused("abc", "abc");
  refused("1,,2", "");
  refused("1,2,", "");
  refused(",1", "");
  refused("1x", "1x");
  refused("1 2", "1 2");
  refused("nan", "nan");
  refused("inf", "inf");
  refused("1e999", "1e999");
  refused("0x", "0x");
  CHECK_THROWS_WITH(parse_numbers("1,2", "--goal-position", 3, "x,y,z"),
                    Equals("--goal-position '1,2': expected 3 numbers x,y,z, got 2"));
  CHECK_THROWS_AS(parse_numbers("1,2,3,4", "--start", 3, "x,y,z"), cdmp::UsageError);
}
