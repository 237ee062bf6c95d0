# A project that uses only the maths of an installed cdmp: find_package(cdmp), link cdmp::core.
# tests/cli/downstream.sh builds it and checks that it needs neither HDF5 nor CLI11.
cmake_minimum_required(VERSION 3.25)
project(cdmp_downstream_core LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(cdmp 0.1 REQUIRED)
add_executable(fit_and_run main.cpp)
target_link_libraries(fit_and_run PRIVATE cdmp::core)
