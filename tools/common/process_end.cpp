#include "common/process_end.hpp"

#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "common/sanitizers.hpp"

namespace cdmp::cli {

void end_process(int status) {
  std::cerr.flush();
  std::clog.flush();
  std::fflush(nullptr);
#ifdef CDMP_SANITIZED
  std::exit(status);
#else
  std::_Exit(status);
#endif
}

}  // namespace cdmp::cli
