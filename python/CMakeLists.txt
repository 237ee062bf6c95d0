# The Python module `cdmp` (pybind11) over cdmp::core and cdmp::io: src/*.cpp build the extension
# `cdmp._cdmp`; cdmp/ holds the package around it (__init__.py, the .pyi stub, py.typed). The
# build folder's python/ is a complete package, so the tests import it with
# PYTHONPATH=<build>/python; `cmake --install` puts it where the interpreter looks for packages.
#
# Not built under CDMP_SANITIZE: an ASan-instrumented extension loads into the uninstrumented
# interpreter only with libasan preloaded (LD_PRELOAD), which then reports the interpreter's own
# allocations as leaks. The binding calls the library that the asan preset tests through the tools
# and the unit tests; the dev and release presets build and test the module.
if(CDMP_SANITIZE)
  message(STATUS "cdmp Python module: skipped under CDMP_SANITIZE (an ASan extension needs "
                 "libasan preloaded into python3); the dev and release presets build and test it")
  return()
endif()

# numpy, pytest and matplotlib are needed at run time only (pybind11/numpy.h uses numpy's API
# through the interpreter); the module is built without them and the tests fail without them.
file(GLOB CDMP_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(cdmp_python MODULE ${CDMP_PYTHON_SOURCES})
target_link_libraries(cdmp_python PRIVATE cdmp::core cdmp_warnings)

# cdmp::io, over the shared libhdf5 when the tools link it statically (CDMP_STATIC_HDF5): Debian's
# libhdf5.a is not position-independent and cannot go into a shared module (nor, to be sure, are
# the other archives the tools take). Then the same sources
# are compiled once more, as target cdmp_io_shared_hdf5, each static HDF5 library replaced by the
# shared one beside it.
if(CDMP_STATIC_HDF5)
  # The shared libraries of HDF5 and of the ROS 2 recordings' readers (CDMP_ROSBAG_LIBRARIES),
  # each beside its archive.
  set(CDMP_PYTHON_HDF5)
  foreach(lib IN LISTS HDF5_LIBRARIES CDMP_ROSBAG_LIBRARIES)
    string(REGEX REPLACE "[.]a$" ".so" shared "${lib}")
    if(NOT shared STREQUAL lib AND EXISTS "${shared}")
      set(lib "${shared}")
    endif()
    list(APPEND CDMP_PYTHON_HDF5 "${lib}")
  endforeach()
  list(TRANSFORM CDMP_IO_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/ OUTPUT_VARIABLE CDMP_PYTHON_IO)
  add_library(cdmp_io_shared_hdf5 STATIC ${CDMP_PYTHON_IO})
  set_target_properties(cdmp_io_shared_hdf5 PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_include_directories(cdmp_io_shared_hdf5 PRIVATE ${HDF5_INCLUDE_DIRS})
  target_compile_definitions(cdmp_io_shared_hdf5 PRIVATE ${HDF5_DEFINITIONS})
  target_link_libraries(cdmp_io_shared_hdf5
    PUBLIC cdmp_core
    PRIVATE ${CDMP_PYTHON_HDF5} nlohmann_json::nlohmann_json ${CDMP_FMT} cdmp_warnings)
  target_link_libraries(cdmp_python PRIVATE cdmp_io_shared_hdf5)
else()
  target_link_libraries(cdmp_python PRIVATE cdmp::io)
endif()
set(CDMP_PYTHON_PACKAGE ${CMAKE_CURRENT_BINARY_DIR}/cdmp)
set_target_properties(cdmp_python PROPERTIES OUTPUT_NAME _cdmp
                      LIBRARY_OUTPUT_DIRECTORY ${CDMP_PYTHON_PACKAGE})
set(CDMP_PYTHON_FILES __init__.py __init__.pyi py.typed)
foreach(file IN LISTS CDMP_PYTHON_FILES)
  configure_file(cdmp/${file} ${CDMP_PYTHON_PACKAGE}/${file} COPYONLY)
endforeach()

# Installed into <prefix>/lib/python3.X/dist-packages for Debian's interpreter (its own packages
# are in dist-packages, and both /usr and /usr/local's are on its sys.path), site-packages for
# another one; relative to the prefix, so `cmake --install --prefix DIR` stays inside DIR.
# Derived anew at each configure (the interpreter found may change); the cache variable, when set,
# overrides it.
set(CDMP_PYTHON_PACKAGE_DIR "" CACHE STRING
    "Folder (relative to the prefix) into which the Python package cdmp is installed (default: lib/python3.X/dist-packages for Debian's Python, else site-packages)")
if(CDMP_PYTHON_PACKAGE_DIR)
  set(CDMP_PYTHON_SITE ${CDMP_PYTHON_PACKAGE_DIR})
elseif(Python3_SITEARCH MATCHES "dist-packages")
  set(CDMP_PYTHON_SITE lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
else()
  set(CDMP_PYTHON_SITE lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages)
endif()
install(TARGETS cdmp_python LIBRARY DESTINATION ${CDMP_PYTHON_SITE}/cdmp)
list(TRANSFORM CDMP_PYTHON_FILES PREPEND cdmp/)
install(FILES ${CDMP_PYTHON_FILES} DESTINATION ${CDMP_PYTHON_SITE}/cdmp)

# pytest, one CTest test per file of tests/ (so that ctest -j runs them side by side), and the
# example. They run the built tools (CDMP_BIN) to compare with their files to the last bit.
if(CDMP_BUILD_TESTS)
  file(GLOB CDMP_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/test-tmp)  # pytest makes only the last level
  set(CDMP_PYTHON_ENV
      "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}" "PYTHONDONTWRITEBYTECODE=1" "MPLBACKEND=Agg"
      "CDMP_BIN=${PROJECT_BINARY_DIR}" "CDMP_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
      "CDMP_CMAKE=${CMAKE_COMMAND}" "CDMP_PYTHON_SITE=${CDMP_PYTHON_SITE}")
  foreach(test IN LISTS CDMP_PYTHON_TESTS)
    get_filename_component(name ${test} NAME_WE)
    string(REGEX REPLACE "^test_" "" name ${name})
    add_test(NAME python.${name}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider -W error
                     --basetemp=${CMAKE_CURRENT_BINARY_DIR}/test-tmp/${name} ${test})
    set_tests_properties(python.${name} PROPERTIES ENVIRONMENT "${CDMP_PYTHON_ENV}" TIMEOUT 600)
  endforeach()
endif()
