// cdmp-fit: see man/cdmp-fit.1; the tool itself is cdmp::tools::cdmp_fit_main in the library.
#include "common/tools.hpp"

int main(int argc, char** argv) { return cdmp::tools::cdmp_fit_main(argc, argv); }
