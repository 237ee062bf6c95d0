// make-synthetic: see man/make-synthetic.1; the tool itself is cdmp::tools::make_synthetic_main.
#include "common/tools.hpp"

int main(int argc, char** argv) { return cdmp::tools::make_synthetic_main(argc, argv); }
