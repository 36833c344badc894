cmake_minimum_required(VERSION 3.25)
project(mrs VERSION 0.1.0 DESCRIPTION "MRS: the Multiple Robot Simulation runtime" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(MRS_WERROR "Treat warnings as errors" OFF)
option(MRS_BUILD_TESTS "Build the test suite" ON)
option(MRS_BUILD_BENCH "Build the benchmark programs" OFF)
set(MRS_SANITIZE "" CACHE STRING "Sanitizers: empty, 'address;undefined' or 'thread'")

find_program(MRS_CCACHE ccache)
if(MRS_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${MRS_CCACHE})
endif()

if(NOT CMAKE_RUNTIME_OUTPUT_DIRECTORY)
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endif()

include(cmake/MrsWarnings.cmake)

find_package(Threads REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(yaml-cpp REQUIRED)

add_subdirectory(core)
add_subdirectory(actors)
add_subdirectory(deduction)
add_subdirectory(app)

if(MRS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(MRS_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
