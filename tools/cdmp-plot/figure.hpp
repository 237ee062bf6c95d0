// What cdmp-plot draws (man/cdmp-plot.1): the curves read from the inputs, the views that lay them
// out as panels, and the gnuplot script that draws them with its data inline, so that the script
// alone (--script) draws the figure again.
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "cdmp/trajectory.hpp"

namespace cdmp::tools::cdmp_plot {

/// A row of panels (--what).
enum class View { quaternion, angle, position, path, speed, error, difference };

/// The --what names of the views, in the order of View.
const std::vector<std::pair<std::string, View>>& view_names();

/// gnuplot's terminal: automatic picks it from the extension of -o (dumb without -o).
enum class Terminal { automatic, png, svg, pdf, dumb };

/// One movement: a recorded trajectory, or a DMP rolled out; its quaternions made
/// sign-continuous (make_sign_continuous) so that no panel shows a flip of q to -q.
struct Motion {
  std::string label;  ///< its name in the legend
  Trajectory traj;
};

/// The distances per sample of one demo, as quat-diff --per-sample writes them.
struct Errors {
  std::string label;
  Eigen::VectorXd ts, d_rads, d_ms;  ///< (T) s, rad (Eq. 9), m
};

/// The difference vectors of one query, as lwr-generalize --difference-vectors writes them: per
/// demo of the kernel r = log(q_i * conj(q_k)) (Eq. 19, half-angle log, Eq. 8) at its own time
/// stamps, and the generalized r(x) (Eq. 21); k is the nearest demo.
struct Differences {
  std::string query, nearest;
  std::vector<std::string> demo_names;
  std::vector<Eigen::MatrixXd> demos;  ///< per demo (T x 4): t, r_x, r_y, r_z
  Eigen::MatrixXd model;               ///< (T x 4): t, r_x, r_y, r_z
};

/// Everything read from the inputs.
struct Figure {
  std::vector<Motion> motions;
  std::vector<Errors> errors;
  std::vector<Differences> differences;  ///< at most one
  std::size_t curves() const { return motions.size() + errors.size() + differences.size(); }
};

/// How the script draws: its terminal (not automatic), size (pixels; characters for dumb), the
/// title over all panels, the file `set output` names (empty: gnuplot's stdout), and the
/// provenance lines written as comments at its top.
struct ScriptOptions {
  Terminal terminal = Terminal::dumb;
  int width = 0, height = 0;
  std::string title;
  std::string output;
  std::vector<std::string> provenance;
};

/// The views drawn when --what is not given: position, quaternion, angle and speed for movements,
/// error for per-sample distances, difference for difference vectors.
std::vector<View> default_views(const Figure& figure);

/// Throws UsageError when a view has nothing to draw (error without per-sample input, ...).
void check_views(const Figure& figure, const std::vector<View>& views);

/// The whole gnuplot script: terminal, data blocks, one row of panels per view.
std::string gnuplot_script(const Figure& figure, const std::vector<View>& views,
                           const ScriptOptions& options);

}  // namespace cdmp::tools::cdmp_plot
