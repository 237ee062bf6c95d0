cmake_minimum_required(VERSION 3.25)
project(cdmp VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Cartesian DMPs with unit-quaternion orientation and LWR generalization")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

# Use ccache when it is installed (optional: it only speeds up rebuilds).
find_program(CDMP_CCACHE ccache)
if(CDMP_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CDMP_CCACHE})
endif()

option(CDMP_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(CDMP_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(CDMP_BUILD_TESTS "Build the test suite" ON)
option(CDMP_BUILD_BENCH "Build the benchmarks" ON)
option(CDMP_FUZZ "Build the libFuzzer targets of the readers (clang)" OFF)

include(GNUInstallDirs)
include(cmake/Warnings.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.9 REQUIRED)
find_package(fmt REQUIRED)
find_package(nanoflann REQUIRED)  # header-only k-d tree of lwr::QueryIndex
# Debian's shared libhdf5 pulls in libcurl and its TLS and Kerberos stack (41 shared libraries in
# all): loading them cost each tool about 25 ms of CPU before main(), measured with
# `perf stat cdmp-fit --version`; linked statically, the tools load 10 and start in about 10 ms,
# which is what a pipeline of three tools on a short trajectory pays.
option(CDMP_STATIC_HDF5 "Link HDF5 statically (faster start-up of every tool)" ON)
if(CDMP_STATIC_HDF5)
  set(HDF5_USE_STATIC_LIBRARIES ON)
endif()
find_package(HDF5 REQUIRED COMPONENTS C CXX)

# The core library: every .cpp under src/ (one file per concept, see include/cdmp/).
file(GLOB_RECURSE CDMP_CORE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
add_library(cdmp_core STATIC ${CDMP_CORE_SOURCES})
add_library(cdmp::core ALIAS cdmp_core)
target_include_directories(cdmp_core
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
         $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(cdmp_core PRIVATE ${HDF5_DEFINITIONS})
target_link_libraries(cdmp_core
  PUBLIC Eigen3::Eigen fmt::fmt CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE ${HDF5_LIBRARIES} nanoflann::nanoflann cdmp_warnings)
target_link_libraries(cdmp_core PUBLIC cdmp_sanitizers)

# Version header: the project version and the library versions, for --version.
configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/include/cdmp/version.hpp @ONLY)

# Man pages: section 1 per tool, section 5 for the file formats.
file(GLOB CDMP_MAN1 CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/man/*.1)
file(GLOB CDMP_MAN5 CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/man/*.5)

# One thin executable per tool: tools/<name>/main.cpp.
set(CDMP_TOOLS cdmp-fit cdmp-run lwr-generalize quat-diff make-synthetic)
foreach(tool IN LISTS CDMP_TOOLS)
  if(EXISTS ${PROJECT_SOURCE_DIR}/tools/${tool}/main.cpp)
    add_executable(${tool} tools/${tool}/main.cpp)
    target_link_libraries(${tool} PRIVATE cdmp::core cdmp_warnings)
    install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()

install(FILES ${CDMP_MAN1} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES ${CDMP_MAN5} DESTINATION ${CMAKE_INSTALL_MANDIR}/man5)

# Shell completions (generated from the tools' option tables, committed under completions/), in
# the folders bash-completion, zsh and fish search. bash-completion loads completions/<tool>.
foreach(tool IN LISTS CDMP_TOOLS)
  if(TARGET ${tool})
    install(FILES completions/${tool}.bash RENAME ${tool}
            DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)
    install(FILES completions/_${tool} DESTINATION ${CMAKE_INSTALL_DATADIR}/zsh/site-functions)
    install(FILES completions/${tool}.fish
            DESTINATION ${CMAKE_INSTALL_DATADIR}/fish/vendor_completions.d)
  endif()
endforeach()

# `cmake --build <build> --target completions` regenerates completions/ from the built tools.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  set(CDMP_TOOL_FILES)
  foreach(tool IN LISTS CDMP_TOOLS)
    if(TARGET ${tool})
      list(APPEND CDMP_TOOL_FILES $<TARGET_FILE:${tool}>)
    endif()
  endforeach()
  add_custom_target(completions
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/gen-completions.py
            --out ${PROJECT_SOURCE_DIR}/completions ${CDMP_TOOL_FILES}
    DEPENDS ${CDMP_TOOLS}
    COMMENT "Regenerating completions/ from the tools' option tables" VERBATIM)
endif()

if(CDMP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CDMP_FUZZ)
  # The library itself gets coverage instrumentation, so the fuzzer sees into the readers.
  target_compile_options(cdmp_core PRIVATE -fsanitize=fuzzer-no-link)
  add_subdirectory(fuzz)
endif()
if(CDMP_BUILD_BENCH AND EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
