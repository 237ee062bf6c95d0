// cdmp-plot: see man/cdmp-plot.1; the tool itself is cdmp::tools::cdmp_plot (cdmp_plot.hpp).
#include "cdmp-plot/cdmp_plot.hpp"
#include "common/process_end.hpp"

int main(int argc, char** argv) {
  using namespace cdmp::tools::cdmp_plot;
  cdmp::cli::end_process(cdmp::cli::run_main(kTool, argc, argv));
}
