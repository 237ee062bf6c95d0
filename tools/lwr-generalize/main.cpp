// lwr-generalize: see man/lwr-generalize.1; the tool itself is cdmp::tools::lwr_generalize
// (lwr_generalize.hpp).
#include "common/process_end.hpp"
#include "lwr-generalize/lwr_generalize.hpp"

int main(int argc, char** argv) {
  using namespace cdmp::tools::lwr_generalize;
  cdmp::cli::end_process(cdmp::cli::run_main(kTool, argc, argv));
}
