// lwr-generalize: see man/lwr-generalize.1; the tool itself is cdmp::tools::lwr_generalize_main in
// the library.
#include "common/tools.hpp"

int main(int argc, char** argv) { return cdmp::tools::lwr_generalize_main(argc, argv); }
