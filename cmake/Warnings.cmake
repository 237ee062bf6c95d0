# Warnings and sanitizers as INTERFACE targets, linked by every target of the project.
# No -Wnull-dereference: at -O3 it fires inside Eigen on dynamic-size vectors (false positives).
add_library(cdmp_warnings INTERFACE)
target_compile_options(cdmp_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual
  -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
if(CDMP_WARNINGS_AS_ERRORS)
  target_compile_options(cdmp_warnings INTERFACE -Werror)
endif()
# GCC 12 with ASan/UBSan instrumentation at -O1 reports std::function inside <regex> as maybe
# uninitialized (a false positive of the instrumented code); the uninstrumented builds keep it.
if(CDMP_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(cdmp_warnings INTERFACE -Wno-maybe-uninitialized)
endif()

add_library(cdmp_sanitizers INTERFACE)
if(CDMP_SANITIZE)
  # float-cast-overflow (a double out of an integer's range, cast) is part of clang's
  # "undefined" but not of GCC's: named, so the GCC build checks it too (fuzz-hdf5 found one).
  target_compile_options(cdmp_sanitizers INTERFACE
    -fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined,float-cast-overflow)
  target_link_options(cdmp_sanitizers INTERFACE -fsanitize=address,undefined,float-cast-overflow)
endif()
