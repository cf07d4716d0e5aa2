# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.25)
project(helmholtz_harness VERSION 0.1.0 DESCRIPTION "Helmholtz-cage magnetometer validation harness" LANGUAGES CXX)

# An optimised build unless the user asks otherwise: the performance goals are for the default build. A parent
# project that adds this one with add_subdirectory keeps its own build type.
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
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

# Sanitizer builds (.ci/run): HARNESS_SANITIZE=address (ASan + UBSan, float-cast-overflow added: GCC's
# `undefined` leaves it out) or thread (TSan). HARNESS_FUZZ=ON (clang++ only; fuzz/run.sh): the libFuzzer
# targets of fuzz/, every library instrumented for them.
set(HARNESS_SANITIZE "" CACHE STRING "address | thread | empty")
option(HARNESS_FUZZ "Build the libFuzzer targets of fuzz/ (clang++)" OFF)
if(HARNESS_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
elseif(HARNESS_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(NOT HARNESS_SANITIZE STREQUAL "")
  message(FATAL_ERROR "HARNESS_SANITIZE must be address, thread or empty, not '${HARNESS_SANITIZE}'")
endif()
if(HARNESS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HARNESS_FUZZ needs clang++ (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(HarnessWarnings)
include(GNUInstallDirs)

# Added by another project (add_subdirectory), the default is the calibration library alone: it needs Eigen and
# Qhull only, and nothing else of this project is configured, found or built (docs/install.md).
if(PROJECT_IS_TOP_LEVEL)
  set(calib_only_default OFF)
else()
  set(calib_only_default ON)
endif()
option(HARNESS_CALIB_ONLY "Configure only the calibration library (HelmholtzHarness::calib)" ${calib_only_default})
if(HARNESS_CALIB_ONLY)
  add_subdirectory(vocabulary)
  add_subdirectory(calib)
  return()
endif()

option(HARNESS_BUILD_TESTS "Build the Catch2 tests" ON)
option(HARNESS_BUILD_BENCH "Build the Google Benchmark programs (needs libbenchmark-dev)" ON)
option(HARNESS_BUILD_PYTHON "Build the Python module helmholtz_harness (needs pybind11-dev)" ON)
option(HARNESS_MAN_PAGES "Generate the man pages and the bash completion from --help (needs help2man)" ON)
include(HarnessDependencies)

# Where the bundled data (magnetic models) live, in the build tree and after `cmake --install`.
set(HARNESS_SOURCE_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(HARNESS_INSTALL_DATA_DIR ${CMAKE_INSTALL_FULL_DATADIR}/helmholtz-harness)

# Bottom up (vocabulary/ below everything): each folder includes and links only folders before it in this list (cage/ adds cage/sim, sensors/
# sensors/sim), e.g. analysis -> store, metrology, cage, calib; runner -> scenarios, cage, sensors, store,
# calib_io; live, doctor -> runner; harness -> all. The graph: docs/architecture.md, checked by ctest
# docs_architecture (scripts/check-architecture.py).
foreach(folder vocabulary common tools/wmm_convert calib calib_io metrology scenarios cage sensors store analysis reports runner
               live doctor harness)
  add_subdirectory(${folder})
endforeach()
if(HARNESS_BUILD_PYTHON)
  add_subdirectory(python)
endif()
add_subdirectory(packaging)

# cmake --install: data, examples, docs, libraries and headers, the CMake package; then the .deb (cpack -G DEB).
include(HarnessInstall)
include(HarnessPackage)

if(HARNESS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HARNESS_BUILD_BENCH AND benchmark_FOUND)
  add_subdirectory(bench)
endif()
if(HARNESS_FUZZ)
  add_subdirectory(fuzz)
endif()
