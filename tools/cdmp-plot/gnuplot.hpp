// gnuplot as a child process of cdmp-plot: the one place the tools spawn a program (the library
// never does, ARCHITECTURE.md).
#pragma once

#include <string>

namespace cdmp::tools::cdmp_plot {

/// What gnuplot said: the image (its standard output) and its warnings (standard error).
struct GnuplotResult {
  std::string output;
  std::string warnings;
};

/// Runs `gnuplot -d` (no init files) found on PATH with `script` on its standard input; its
/// standard output and error go to unlinked temporary files, so nothing is left behind however
/// it ends. Throws IoError when gnuplot is not installed (naming the Debian package
/// gnuplot-nox), when it fails (its exit status and its error on one line) or writes nothing.
GnuplotResult run_gnuplot(const std::string& script);

}  // namespace cdmp::tools::cdmp_plot
