cmake_minimum_required(VERSION 3.25)
project(helmholtz_harness VERSION 0.1.0 DESCRIPTION "Helmholtz-cage magnetometer validation harness" LANGUAGES CXX)

# An optimised build unless the user asks otherwise: the performance goals are for the default build.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(HARNESS_BUILD_TESTS "Build the Catch2 tests" ON)
option(HARNESS_BUILD_BENCH "Build the Google Benchmark programs (needs libbenchmark-dev)" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(HarnessWarnings)
include(HarnessDependencies)
include(GNUInstallDirs)

# Where the bundled data (magnetic models) live, in the build tree and after `cmake --install`.
set(HARNESS_SOURCE_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(HARNESS_INSTALL_DATA_DIR ${CMAKE_INSTALL_FULL_DATADIR}/helmholtz-harness)

# Dependencies point one way, down this list's reverse: harness -> runner -> reports -> analysis -> metrology,
# store, cage, sensors, scenarios -> calib -> common (docs/architecture.md).
foreach(folder common tools/wmm_convert calib calib_io metrology scenarios cage sensors store analysis reports runner
               doctor harness)
  add_subdirectory(${folder})
endforeach()

if(HARNESS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HARNESS_BUILD_BENCH AND benchmark_FOUND)
  add_subdirectory(bench)
endif()
