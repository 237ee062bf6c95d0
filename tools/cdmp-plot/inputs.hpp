// The inputs of cdmp-plot (man/cdmp-plot.1): any file the tools read or write, its kind told by
// its content. Trajectories in every layout and DMP files go through io's readers; the two CSV
// outputs of quat-diff and lwr-generalize are read here, by their headers.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "cdmp-plot/figure.hpp"
#include "cdmp/io/trajectory_io.hpp"
#include "common/input_notes.hpp"

namespace cdmp::tools::cdmp_plot {

/// What a file holds, from its first bytes: '{' a DMP file (man/cdmp-formats.5), the header
/// t,d_rad,d_m or demo,t,d_rad,d_m quat-diff's --per-sample output, the header
/// query,nearest,kind,name,t,phase,qlog_x,qlog_y,qlog_z lwr-generalize's --difference-vectors
/// output; anything else trajectories (io detects the layout).
enum class InputKind { trajectories, dmps, per_sample, differences };
InputKind detect_kind(std::string_view head);

/// How the inputs are read: the demos (--demo; empty all), the time step of DMP rollouts, the
/// factor on positions, and io's options for trajectories.
struct ReadSettings {
  std::vector<std::string> demos;
  double dt = 0.01;
  double position_scale = 1.0;
  io::ReadOptions read;
};

/// The curves of the file `path` ("-" stdin) that `settings` picks, labelled by their demo names
/// (a file without demo names: by the file's name). Adds every demo name of the file to `names`
/// (for the message about a --demo that is nowhere). Throws cdmp::Error naming file and place.
Figure read_input(const std::string& path, const ReadSettings& settings, cli::InputNotes& notes,
                  std::vector<std::string>& names);

}  // namespace cdmp::tools::cdmp_plot
