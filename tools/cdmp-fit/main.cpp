// cdmp-fit: see man/cdmp-fit.1; the tool itself is cdmp::tools::cdmp_fit (cdmp_fit.hpp).
#include "cdmp-fit/cdmp_fit.hpp"

int main(int argc, char** argv) {
  using namespace cdmp::tools::cdmp_fit;
  return cdmp::cli::run_main(kTool, argc, argv);
}
