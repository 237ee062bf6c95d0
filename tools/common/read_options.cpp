#include "common/read_options.hpp"

#include <fmt/format.h>

#include "cdmp/io/file.hpp"
#include "common/cli.hpp"

namespace cdmp::cli {

io::ReadOptions ReadArgs::options(NormalizationReport* normalized) const {
  io::ReadOptions read;
  read.quat_order = quat_order;
  read.validation.norm_tolerance = norm_tolerance;
  read.validation.normalized = normalized;
  return read;
}

void add_read_options(CLI::App& app, ReadArgs& args) {
  add_quat_order_option(app, args.quat_order);
  add_number_option(app, "--norm-tolerance", args.norm_tolerance,
                    "quaternions of input trajectories within this of unit norm (| |q| - 1 | <= "
                    "TOL) are normalized, with a note on stderr; beyond it they are an error",
                    "TOL", CLI::NonNegativeNumber);
}

void note_normalized(std::ostream& err, const std::string& tool, const std::string& input,
                     const NormalizationReport& report) {
  if (report.count == 0) return;
  err << fmt::format("{}: note: {}: {} quaternion{} normalized (largest | |q| - 1 | {:.2g})\n",
                     tool, io::display_name(input), report.count, report.count == 1 ? "" : "s",
                     report.largest);
}

}  // namespace cdmp::cli
