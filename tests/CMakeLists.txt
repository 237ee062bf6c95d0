find_package(Catch2 2.13 REQUIRED)
include(Catch)

# Unit tests: one file per public header, all in one Catch2 binary.
file(GLOB CDMP_UNIT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
add_executable(cdmp_unit_tests ${CDMP_UNIT_TEST_SOURCES})
target_link_libraries(cdmp_unit_tests PRIVATE cdmp_tools_common Catch2::Catch2 cdmp_warnings ${HDF5_LIBRARIES})
# test_tools.cpp runs tools in-process (their libraries) and compares with the executables.
target_link_libraries(cdmp_unit_tests PRIVATE cdmp_tool_cdmp_fit cdmp_tool_lwr_generalize
                      cdmp_tool_quat_diff cdmp_tool_cdmp_plot)
add_dependencies(cdmp_unit_tests cdmp-fit)
# The HDF5 tests build malformed files with HDF5's C API, independently of the library's writer.
target_include_directories(cdmp_unit_tests SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(cdmp_unit_tests PRIVATE ${HDF5_DEFINITIONS})
target_compile_definitions(cdmp_unit_tests PRIVATE
  CDMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CDMP_BINARY_DIR="${PROJECT_BINARY_DIR}")
catch_discover_tests(cdmp_unit_tests TEST_PREFIX "unit."
  PROPERTIES ENVIRONMENT "CDMP_SOURCE_DIR=${PROJECT_SOURCE_DIR}")

# CLI tests: each tests/cli/<name>.sh runs the built tools by path and by pipe.
# The scripts get the tool folder, the source tree and a scratch folder through the environment.
file(GLOB CDMP_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(script IN LISTS CDMP_CLI_TESTS)
  get_filename_component(name ${script} NAME_WE)
  if(name STREQUAL "lib")
    continue()
  endif()
  add_test(NAME cli.${name} COMMAND bash ${script})
  set_tests_properties(cli.${name} PROPERTIES
    ENVIRONMENT "CDMP_BIN=${PROJECT_BINARY_DIR};CDMP_SOURCE_DIR=${PROJECT_SOURCE_DIR};CDMP_TMP=${CMAKE_CURRENT_BINARY_DIR}/cli-tmp/${name};CDMP_SANITIZED=$<BOOL:${CDMP_SANITIZE}>"
    TIMEOUT 300)
endforeach()
# The hostile matrix runs a few hundred tool runs, 100 MB inputs among them (slower under ASan).
if(TEST cli.hostile)
  set_tests_properties(cli.hostile PROPERTIES TIMEOUT 1500)
endif()
