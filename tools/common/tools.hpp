// The tools as library functions (GDAL apps style): each tools/<tool>/main.cpp only calls its
// function here, so the tools can also be run and tested in-process. Each returns the exit status
// (common/cli.hpp: 0 success, 1 the work failed, 2 usage error).
#pragma once

namespace cdmp::tools {

/// cdmp-fit: trajectories (CSV/HDF5 file or stdin) to a DMP parameter file (man/cdmp-fit.1).
int cdmp_fit_main(int argc, char** argv);

/// cdmp-run: a DMP parameter file to trajectories (CSV/HDF5) (man/cdmp-run.1).
int cdmp_run_main(int argc, char** argv);

/// make-synthetic: databases of synthetic demonstrations with known ground truth, and the exact
/// trajectory for any query (man/make-synthetic.1).
int make_synthetic_main(int argc, char** argv);

/// quat-diff: compare two trajectories (Eq. 9 and position distance); exit status like diff(1)
/// (man/quat-diff.1).
int quat_diff_main(int argc, char** argv);

/// lwr-generalize: DMP parameters for unseen queries from a database of demonstrations
/// (Kramberger 2016, Sec. IV) (man/lwr-generalize.1).
int lwr_generalize_main(int argc, char** argv);

}  // namespace cdmp::tools
