// cdmp-run: see man/cdmp-run.1; the tool itself is cdmp::tools::cdmp_run_main in the library.
#include "common/tools.hpp"

int main(int argc, char** argv) { return cdmp::tools::cdmp_run_main(argc, argv); }
