// Reading cdmp-plot's inputs: each kind into the curves of a Figure (inputs.hpp).
#include "cdmp-plot/inputs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>

#include "cdmp/detail/printable.hpp"
#include "cdmp/error.hpp"
#include "cdmp/io/dmp_json.hpp"
#include "cdmp/io/file.hpp"
#include "cdmp/quaternion.hpp"
#include "cdmp/rollout.hpp"
#include "common/fit_options.hpp"

namespace cdmp::tools::cdmp_plot {

namespace {

constexpr std::string_view kPerSample = "t,d_rad,d_m";
constexpr std::string_view kPerSampleDemos = "demo,t,d_rad,d_m";
constexpr std::string_view kDifferences = "query,nearest,kind,name,t,phase,qlog_x,qlog_y,qlog_z";
// Enough of a file to see its header after the provenance comments.
constexpr std::streamsize kHeadBytes = 1 << 16;

/// The lines of a CSV text without its comment lines, each with its line number.
std::vector<std::pair<std::size_t, std::string_view>> data_lines(std::string_view text) {
  std::vector<std::pair<std::size_t, std::string_view>> lines;
  std::size_t number = 0;
  while (!text.empty()) {
    const std::size_t end = std::min(text.find('\n'), text.size());
    std::string_view line = text.substr(0, end);
    text.remove_prefix(std::min(end + 1, text.size()));
    ++number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (!line.empty() && line.front() != '#') lines.emplace_back(number, line);
  }
  return lines;
}

/// The fields of one CSV line, as io::csv_field writes them (double quotes, inner ones doubled).
std::vector<std::string> fields(std::string_view line, const std::string& where) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      out.back() += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  if (quoted) throw DataError(where, "a quoted field is not closed");
  return out;
}

double to_number(const std::string& text, const std::string& where) {
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(x)) {
    throw DataError(where, fmt::format("'{}' is not a finite number", detail::printable(text)));
  }
  return x;
}

bool wanted(const ReadSettings& s, const std::string& name) {
  return s.demos.empty() || std::find(s.demos.begin(), s.demos.end(), name) != s.demos.end();
}

/// The rows of a CSV of `width` fields after its header, each with its place for messages.
template <typename Row>
void for_each_row(const std::string& text, const std::string& name, std::size_t width, Row row) {
  const auto lines = data_lines(io::without_utf8_bom(text));
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::string where = fmt::format("{}:{}", name, lines[i].first);
    const std::vector<std::string> f = fields(lines[i].second, where);
    if (f.size() != width) {
      throw DataError(where, fmt::format("{} fields, expected {}", f.size(), width));
    }
    row(f, where);
  }
}

Figure read_per_sample(const std::string& text, const std::string& name, const ReadSettings& s,
                       std::vector<std::string>& names) {
  const bool demo_column = data_lines(io::without_utf8_bom(text)).front().second == kPerSampleDemos;
  std::map<std::string, std::vector<std::array<double, 3>>> rows;
  std::vector<std::string> order;
  for_each_row(text, name, demo_column ? 4 : 3,
               [&](const std::vector<std::string>& f, const std::string& where) {
                 const std::string demo = demo_column ? f[0] : name;
                 if (!rows.count(demo)) order.push_back(demo);
                 const std::size_t k = demo_column ? 1 : 0;
                 rows[demo].push_back({to_number(f[k], where), to_number(f[k + 1], where),
                                       to_number(f[k + 2], where)});
               });
  Figure figure;
  for (const std::string& demo : order) {
    names.push_back(demo);
    if (demo_column && order.size() > 1 && !wanted(s, demo)) continue;
    const auto& r = rows[demo];
    Errors e{demo, Eigen::VectorXd(r.size()), Eigen::VectorXd(r.size()), Eigen::VectorXd(r.size())};
    for (std::size_t j = 0; j < r.size(); ++j) {
      e.ts(j) = r[j][0], e.d_rads(j) = r[j][1], e.d_ms(j) = r[j][2];
    }
    figure.errors.push_back(std::move(e));
  }
  return figure;
}

/// Appends (t, r) to the matrix `m` (T x 4).
void append_row(Eigen::MatrixXd& m, const std::vector<std::string>& f, const std::string& where) {
  m.conservativeResize(m.rows() + 1, 4);
  m.row(m.rows() - 1) << to_number(f[4], where), to_number(f[6], where), to_number(f[7], where),
      to_number(f[8], where);
}

/// The query of a --difference-vectors file to draw: the one it holds, or the --demo among them.
const Differences& pick_query(const std::vector<Differences>& queries, const std::string& name,
                              const ReadSettings& s) {
  std::vector<std::string> names;
  for (const Differences& d : queries) {
    if (queries.size() == 1 || (!s.demos.empty() && wanted(s, d.query))) return d;
    names.push_back(d.query);
  }
  throw UsageError(
      fmt::format("{} holds the difference vectors of {} queries ({}): pick one with "
                  "--demo QUERY",
                  name, queries.size(), io::name_list(names)));
}

Figure read_differences(const std::string& text, const std::string& name, const ReadSettings& s,
                        std::vector<std::string>& names) {
  std::vector<Differences> queries;
  for_each_row(text, name, 9, [&](const std::vector<std::string>& f, const std::string& where) {
    if (queries.empty() || queries.back().query != f[0])
      queries.push_back({f[0], f[1], {}, {}, {}});
    Differences& d = queries.back();
    if (f[2] == "model") {
      append_row(d.model, f, where);
    } else if (f[2] == "demo") {
      if (d.demo_names.empty() || d.demo_names.back() != f[3]) {
        d.demo_names.push_back(f[3]);
        d.demos.emplace_back(0, 4);
      }
      append_row(d.demos.back(), f, where);
    } else {
      throw DataError(where,
                      fmt::format("kind '{}' is neither demo nor model", detail::printable(f[2])));
    }
  });
  if (queries.empty()) throw DataError(name, "holds no difference vectors");
  for (const Differences& d : queries) names.push_back(d.query);
  Figure figure;
  figure.differences.push_back(pick_query(queries, name, s));
  return figure;
}

/// A trajectory as drawn: positions scaled, quaternions sign-continuous.
Motion motion_of(Trajectory traj, const ReadSettings& s) {
  if (s.position_scale != 1.0) cli::scale_positions(traj, s.position_scale);
  make_sign_continuous(traj.qs);
  std::string label = traj.name;
  return {std::move(label), std::move(traj)};
}

Figure read_dmps(const std::string& text, const std::string& name, const ReadSettings& s,
                 std::vector<std::string>& names) {
  const io::DmpFile file = io::parse_dmp_json(text, name);
  RunOptions run;
  run.dt = s.dt;
  Figure figure;
  for (const CartesianDmp& dmp : file.dmps) {
    names.push_back(dmp.name);
    if (file.dmps.size() > 1 && !wanted(s, dmp.name)) continue;
    try {
      figure.motions.push_back(motion_of(rollout(dmp, run), s));
    } catch (const UsageError& e) {  // too long a rollout at --dt: the file's tau, as cdmp-run says
      throw DataError(fmt::format("{}: DMP '{}'", name, detail::printable(dmp.name)), e.what());
    }
    if (const auto what = cli::rollout_overflow(figure.motions.back().traj)) {
      throw DataError(name, *what + ": its start, goal, start velocity or weights are too large");
    }
  }
  return figure;
}

Figure read_motions(Database db, const ReadSettings& s, cli::InputNotes& notes,
                    std::vector<std::string>& names) {
  Figure figure;
  for (Trajectory& traj : db) {
    names.push_back(traj.name);
    if (db.size() > 1 && !wanted(s, traj.name)) continue;
    notes.inspect(traj);
    figure.motions.push_back(motion_of(std::move(traj), s));
  }
  return figure;
}

/// The first bytes of a file (empty when it cannot be opened: the reader then says why).
std::string head_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string head(static_cast<std::size_t>(kHeadBytes), '\0');
  in.read(head.data(), kHeadBytes);
  head.resize(static_cast<std::size_t>(std::max<std::streamsize>(in.gcount(), 0)));
  return head;
}

}  // namespace

InputKind detect_kind(std::string_view head) {
  head = io::without_utf8_bom(head);
  const std::size_t first = head.find_first_not_of(" \t\r\n");
  if (first != std::string_view::npos && head[first] == '{') return InputKind::dmps;
  const auto lines = data_lines(head);
  if (lines.empty()) return InputKind::trajectories;
  const std::string_view header = lines.front().second;
  if (header == kPerSample || header == kPerSampleDemos) return InputKind::per_sample;
  if (header == kDifferences) return InputKind::differences;
  return InputKind::trajectories;
}

Figure read_input(const std::string& path, const ReadSettings& s, cli::InputNotes& notes,
                  std::vector<std::string>& names) {
  const std::string name = io::display_name(path);
  // stdin is read once, whole (refused where a stream's reader would refuse it, as /dev/zero);
  // a file's head tells its kind and its reader opens it again.
  const std::string bytes = path == "-" ? io::read_whole_input(path) : std::string();
  const InputKind kind = detect_kind(path == "-" ? std::string_view(bytes) : head_of(path));
  if (kind == InputKind::trajectories) {
    return read_motions(path == "-" ? io::read_trajectories_from_bytes(bytes, name, s.read)
                                    : io::read_trajectories(path, s.read),
                        s, notes, names);
  }
  const std::string text = path == "-" ? bytes : io::read_whole_input(path);
  if (kind == InputKind::dmps) return read_dmps(text, name, s, names);
  if (kind == InputKind::per_sample) return read_per_sample(text, name, s, names);
  return read_differences(text, name, s, names);
}

}  // namespace cdmp::tools::cdmp_plot
