// cdmp-plot's parts in-process (tools/cdmp-plot/): the kind of an input told by its first bytes,
// the views each kind gets, and the gnuplot script: names quoted for gnuplot, one data block per
// curve, one plot per panel.
#include <catch2/catch.hpp>
#include <string>

#include "cdmp-plot/figure.hpp"
#include "cdmp-plot/inputs.hpp"
#include "cdmp/error.hpp"

using namespace cdmp::tools::cdmp_plot;
using Catch::Matchers::Contains;

namespace {

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

Motion straight_line(const std::string& label) {
  cdmp::Trajectory traj;
  traj.name = label;
  traj.ts = Eigen::VectorXd::LinSpaced(5, 0.0, 1.0);
  traj.ps = cdmp::MatrixX3::Zero(5, 3);
  traj.ps.col(0) = traj.ts;
  traj.qs.assign(5, cdmp::quat_identity());
  return {label, traj};
}

}  // namespace

TEST_CASE("cdmp-plot tells an input's kind by its first bytes", "[plot]") {
  CHECK(detect_kind("{\n  \"format\": \"cdmp-dmp\"") == InputKind::dmps);
  CHECK(detect_kind("\xEF\xBB\xBF  {") == InputKind::dmps);
  CHECK(detect_kind("# quat-diff 0.1.0\n# command: x\nt,d_rad,d_m\n0,0,0\n") ==
        InputKind::per_sample);
  CHECK(detect_kind("demo,t,d_rad,d_m\r\na,0,0,0\r\n") == InputKind::per_sample);
  CHECK(detect_kind("query,nearest,kind,name,t,phase,qlog_x,qlog_y,qlog_z\n") ==
        InputKind::differences);
  CHECK(detect_kind("t,px,py,pz,qw,qx,qy,qz\n") == InputKind::trajectories);
  CHECK(detect_kind("t,d_rad,d_m,extra\n") == InputKind::trajectories);
  CHECK(detect_kind("\x89HDF\r\n") == InputKind::trajectories);
  CHECK(detect_kind("") == InputKind::trajectories);
}

TEST_CASE("cdmp-plot's default views follow the kinds read", "[plot]") {
  Figure f;
  f.motions.push_back(straight_line("a"));
  CHECK(default_views(f) ==
        std::vector<View>{View::position, View::quaternion, View::angle, View::speed});
  CHECK_NOTHROW(check_views(f, {View::path}));
  CHECK_THROWS_AS(check_views(f, {View::error}), cdmp::UsageError);
  CHECK_THROWS_AS(check_views(f, {View::difference}), cdmp::UsageError);
  CHECK_THROWS_AS(check_views(Figure{}, {View::position}), cdmp::UsageError);
}

TEST_CASE("cdmp-plot's script: a data block per curve, a plot per panel, names quoted", "[plot]") {
  Figure f;
  f.motions.push_back(straight_line("it's"));
  f.motions.push_back(straight_line("b"));
  ScriptOptions o;
  o.terminal = Terminal::svg;
  o.width = 640;
  o.height = 480;
  o.title = "t'";
  o.output = "out.svg";
  const std::string script = gnuplot_script(f, {View::position, View::path}, o);
  CHECK_THAT(script, Contains("set terminal svg size 640,480"));
  CHECK_THAT(script, Contains("set output 'out.svg'\n"));
  CHECK_THAT(script, Contains("set multiplot title 't'''\n"));
  CHECK_THAT(script, Contains("title 'it''s'"));
  CHECK(count(script, "<< EOD\n") == 2);
  CHECK(count(script, "\nplot ") == 4);   // three positions, the top view
  CHECK(count(script, "\nsplot ") == 1);  // the 3-D path
  // The third sample of the line x = t: t 0.5, p (0.5, 0, 0), q identity, angles 0.
  CHECK_THAT(script, Contains("\n0.5 0.5 0 0 1 0 0 0 0 0 "));
}
