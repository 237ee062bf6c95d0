// cdmp-run: see man/cdmp-run.1; the tool itself is cdmp::tools::cdmp_run (cdmp_run.hpp).
#include "cdmp-run/cdmp_run.hpp"

int main(int argc, char** argv) {
  using namespace cdmp::tools::cdmp_run;
  return cdmp::cli::run_main(kTool, argc, argv);
}
