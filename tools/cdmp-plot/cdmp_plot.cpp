// cdmp-plot: draw trajectories, DMPs, quat-diff's errors and lwr-generalize's difference vectors
// with gnuplot (man/cdmp-plot.1).
#include "cdmp-plot/cdmp_plot.hpp"

#include <fmt/format.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>

#include "cdmp-plot/gnuplot.hpp"
#include "cdmp-plot/inputs.hpp"
#include "cdmp/detail/printable.hpp"
#include "cdmp/error.hpp"
#include "common/fit_options.hpp"
#include "common/input_notes.hpp"
#include "common/numbers.hpp"
#include "common/output_safety.hpp"

namespace cdmp::tools::cdmp_plot {

namespace {

// Default sizes: pixels per row of panels (png, svg, pdf at 100 per inch), characters for text.
constexpr int kWidthPixels = 1200;
constexpr int kRowPixels = 300;
constexpr int kTitlePixels = 40;
constexpr int kWidthText = 120;
constexpr int kRowText = 22;
constexpr int kLargestSize = 20000;

/// The options as given, before parse() reads them into Args.
struct Given {
  std::vector<std::string> what;
};

void add_options(CLI::App& app, Args& a, Given& g) {
  app.add_option("FILE", a.inputs,
                 "trajectories (any layout the tools read), DMP files (rolled out at --dt), "
                 "quat-diff --per-sample or lwr-generalize --difference-vectors output; - is "
                 "stdin, the default")
      ->type_name("FILE");
  cli::add_output_option(app, a.output, "the image (.png, .svg, .pdf), or text for -");
  cli::add_choice_option(app, "--terminal", a.terminal,
                         {{"auto", Terminal::automatic},
                          {"png", Terminal::png},
                          {"svg", Terminal::svg},
                          {"pdf", Terminal::pdf},
                          {"dumb", Terminal::dumb}},
                         "gnuplot's terminal: auto picks it from the extension of -o, dumb "
                         "(text) without -o")
      ->type_name("TERMINAL");
  std::vector<std::string> views{"auto"};
  for (const auto& view : view_names()) views.push_back(view.first);
  app.add_option("--what", g.what,
                 "the rows of panels, repeatable or a comma list; auto: position, quaternion, "
                 "angle, speed for movements, error for per-sample files, difference for "
                 "difference vectors")
      ->delimiter(',')
      ->default_str("auto")
      ->allow_extra_args(false)
      ->type_name("VIEW")
      ->check(CLI::IsMember(views).name(cli::kChoicesValidator));
  app.add_option("--demo", a.demos,
                 "draw only the demo (DMP, query) of this name (repeatable; a file of one is "
                 "drawn whatever its name)")
      ->allow_extra_args(false)
      ->type_name("NAME");
  app.add_option("--size", a.size,
                 "width and height in pixels (png, svg; pdf at 100 per inch) or characters (dumb)")
      ->type_name("W,H");
  app.add_option("--title", a.title, "the title over the panels (default: the input names)")
      ->type_name("TEXT");
  app.add_option("--script", a.script,
                 "also write the gnuplot script, its data inline, to FILE (gnuplot FILE draws the "
                 "figure again)")
      ->type_name("FILE");
  cli::add_number_option(app, "--dt", a.dt, "time step of the rollouts of DMP files", "SECONDS",
                         cli::kPositiveNumber);
  cli::add_input_scale_option(app, a.position_scale);
  cli::add_number_option(app, "--max-curves", a.max_curves,
                         "refuse to draw more curves than this (pick some with --demo)", "N",
                         CLI::Range(std::size_t{1}, std::size_t{100}));
  app.add_flag("-q,--quiet", a.quiet,
               "do not print notes on stderr (normalized quaternions, implausible positions, "
               "gnuplot's warnings)");
  cli::add_read_options(app, a.read);
}

std::string lower_extension(const std::string& path) {
  const std::size_t dot = path.find_last_of('.');
  const std::size_t slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

/// The terminal of `output` for --terminal auto: its extension, dumb for stdout.
Terminal terminal_for(const std::string& output) {
  if (output == "-") return Terminal::dumb;
  const std::string ext = lower_extension(output);
  if (ext == "png") return Terminal::png;
  if (ext == "svg") return Terminal::svg;
  if (ext == "pdf") return Terminal::pdf;
  throw UsageError(
      fmt::format("-o '{}': the extension tells the image's kind: .png, .svg or .pdf "
                  "(or give --terminal png|svg|pdf|dumb)",
                  detail::printable(output)));
}

/// The views --what names; none for auto (the inputs' default views).
std::vector<View> views_of(const std::vector<std::string>& names) {
  std::vector<View> views;
  if (std::find(names.begin(), names.end(), "auto") != names.end()) {
    if (names.size() > 1) throw UsageError("--what auto stands alone");
    return views;
  }
  for (const std::string& name : names) {
    for (const auto& [known, view] : view_names()) {
      if (name == known && std::find(views.begin(), views.end(), view) == views.end()) {
        views.push_back(view);
      }
    }
  }
  return views;
}

void check_size(const std::string& size) {
  if (size.empty()) return;
  const Eigen::VectorXd wh = cli::parse_numbers(size, "--size", 2, "W,H");
  for (const double x : {wh(0), wh(1)}) {
    if (x < 1 || x > kLargestSize || x != static_cast<int>(x)) {
      throw UsageError(
          fmt::format("--size '{}': expected two whole numbers in [1, {}]", size, kLargestSize));
    }
  }
}

/// The figure's size: --size, else per row of panels; text as wide as the terminal it goes to.
std::pair<int, int> size_of(const Args& a, Terminal terminal, std::size_t rows) {
  if (!a.size.empty()) {
    const Eigen::VectorXd wh = cli::parse_numbers(a.size, "--size", 2, "W,H");
    return {static_cast<int>(wh(0)), static_cast<int>(wh(1))};
  }
  const int n = static_cast<int>(rows);
  if (terminal != Terminal::dumb) return {kWidthPixels, n * kRowPixels + kTitlePixels};
  struct winsize window {};
  const bool on_terminal = a.output == "-" && ::isatty(STDOUT_FILENO) &&
                           ::ioctl(STDOUT_FILENO, TIOCGWINSZ, &window) == 0 && window.ws_col > 0;
  return {on_terminal ? window.ws_col : kWidthText, n * kRowText + 1};
}

/// The inputs' names for messages and the default title: "a.csv, <stdin>".
std::string inputs_name(const std::vector<std::string>& paths) {
  std::vector<std::string> names;
  for (const std::string& path : paths) names.push_back(io::display_name(path));
  return fmt::format("{}", fmt::join(names, ", "));
}

/// Each curve of `part` (the curves of input `name`, which holds `held` demos) into `figure`,
/// named by its file too when there are several inputs: "db.csv: demo_01", or "one.csv" for a
/// file of one demo.
void merge(Figure& figure, Figure part, const std::string& name, std::size_t held, bool several) {
  const auto relabel = [&](std::string& label) {
    if (several) label = held == 1 ? name : name + ": " + label;
  };
  for (Motion& m : part.motions) {
    relabel(m.label);
    figure.motions.push_back(std::move(m));
  }
  for (Errors& e : part.errors) {
    relabel(e.label);
    figure.errors.push_back(std::move(e));
  }
  for (Differences& d : part.differences) figure.differences.push_back(std::move(d));
}

/// The curves of every input; a --demo found in none of them, too many curves or two sets of
/// difference vectors are errors.
Figure read_figure(const Args& a, cli::Streams& streams) {
  Figure figure;
  std::vector<std::string> names;
  for (const std::string& path : a.inputs) {
    cli::InputNotes notes(a.position_scale);
    const ReadSettings settings{a.demos, a.dt, a.position_scale,
                                a.read.options(notes.normalized(), notes.skipped())};
    const std::size_t before = names.size();
    Figure part = read_input(path, settings, notes, names);
    merge(figure, std::move(part), io::display_name(path), names.size() - before,
          a.inputs.size() > 1);
    if (!a.quiet) notes.print(streams.err, kTool.name, io::display_name(path), "--position-scale");
  }
  const std::string inputs = inputs_name(a.inputs);
  for (const std::string& demo : a.demos) {
    if (std::find(names.begin(), names.end(), demo) == names.end()) {
      throw DataError(inputs, fmt::format("no demo '{}'; the inputs hold {}",
                                          detail::printable(demo), io::name_list(names)));
    }
  }
  if (figure.curves() == 0) throw DataError(inputs, "nothing to draw: no samples");
  if (figure.curves() > a.max_curves) {
    throw UsageError(
        fmt::format("{} curves to draw, more than --max-curves {}: pick demos with "
                    "--demo NAME (the inputs hold {})",
                    figure.curves(), a.max_curves, io::name_list(names)));
  }
  if (figure.differences.size() > 1) {
    throw UsageError("difference vectors of two queries: draw one at a time");
  }
  return figure;
}

}  // namespace

Args parse(CLI::App& app, int argc, const char* const* argv) {
  Args a;
  Given g;
  add_options(app, a, g);
  cli::parse_command_line(app, argc, argv);
  if (a.inputs.empty()) a.inputs.push_back("-");
  if (std::count(a.inputs.begin(), a.inputs.end(), "-") > 1) {
    throw UsageError("- (stdin) is given more than once");
  }
  a.views = views_of(g.what);
  if (a.terminal == Terminal::automatic) a.terminal = terminal_for(a.output);
  check_size(a.size);
  // A binary image garbles a terminal, as HDF5 would (cdmp-formats(5)): text is what it shows.
  const bool binary = a.terminal == Terminal::png || a.terminal == Terminal::pdf;
  if (binary && a.output == "-" && ::isatty(STDOUT_FILENO) == 1) {
    throw UsageError(
        "<stdout> is a terminal: not writing a binary image to it; give an output "
        "file (-o FILE), redirect stdout, or draw text (--terminal dumb)");
  }
  std::vector<cli::NamedFile> inputs;
  for (const std::string& path : a.inputs) inputs.push_back({"FILE", path});
  cli::check_outputs(inputs, {{"-o", a.output}, {"--script", a.script}});
  return a;
}

int run(const Args& a, cli::Streams& streams) {
  const Figure figure = read_figure(a, streams);
  const std::vector<View> views = a.views.empty() ? default_views(figure) : a.views;
  check_views(figure, views);
  ScriptOptions options;
  options.terminal = a.terminal;
  std::tie(options.width, options.height) = size_of(a, a.terminal, views.size());
  options.title = a.title.empty() ? inputs_name(a.inputs) : a.title;
  const GnuplotResult drawn = run_gnuplot(gnuplot_script(figure, views, options));
  if (!a.script.empty()) {
    if (a.output != "-") options.output = a.output;
    options.provenance = cli::provenance_lines(streams.invocation);
    io::write_file_atomically(a.script, gnuplot_script(figure, views, options));
  }
  io::write_file_atomically(a.output, drawn.output);
  if (!a.quiet && !drawn.warnings.empty()) {
    streams.err << kTool.name << ": note: gnuplot: " << drawn.warnings << "\n";
  }
  return cli::kExitOk;
}

const cli::Tool<Args> kTool{
    "cdmp-plot",
    "Draw trajectories, DMPs (rolled out), quat-diff's errors per sample and lwr-generalize's "
    "difference vectors with gnuplot: PNG, SVG or PDF by the extension of -o, text without.",
    parse, run};

}  // namespace cdmp::tools::cdmp_plot
