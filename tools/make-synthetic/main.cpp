// make-synthetic: see man/make-synthetic.1; the tool itself is cdmp::tools::make_synthetic
// (make_synthetic.hpp).
#include "common/process_end.hpp"
#include "make-synthetic/make_synthetic.hpp"

int main(int argc, char** argv) {
  using namespace cdmp::tools::make_synthetic;
  cdmp::cli::end_process(cdmp::cli::run_main(kTool, argc, argv));
}
