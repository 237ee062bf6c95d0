// cdmp-run: see man/cdmp-run.1; the tool itself is cdmp::tools::cdmp_run (cdmp_run.hpp).
#include "cdmp-run/cdmp_run.hpp"
#include "common/process_end.hpp"

int main(int argc, char** argv) {
  using namespace cdmp::tools::cdmp_run;
  cdmp::cli::end_process(cdmp::cli::run_main(kTool, argc, argv));
}
