# SPDX-License-Identifier: MIT
# One Catch2 main and the process helpers for CLI tests (run_process.hpp), compiled once; each
# tests/<library>/ folder builds one test program and registers its cases with catch_discover_tests.
add_library(hh_test_main OBJECT catch_main.cpp run_process.cpp)
target_link_libraries(hh_test_main PUBLIC Catch2::Catch2)
# run_harness() starts the real binary.
target_compile_definitions(hh_test_main PRIVATE HARNESS_BIN_PATH="$<TARGET_FILE:harness>")
harness_warnings(hh_test_main)

# A test program for one folder: harness_add_test(test_calib SOURCES ... LIBS ...)
function(harness_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES} $<TARGET_OBJECTS:hh_test_main>)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE Catch2::Catch2 ${ARG_LIBS})
  # CLI tests run the real binary; its path is compiled in.
  target_compile_definitions(${name} PRIVATE HARNESS_BIN_PATH="$<TARGET_FILE:harness>"
                                             HARNESS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} harness)
  harness_warnings(${name})
  catch_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()

# ThreadSanitizer (.ci/run, HARNESS_SANITIZE=thread): only the threaded parts, in one program that does not
# need the harness binary — the CSV reader's two halves, the hull halves and calibrate's concurrent hull, the
# simulated cage's server thread against the driver, the stop request from another thread and from a signal, and
# the live view: its feed's readers, its cpp-httplib server against several streams and control requests, and the
# publisher fed by in-process simulated campaigns while browsers read.
if(HARNESS_SANITIZE STREQUAL "thread")
  add_executable(test_threads calib/csv_two_halves_test.cpp calib/coverage_test.cpp calib/synthetic.cpp
                              cage/cage_sim_test.cpp common/stop_signal_test.cpp live/live_feed_test.cpp
                              live/live_server_test.cpp live/live_run_test.cpp $<TARGET_OBJECTS:hh_test_main>)
  target_include_directories(test_threads PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(test_threads PRIVATE Catch2::Catch2 hh_live hh_runner hh_store hh_calib_io hh_calib hh_cage
                                             hh_cage_sim hh_common Qhull::qhullcpp fmt::fmt
                                             nlohmann_json::nlohmann_json Threads::Threads)
  target_compile_definitions(test_threads PRIVATE HARNESS_BIN_PATH="$<TARGET_FILE:harness>"
                                                  HARNESS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_source_files_properties(calib/coverage_test.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")
  catch_discover_tests(test_threads)
  return()
endif()

foreach(folder common calib metrology scenarios cage sensors store analysis reports runner live doctor package)
  add_subdirectory(${folder})
endforeach()

# Every example command of README.md and docs/*.md, run against this build so the documentation cannot go stale.
add_test(NAME docs_examples COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-docs.sh ${CMAKE_BINARY_DIR})
set_tests_properties(docs_examples PROPERTIES TIMEOUT 120)
# The command line's help texts and --version.
harness_add_test(test_docs SOURCES docs/help_text_test.cpp)
# Every program a test, a script or a bench runs comes from a package of scripts/deps.sh's test group (or is on
# every Debian system): a tool that only the developer's machine had fails here, not on a fresh one.
add_test(NAME tools_in_deps COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check-test-tools.py)
set_tests_properties(tools_in_deps PROPERTIES TIMEOUT 120)
