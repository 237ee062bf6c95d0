// lwr-generalize: see man/lwr-generalize.1; the tool itself is cdmp::tools::lwr_generalize
// (lwr_generalize.hpp).
#include "lwr-generalize/lwr_generalize.hpp"

int main(int argc, char** argv) {
  using namespace cdmp::tools::lwr_generalize;
  return cdmp::cli::run_main(kTool, argc, argv);
}
