// cdmp-fit: see man/cdmp-fit.1; the tool itself is cdmp::tools::cdmp_fit (cdmp_fit.hpp).
#include "cdmp-fit/cdmp_fit.hpp"
#include "common/process_end.hpp"

int main(int argc, char** argv) {
  using namespace cdmp::tools::cdmp_fit;
  cdmp::cli::end_process(cdmp::cli::run_main(kTool, argc, argv));
}
