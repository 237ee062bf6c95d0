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
option(CDMP_BUILD_PYTHON "Build the Python module cdmp (python/) when pybind11 is found" ON)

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
# HDF5's C library only: the C++ one builds its constant objects in static constructors, which set
# up libhdf5 at the start of every tool (src/io/hdf5_detail.hpp).
find_package(HDF5 REQUIRED COMPONENTS C)
if(CDMP_STATIC_HDF5)
  # Its compression libraries too, where their archives are installed (Debian: zlib1g-dev,
  # libaec-dev): two shared libraries fewer to load at every start (libsz needs libaec).
  set(CDMP_HDF5_LIBRARIES)
  foreach(lib IN LISTS HDF5_LIBRARIES)
    string(REGEX REPLACE "/lib(z|sz)[.]so$" "/lib\\1.a" archive "${lib}")
    if(NOT archive STREQUAL lib AND EXISTS "${archive}")
      set(lib "${archive}")
      if(lib MATCHES "/libsz[.]a$")
        string(REGEX REPLACE "libsz[.]a$" "libaec.a" aec "${lib}")
        if(EXISTS "${aec}")
          list(APPEND lib "${aec}")
        endif()
      endif()
    endif()
    list(APPEND CDMP_HDF5_LIBRARIES ${lib})
  endforeach()
  set(HDF5_LIBRARIES ${CDMP_HDF5_LIBRARIES})
endif()

# The libraries of the ROS 2 recordings' readers: the decompressors of MCAP chunks (zstd, lz4
# frames), the CRC-32 of their data (zlib) and SQLite for the .db3 files, linked from their
# archives (Debian: libzstd-dev, liblz4-dev, zlib1g-dev, libsqlite3-dev) so that no tool loads
# four more shared libraries at every start; their shared libraries where no archive is installed.
set(CDMP_ROSBAG_LIBRARIES)
foreach(lib zstd lz4 z sqlite3)
  find_library(CDMP_LIB_${lib} NAMES lib${lib}.a ${lib} REQUIRED)
  list(APPEND CDMP_ROSBAG_LIBRARIES ${CDMP_LIB_${lib}})
endforeach()

# fmt as headers only: no libfmt.so for the tools to load and bind when they start (issue 18).
set(CDMP_FMT fmt::fmt-header-only)

# The tools link the C++ runtime statically (libstdc++ and libgcc): binding libstdc++'s symbols
# was the largest part of the dynamic loader's work at each start (bench/README.md, "Start-up").
# Not under the sanitizers, whose runtimes expect the shared libstdc++.
option(CDMP_STATIC_RUNTIME "Link libstdc++ and libgcc into the tools (faster start-up)" ON)
set(CDMP_TOOL_LINK_OPTIONS)
if(CDMP_STATIC_RUNTIME AND NOT CDMP_SANITIZE)
  set(CDMP_TOOL_LINK_OPTIONS -static-libstdc++ -static-libgcc)
endif()

# Three layers, one direction (ARCHITECTURE.md): core <- io <- tools/common <- tools. Each target
# lists its sources; tests/cli/layers.sh fails when an #include points the wrong way.

# cdmp::core, the maths: Eigen in its public headers, fmt privately for messages.
set(CDMP_CORE_SOURCES
  src/core/alignment.cpp
  src/core/basis.cpp src/core/coefficient_model.cpp src/core/compare.cpp src/core/correlate.cpp
  src/core/differentiate.cpp
  src/core/dmp.cpp src/core/gaussian_process.cpp
  src/core/evaluate.cpp src/core/fit.cpp src/core/gaussian_kernels.cpp src/core/generalize.cpp
  src/core/lwr.cpp src/core/min_jerk.cpp src/core/orientation_method.cpp
  src/core/prepared_database.cpp src/core/quaternion.cpp src/core/rollout.cpp
  src/core/plausibility.cpp src/core/smoothing.cpp src/core/synthetic.cpp
  src/core/trajectory.cpp)
add_library(cdmp_core STATIC ${CDMP_CORE_SOURCES})
add_library(cdmp::core ALIAS cdmp_core)
set_target_properties(cdmp_core PROPERTIES OUTPUT_NAME cdmp-core EXPORT_NAME core
                      POSITION_INDEPENDENT_CODE ON)
target_include_directories(cdmp_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(cdmp_core PUBLIC Eigen3::Eigen PRIVATE ${CDMP_FMT} $<BUILD_INTERFACE:nanoflann::nanoflann>
                      $<BUILD_INTERFACE:cdmp_warnings>)
target_link_libraries(cdmp_core PUBLIC $<BUILD_INTERFACE:cdmp_sanitizers>)

# cdmp::io, the file formats: core plus HDF5, nlohmann-json and fmt, all private.
set(CDMP_IO_SOURCES
  src/io/columns.cpp src/io/csv.cpp src/io/dmp_json.cpp src/io/file.cpp src/io/hdf5.cpp
  src/io/inputs.cpp src/io/mcap.cpp src/io/npy.cpp src/io/robomimic.cpp src/io/ros_poses.cpp
  src/io/rosbag_sqlite.cpp src/io/trajectory_io.cpp)
add_library(cdmp_io STATIC ${CDMP_IO_SOURCES})
add_library(cdmp::io ALIAS cdmp_io)
set_target_properties(cdmp_io PROPERTIES OUTPUT_NAME cdmp-io EXPORT_NAME io
                      POSITION_INDEPENDENT_CODE ON)
target_include_directories(cdmp_io PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(cdmp_io PRIVATE ${HDF5_DEFINITIONS})
target_link_libraries(cdmp_io
  PUBLIC cdmp_core
  PRIVATE ${HDF5_LIBRARIES} ${CDMP_ROSBAG_LIBRARIES} nlohmann_json::nlohmann_json ${CDMP_FMT}
          $<BUILD_INTERFACE:cdmp_warnings>)

# tools/common: CLI11, run_main, the options the tools share, provenance, progress and every
# process-wide matter (the HDF5 deadline's signal handlers, the allocator's tuning). Not installed.
add_library(cdmp_tools_common STATIC
  tools/common/allocator.cpp tools/common/cli.cpp tools/common/fit_options.cpp
  tools/common/input_notes.cpp tools/common/read_options.cpp
  tools/common/hdf5_deadline.cpp tools/common/numbers.cpp tools/common/output_safety.cpp
  tools/common/process_end.cpp)
target_include_directories(cdmp_tools_common PUBLIC ${PROJECT_SOURCE_DIR}/tools
                           ${PROJECT_BINARY_DIR}/include)
target_link_libraries(cdmp_tools_common
  PUBLIC cdmp_io CLI11::CLI11 ${CDMP_FMT} nlohmann_json::nlohmann_json PRIVATE cdmp_warnings)

# Version header: the project version and the library versions, for --version.
configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/include/cdmp/version.hpp @ONLY)

# Man pages: section 1 per tool, section 5 for the file formats.
file(GLOB CDMP_MAN1 CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/man/*.1)
file(GLOB CDMP_MAN5 CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/man/*.5)

# One folder per tool: tools/<name>/ holds the tool's code (a library, so tests can run the tool
# in-process) and its thin main.cpp.
set(CDMP_TOOLS cdmp-fit cdmp-run lwr-generalize quat-diff make-synthetic cdmp-plot)
foreach(tool IN LISTS CDMP_TOOLS)
  string(REPLACE "-" "_" code ${tool})
  add_library(cdmp_tool_${code} STATIC tools/${tool}/${code}.cpp)
  target_link_libraries(cdmp_tool_${code} PUBLIC cdmp_tools_common PRIVATE cdmp_warnings)
  add_executable(${tool} tools/${tool}/main.cpp)
  target_link_libraries(${tool} PRIVATE cdmp_tool_${code} cdmp_warnings)
  target_link_options(${tool} PRIVATE ${CDMP_TOOL_LINK_OPTIONS})
  install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()
# cdmp-plot's inputs, its figure and the gnuplot child it runs, beside cdmp_plot.cpp.
target_sources(cdmp_tool_cdmp_plot PRIVATE tools/cdmp-plot/figure.cpp tools/cdmp-plot/inputs.cpp
               tools/cdmp-plot/gnuplot.cpp)

# The libraries as a package: headers, cdmp::core and cdmp::io, a CMake config
# (find_package(cdmp)) and pkg-config files (cdmp-core, cdmp-io). tests/cli/downstream.sh builds
# a project against them.
include(CMakePackageConfigHelpers)
install(TARGETS cdmp_core cdmp_io EXPORT cdmpTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/cdmp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(CDMP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/cdmp)
install(EXPORT cdmpTargets NAMESPACE cdmp:: FILE cdmpTargets.cmake DESTINATION ${CDMP_CMAKE_DIR})
configure_package_config_file(cmake/cdmpConfig.cmake.in ${PROJECT_BINARY_DIR}/cdmpConfig.cmake
                              INSTALL_DESTINATION ${CDMP_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cdmpConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cdmpConfig.cmake ${PROJECT_BINARY_DIR}/cdmpConfigVersion.cmake
        DESTINATION ${CDMP_CMAKE_DIR})
list(JOIN HDF5_LIBRARIES " " CDMP_IO_PC_LIBS)
list(JOIN CDMP_ROSBAG_LIBRARIES " " CDMP_IO_PC_ROSBAG)
string(APPEND CDMP_IO_PC_LIBS " ${CDMP_IO_PC_ROSBAG}")
string(APPEND CDMP_IO_PC_LIBS " -lfmt")
# The prefix relative to the pkg-config folder, so that the files hold for any install prefix.
file(RELATIVE_PATH CDMP_PC_UP /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" CDMP_PC_UP "${CDMP_PC_UP}")
foreach(pc cdmp-core cdmp-io)
  configure_file(cmake/${pc}.pc.in ${PROJECT_BINARY_DIR}/${pc}.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/${pc}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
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

# The system's Python: the one Debian's python3-* packages (numpy, pybind11, pytest, matplotlib)
# belong to, found in the system folders rather than as the first python3 on PATH or an active
# virtualenv (a pyenv shim, a venv: without those packages). -DPython3_EXECUTABLE=... chooses
# another one.
set(Python3_FIND_VIRTUALENV STANDARD)
set(CMAKE_FIND_USE_SYSTEM_ENVIRONMENT_PATH OFF)
if(CDMP_BUILD_PYTHON)
  find_package(Python3 COMPONENTS Interpreter Development.Module)
else()
  find_package(Python3 COMPONENTS Interpreter)
endif()
unset(CMAKE_FIND_USE_SYSTEM_ENVIRONMENT_PATH)

# `cmake --build <build> --target completions` regenerates completions/ from the built tools.
if(Python3_Interpreter_FOUND)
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
  # `--target man-options` rewrites the OPTIONS section of every man/<tool>.1 the same way.
  add_custom_target(man-options
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/gen-man-options.py
            --pages ${PROJECT_SOURCE_DIR}/man --out ${PROJECT_SOURCE_DIR}/man ${CDMP_TOOL_FILES}
    DEPENDS ${CDMP_TOOLS}
    COMMENT "Regenerating the OPTIONS sections of man/ from the tools' option tables" VERBATIM)
endif()

if(CDMP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CDMP_FUZZ)
  # The library itself gets coverage instrumentation, so the fuzzer sees into the readers.
  target_compile_options(cdmp_core PRIVATE -fsanitize=fuzzer-no-link)
  target_compile_options(cdmp_io PRIVATE -fsanitize=fuzzer-no-link)
  add_subdirectory(fuzz)
endif()
if(CDMP_BUILD_PYTHON AND Python3_Development.Module_FOUND)
  find_package(pybind11 2.10 CONFIG)
  if(pybind11_FOUND)
    add_subdirectory(python)
  else()
    message(STATUS "cdmp Python module: not built (pybind11 not found; Debian: pybind11-dev)")
  endif()
elseif(CDMP_BUILD_PYTHON)
  message(STATUS "cdmp Python module: not built (no Python 3 development files found)")
endif()
if(CDMP_BUILD_BENCH AND EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
