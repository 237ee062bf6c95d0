// quat-diff: see man/quat-diff.1; the tool itself is cdmp::tools::quat_diff (quat_diff.hpp).
#include "common/process_end.hpp"
#include "quat-diff/quat_diff.hpp"

int main(int argc, char** argv) {
  using namespace cdmp::tools::quat_diff;
  cdmp::cli::end_process(cdmp::cli::run_main(kTool, argc, argv));
}
