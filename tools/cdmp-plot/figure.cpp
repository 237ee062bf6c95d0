// The gnuplot script of cdmp-plot (man/cdmp-plot.1): data blocks inline ($m1 << EOD), one row of
// panels per view, placed with set origin / set size inside one multiplot.
#include "cdmp-plot/figure.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "cdmp/detail/printable.hpp"
#include "cdmp/differentiate.hpp"
#include "cdmp/error.hpp"
#include "cdmp/quaternion.hpp"

namespace cdmp::tools::cdmp_plot {

namespace {

// Twelve colours that stay apart on white (the curve cap's default, --max-curves).
constexpr const char* kColours[] = {"#1f4fbf", "#d62020", "#1a9a30", "#e08a00",
                                    "#7b3fb0", "#0a9aa8", "#b0307a", "#606060",
                                    "#8c6d1f", "#3fa0ff", "#ff6f61", "#6bbf3f"};
constexpr const char* kDemoBlue = "#3060c0";
constexpr const char* kModelRed = "#d01010";

/// One panel: what goes before its plot command (labels, ranges) and the clauses of the plot.
struct Panel {
  std::string setup;
  std::vector<std::string> clauses;
  bool three_d = false;  // splot
};

/// `text` as a gnuplot single-quoted string: printable, inner quotes doubled.
std::string quoted(const std::string& text) {
  std::string out = "'";
  for (const char c : detail::printable(text))
    out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string number(double x) { return std::isfinite(x) ? fmt::format("{:.9g}", x) : "NaN"; }

/// |v| per sample: the recorded velocities, else the derivative of the samples (NaN when there
/// are too few samples for its stencil, or neighbours too far apart).
template <typename Derive>
Eigen::VectorXd norms(const std::optional<MatrixX3>& recorded, Eigen::Index size, Derive derive) {
  if (recorded) return recorded->rowwise().norm();
  try {
    return derive().rowwise().norm();
  } catch (const DataError&) {
    return Eigen::VectorXd::Constant(size, std::numeric_limits<double>::quiet_NaN());
  }
}

/// The data block of one movement: t, p (3), q (w, x, y, z), the rotation angle from the first
/// sample and to the last (Eq. 9), speed and angular speed (world frame).
std::string motion_block(const std::string& name, const Trajectory& traj) {
  const Eigen::Index n = traj.size();
  const Eigen::VectorXd speed =
      norms(traj.vs, n, [&] { return first_derivative(traj.ts, traj.ps); });
  const Eigen::VectorXd turn = norms(
      traj.omegas_world, n, [&] { return angular_derivatives(traj.ts, traj.qs).omegas_world; });
  std::string text = fmt::format("{} << EOD\n", name);
  for (Eigen::Index j = 0; j < n; ++j) {
    const Quat& q = traj.qs[j];
    text += fmt::format("{} {} {} {} {} {} {} {} {} {} {} {}\n", number(traj.ts(j)),
                        number(traj.ps(j, 0)), number(traj.ps(j, 1)), number(traj.ps(j, 2)),
                        number(q.w()), number(q.x()), number(q.y()), number(q.z()),
                        number(distance(traj.qs.front(), q)), number(distance(q, traj.qs.back())),
                        number(speed(j)), number(turn(j)));
  }
  return text + "EOD\n";
}

std::string errors_block(const std::string& name, const Errors& e) {
  std::string text = fmt::format("{} << EOD\n", name);
  for (Eigen::Index j = 0; j < e.ts.size(); ++j) {
    text += fmt::format("{} {} {}\n", number(e.ts(j)), number(e.d_rads(j)), number(e.d_ms(j)));
  }
  return text + "EOD\n";
}

/// Rows t r_x r_y r_z; a blank line between matrices, so that one clause draws them apart.
std::string rows_block(const std::string& name, const std::vector<Eigen::MatrixXd>& parts) {
  std::string text = fmt::format("{} << EOD\n", name);
  for (const Eigen::MatrixXd& part : parts) {
    if (&part != &parts.front()) text += "\n";
    for (Eigen::Index j = 0; j < part.rows(); ++j) {
      text += fmt::format("{} {} {} {}\n", number(part(j, 0)), number(part(j, 1)),
                          number(part(j, 2)), number(part(j, 3)));
    }
  }
  return text + "EOD\n";
}

std::string data_blocks(const Figure& f) {
  std::string text;
  for (std::size_t i = 0; i < f.motions.size(); ++i) {
    text += motion_block(fmt::format("$m{}", i + 1), f.motions[i].traj);
  }
  for (std::size_t i = 0; i < f.errors.size(); ++i) {
    text += errors_block(fmt::format("$e{}", i + 1), f.errors[i]);
  }
  for (const Differences& d : f.differences) {
    text += rows_block("$demos", d.demos) + rows_block("$model", {d.model});
  }
  return text;
}

/// One clause per movement: `using` columns of its block, its colour (linetype i), its name.
std::vector<std::string> motion_clauses(const Figure& f, const std::string& columns) {
  std::vector<std::string> clauses;
  for (std::size_t i = 0; i < f.motions.size(); ++i) {
    clauses.push_back(fmt::format("$m{} using {} with lines lt {} title {}", i + 1, columns, i + 1,
                                  quoted(f.motions[i].label)));
  }
  return clauses;
}

Panel over_time(const Figure& f, const std::string& ylabel, int column) {
  return {fmt::format("eval time_tics; set xlabel 't [s]'; set ylabel {}\n", quoted(ylabel)),
          motion_clauses(f, fmt::format("1:{}", column))};
}

std::vector<Panel> error_panels(const Figure& f) {
  std::vector<Panel> panels;
  for (const auto& [ylabel, column] :
       {std::pair{"orientation error (Eq. 9) [rad]", 2}, std::pair{"position error [m]", 3}}) {
    Panel p{fmt::format("eval time_tics; set xlabel 't [s]'; set ylabel '{}'\n", ylabel), {}};
    for (std::size_t i = 0; i < f.errors.size(); ++i) {
      p.clauses.push_back(fmt::format("$e{} using 1:{} with lines lt {} title {}", i + 1, column,
                                      i + 1, quoted(f.errors[i].label)));
    }
    panels.push_back(p);
  }
  return panels;
}

/// Like the paper's Figs. 3 and 8: r_x, r_y, r_z and |r| of the demos (blue) and r(x) (red).
std::vector<Panel> difference_panels(const Figure& f) {
  const Differences& d = f.differences.front();
  const std::string demos = fmt::format("demos to k = {} (Eq. 19)", d.nearest);
  const std::string model = fmt::format("r(x) for {} (Eq. 21)", d.query);
  std::vector<Panel> panels;
  const char* labels[] = {"r_x [rad]", "r_y [rad]", "r_z [rad]", "|r| [rad]"};
  const char* columns[] = {"1:2", "1:3", "1:4", "1:(sqrt($2**2 + $3**2 + $4**2))"};
  for (int c = 0; c < 4; ++c) {
    panels.push_back(
        {fmt::format("eval time_tics; set xlabel 't [s]'; set ylabel '{}'\n", labels[c]),
         {fmt::format("$demos using {} with lines lw 1 lc rgb '{}' title {}", columns[c], kDemoBlue,
                      quoted(demos)),
          fmt::format("$model using {} with lines lw 2.5 lc rgb '{}' title {}", columns[c],
                      kModelRed, quoted(model))}});
  }
  return panels;
}

std::vector<Panel> motion_panels(const Figure& f, View view) {
  switch (view) {
    case View::position:
      return {over_time(f, "p_x [m]", 2), over_time(f, "p_y [m]", 3), over_time(f, "p_z [m]", 4)};
    case View::quaternion:
      return {over_time(f, "q_w", 5), over_time(f, "q_x", 6), over_time(f, "q_y", 7),
              over_time(f, "q_z", 8)};
    case View::angle:
      return {over_time(f, "angle from the start [rad]", 9),
              over_time(f, "angle to the goal [rad]", 10)};
    case View::speed:
      return {over_time(f, "speed [m/s]", 11), over_time(f, "angular speed [rad/s]", 12)};
    default:  // View::path
      return {
          Panel{
              "set xtics autofreq; set xyplane relative 0; set xlabel 'x [m]'; set ylabel 'y [m]'; "
              "set zlabel 'z [m]'\n",
              motion_clauses(f, "2:3:4"), true},
          Panel{"set xlabel 'x [m]'; set ylabel 'y [m]'\n", motion_clauses(f, "2:3")}};
  }
}

std::vector<Panel> panels_of(const Figure& f, View view) {
  if (view == View::error) return error_panels(f);
  if (view == View::difference) return difference_panels(f);
  return motion_panels(f, view);
}

/// The longest time span of the curves over time.
double time_span(const Figure& f) {
  double span = 0.0;
  for (const Motion& m : f.motions) span = std::max(span, m.traj.ts(m.traj.size() - 1));
  for (const Errors& e : f.errors) span = std::max(span, e.ts.size() ? e.ts(e.ts.size() - 1) : 0.0);
  for (const Differences& d : f.differences) {
    if (d.model.rows()) span = std::max(span, d.model(d.model.rows() - 1, 0));
  }
  return span;
}

/// Time tics for text panels, which gnuplot crowds: a step of 1, 2 or 5 times a power of ten
/// that gives at most four intervals over `span`.
std::string text_time_tics(double span) {
  if (!(span > 0.0)) return "time_tics = 'set xtics autofreq'\n";
  const double power = std::pow(10.0, std::floor(std::log10(span / 4.0)));
  double step = power;
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * power;
    if (span / step <= 4.0) break;
  }
  return fmt::format("time_tics = 'set xtics {}'\n", number(step));
}

std::string terminal_line(const ScriptOptions& o) {
  switch (o.terminal) {
    case Terminal::png:
      return fmt::format("set terminal pngcairo size {},{} noenhanced font 'Sans,10'\n", o.width,
                         o.height);
    case Terminal::svg:
      return fmt::format(
          "set terminal svg size {},{} noenhanced font 'Sans,11' background rgb "
          "'white'\n",
          o.width, o.height);
    case Terminal::pdf:  // pixels at 100 per inch, so that one --size keeps its proportions
      return fmt::format("set terminal pdfcairo size {}in,{}in noenhanced font 'Sans,6'\n",
                         o.width / 100.0, o.height / 100.0);
    default:
      return fmt::format("set terminal dumb size {},{}\n", o.width, o.height);
  }
}

/// One panel at (x, y) of size (w, h) in the figure's unit square; the first panel has the key.
std::string panel_commands(const Panel& p, double x, double y, double w, double h, bool key) {
  std::string text = fmt::format("set origin {:.4f},{:.4f}\nset size {:.4f},{:.4f}\n", x, y, w, h);
  text += p.setup;
  text += key ? "set key top left opaque box\n" : "unset key\n";
  text += p.three_d ? "splot " : "plot ";
  for (const std::string& clause : p.clauses) {
    text += (&clause == &p.clauses.front() ? "" : ", \\\n  ") + clause;
  }
  return text + "\n";
}

}  // namespace

const std::vector<std::pair<std::string, View>>& view_names() {
  static const std::vector<std::pair<std::string, View>> names{
      {"quaternion", View::quaternion}, {"angle", View::angle},
      {"position", View::position},     {"path", View::path},
      {"speed", View::speed},           {"error", View::error},
      {"difference", View::difference}};
  return names;
}

std::vector<View> default_views(const Figure& f) {
  std::vector<View> views;
  if (!f.motions.empty()) views = {View::position, View::quaternion, View::angle, View::speed};
  if (!f.errors.empty()) views.push_back(View::error);
  if (!f.differences.empty()) views.push_back(View::difference);
  return views;
}

void check_views(const Figure& f, const std::vector<View>& views) {
  for (const View view : views) {
    const char* missing = nullptr;
    if (view == View::error && f.errors.empty()) {
      missing = "error needs distances per sample (quat-diff --per-sample output)";
    } else if (view == View::difference && f.differences.empty()) {
      missing = "difference needs difference vectors (lwr-generalize --difference-vectors output)";
    } else if (view != View::error && view != View::difference && f.motions.empty()) {
      missing = "this view needs trajectories or DMPs among the inputs";
    }
    if (missing) throw UsageError(fmt::format("--what {}", missing));
  }
}

std::string gnuplot_script(const Figure& f, const std::vector<View>& views,
                           const ScriptOptions& o) {
  std::string text;
  for (const std::string& line : o.provenance) text += "# " + line + "\n";
  text += "# A cdmp-plot figure (man cdmp-plot), its data inline: gnuplot FILE draws it again.\n";
  text += terminal_line(o);
  if (!o.output.empty()) text += "set output " + quoted(o.output) + "\n";
  text += data_blocks(f);
  if (o.terminal != Terminal::dumb) {
    for (std::size_t i = 0; i < std::size(kColours); ++i) {
      text += fmt::format("set linetype {} lc rgb '{}' lw 1.5\n", i + 1, kColours[i]);
    }
    text += "set grid lc rgb '#dddddd'\n";
    text += "time_tics = 'set xtics autofreq'\n";
  } else {
    text += text_time_tics(time_span(f));
  }
  text += "set autoscale xfix\n";
  text += "set multiplot title " + quoted(o.title) + "\n";
  const double top = o.title.empty() ? 1.0 : (o.terminal == Terminal::dumb ? 0.96 : 0.95);
  const double row_height = top / static_cast<double>(views.size());
  for (std::size_t r = 0; r < views.size(); ++r) {
    const std::vector<Panel> panels = panels_of(f, views[r]);
    const double w = 1.0 / static_cast<double>(panels.size());
    for (std::size_t c = 0; c < panels.size(); ++c) {
      text += panel_commands(panels[c], static_cast<double>(c) * w,
                             top - static_cast<double>(r + 1) * row_height, w, row_height,
                             r == 0 && c == 0);
    }
  }
  return text + "unset multiplot\n";
}

}  // namespace cdmp::tools::cdmp_plot
