// fit_file TRAJECTORIES OUT.json: fits a DMP to every demo of a trajectory file (CSV or HDF5)
// and writes them as one DMP parameter file, through cdmp::io. Errors go to stderr, exit 1.
#include <cdmp/error.hpp>
#include <cdmp/fit.hpp>
#include <cdmp/io/dmp_json.hpp>
#include <cdmp/io/trajectory_io.hpp>
#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: fit_file TRAJECTORIES OUT.json\n");
    return 2;
  }
  try {
    const cdmp::Database db = cdmp::io::read_trajectories(argv[1]);
    cdmp::io::DmpFile file;
    for (const cdmp::Trajectory& demo : db) file.dmps.push_back(cdmp::fit(demo, {}));
    cdmp::io::write_dmp_json(argv[2], file);
    std::printf("%zu DMPs\n", file.dmps.size());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fit_file: %s\n", e.what());
    return 1;
  }
  return 0;
}
