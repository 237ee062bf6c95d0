#include "common/output_safety.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <sys/stat.h>

#include <optional>

#include "cdmp/error.hpp"
#include "cdmp/io/file.hpp"

namespace cdmp::cli {

namespace {

/// Where a path leads: the device and inode of an existing file (`leaf` empty), or of the folder
/// that would hold a file not created yet and that file's name in it.
struct FileIdentity {
  dev_t device = 0;
  ino_t inode = 0;
  std::string leaf;
  bool operator==(const FileIdentity& other) const {
    return device == other.device && inode == other.inode && leaf == other.leaf;
  }
};

/// The identity of `path`; none for "-", an empty path, a path that cannot be examined, and an
/// existing file that is not a regular file (written in place, see check_outputs).
std::optional<FileIdentity> identity_of(const std::string& path, bool may_be_new) {
  if (path.empty() || path == "-") return std::nullopt;
  struct stat info {};
  if (::stat(path.c_str(), &info) == 0) {  // follows symlinks: a link is its target
    if (!S_ISREG(info.st_mode)) return std::nullopt;
    return FileIdentity{info.st_dev, info.st_ino, ""};
  }
  if (!may_be_new) return std::nullopt;
  const std::size_t slash = path.find_last_of('/');
  const std::string folder = slash == std::string::npos ? "." : path.substr(0, slash + 1);
  std::string leaf = slash == std::string::npos ? path : path.substr(slash + 1);
  if (leaf.empty() || leaf == "." || leaf == ".." || ::stat(folder.c_str(), &info) != 0) {
    return std::nullopt;
  }
  return FileIdentity{info.st_dev, info.st_ino, std::move(leaf)};
}

/// "'x.csv' (-o)", or "'x.csv'" for a file named without an option.
std::string describe(const NamedFile& file) {
  return file.option.empty() ? fmt::format("'{}'", file.path)
                             : fmt::format("'{}' ({})", file.path, file.option);
}

extern "C" void on_interrupt(int signal) {
  io::remove_temporary_files_from_signal();
  // SA_RESETHAND restored the default action on entry: the signal raised again is delivered
  // when the handler returns, and ends the process as it would have without the handler.
  ::raise(signal);
}

}  // namespace

void check_outputs(const std::vector<NamedFile>& inputs, const std::vector<NamedFile>& outputs) {
  std::vector<std::pair<FileIdentity, const NamedFile*>> seen_inputs;
  for (const NamedFile& input : inputs) {
    if (auto id = identity_of(input.path, false)) seen_inputs.emplace_back(*id, &input);
  }
  std::vector<std::pair<FileIdentity, const NamedFile*>> seen_outputs;
  for (const NamedFile& output : outputs) {
    const std::optional<FileIdentity> id = identity_of(output.path, true);
    if (!id) continue;
    for (const auto& [other, input] : seen_inputs) {
      if (other == *id) {
        throw UsageError(fmt::format("output {} is the input {}; choose another output name",
                                     describe(output), describe(*input)));
      }
    }
    for (const auto& [other, earlier] : seen_outputs) {
      if (other == *id) {
        throw UsageError(fmt::format("output {} is the output {}; choose another output name",
                                     describe(output), describe(*earlier)));
      }
    }
    seen_outputs.emplace_back(*id, &output);
  }
}

void install_interrupt_cleanup() {
  for (const int signal : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction previous {};
    if (::sigaction(signal, nullptr, &previous) != 0 || previous.sa_handler == SIG_IGN) continue;
    struct sigaction action {};
    action.sa_handler = on_interrupt;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND;
    ::sigaction(signal, &action, nullptr);
  }
}

}  // namespace cdmp::cli
