// What keeps a tool from losing data (issue 13, item 1): an output that is one of the tool's
// inputs (or another of its outputs) is refused before any work, and an interrupted tool leaves no
// temporary output file behind. Both are process-wide policy, so they live here and not in io,
// which never touches a signal (ARCHITECTURE.md).
#pragma once

#include <string>
#include <vector>

namespace cdmp::cli {

/// A file named on a tool's command line: the option that named it ("-o", "--trajectory"; for a
/// positional, its name as messages give it, or empty) and its path as given.
struct NamedFile {
  std::string option;
  std::string path;
};

/// Throws UsageError when an output is one of the inputs, or two outputs are the same file: the
/// same path, another path to the same file, a hard link or a symlink to it (compared by device
/// and inode). An output that does not exist yet cannot be an input; two such outputs are the same
/// file when they name the same entry of the same folder (`a.json` and `./a.json`). "-" (stdin,
/// stdout) and empty paths (an option not given) are never compared, nor outputs that exist and
/// are not regular files (/dev/null, a FIFO): io::AtomicOutput writes those in place, so there is
/// nothing to lose, and `-o /dev/null --trajectory /dev/null` stays a way to discard both. The one
/// line names both: "output 'x.csv' (-o) is the input 'x.csv'; choose another output name".
void check_outputs(const std::vector<NamedFile>& inputs, const std::vector<NamedFile>& outputs);

/// Installs handlers for SIGINT, SIGTERM and SIGHUP that remove the temporary files of unfinished
/// outputs (io::remove_temporary_files_from_signal), restore the signal's default action and
/// raise it again, so that the process ends as the signal says (status 128 + signal in a shell)
/// and an existing target is left as it was. A signal the process started with ignored (nohup's
/// SIGHUP) stays ignored. run_main calls it.
void install_interrupt_cleanup();

}  // namespace cdmp::cli
