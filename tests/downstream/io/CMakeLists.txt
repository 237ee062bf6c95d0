# A project that reads and writes cdmp's files through an installed cdmp: cdmp::io.
cmake_minimum_required(VERSION 3.25)
project(cdmp_downstream_io LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(cdmp 0.1 REQUIRED)
add_executable(fit_file main.cpp)
target_link_libraries(fit_file PRIVATE cdmp::io)
