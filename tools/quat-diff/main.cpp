// quat-diff: see man/quat-diff.1; the tool itself is cdmp::tools::quat_diff_main.
#include "common/tools.hpp"

int main(int argc, char** argv) { return cdmp::tools::quat_diff_main(argc, argv); }
