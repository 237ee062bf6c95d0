// Running gnuplot (gnuplot.hpp) with posix_spawnp: the script, the image and the messages go
// through unlinked temporary files (tmpfile(3)), so no pipe can fill up and nothing is left
// behind when the tool is interrupted.
#include "cdmp-plot/gnuplot.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <memory>
#include <vector>

#include "cdmp/error.hpp"
#include "cdmp/io/file.hpp"

extern char** environ;

namespace cdmp::tools::cdmp_plot {

namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

File temporary_file() {
  File f(std::tmpfile());
  if (!f) throw IoError("cannot create a temporary file for gnuplot: " + io::error_text(errno));
  return f;
}

std::string contents(std::FILE* f) {
  std::rewind(f);
  std::string text;
  char buffer[1 << 16];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) text.append(buffer, n);
  if (std::ferror(f)) throw IoError("cannot read gnuplot's output: " + io::error_text(errno));
  return text;
}

/// gnuplot's message on one line: its lines trimmed and joined (it points at the place with a
/// caret on a line of its own, dropped here).
std::string one_line(const std::string& text) {
  std::string out;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    std::string line = text.substr(start, end - start);
    start = end + 1;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line.find_first_not_of(" ^\t\r") == std::string::npos) {
      continue;
    }
    line = line.substr(first, line.find_last_not_of(" \t\r") - first + 1);
    out += (out.empty() ? "" : " ") + line;
  }
  return out;
}

/// gnuplot's warnings worth telling: each once, without those about the empty range of a
/// constant curve (a position error of 0 throughout), which gnuplot widens by itself.
std::string warnings_of(const std::string& text) {
  std::vector<std::string> kept;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    const std::string line = one_line(text.substr(start, end - start));
    start = end + 1;
    if (line.empty() || line.find("empty") != std::string::npos) continue;
    if (std::find(kept.begin(), kept.end(), line) == kept.end()) kept.push_back(line);
  }
  return fmt::format("{}", fmt::join(kept, "; "));
}

/// Spawns gnuplot with the three files as its standard streams and waits for it.
int spawn_and_wait(std::FILE* in, std::FILE* out, std::FILE* err) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fileno(in), STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&actions, fileno(out), STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, fileno(err), STDERR_FILENO);
  char name[] = "gnuplot";
  char defaults[] = "-d";
  char* argv[] = {name, defaults, nullptr};
  pid_t pid = 0;
  const int failed = ::posix_spawnp(&pid, name, &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (failed == ENOENT) {
    throw IoError(
        "gnuplot is not installed (not found on PATH); install it: apt-get install "
        "gnuplot-nox");
  }
  if (failed != 0) throw IoError("cannot run gnuplot: " + io::error_text(failed));
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw IoError("cannot wait for gnuplot: " + io::error_text(errno));
  }
  return status;
}

}  // namespace

GnuplotResult run_gnuplot(const std::string& script) {
  File in = temporary_file(), out = temporary_file(), err = temporary_file();
  if (std::fwrite(script.data(), 1, script.size(), in.get()) != script.size() ||
      std::fflush(in.get()) != 0) {
    throw IoError("cannot write the gnuplot script: " + io::error_text(errno));
  }
  std::rewind(in.get());
  const int status = spawn_and_wait(in.get(), out.get(), err.get());
  GnuplotResult result{contents(out.get()), contents(err.get())};
  if (WIFSIGNALED(status)) {
    throw IoError(fmt::format("gnuplot was ended by signal {}", WTERMSIG(status)));
  }
  if (WEXITSTATUS(status) != 0) {
    throw IoError(fmt::format("gnuplot failed (exit status {}): {}", WEXITSTATUS(status),
                              one_line(result.warnings)));
  }
  if (result.output.empty()) throw IoError("gnuplot wrote no image: " + one_line(result.warnings));
  result.warnings = warnings_of(result.warnings);
  return result;
}

}  // namespace cdmp::tools::cdmp_plot
