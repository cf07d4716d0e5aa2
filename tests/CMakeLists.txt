# SPDX-License-Identifier: MIT
# Each tests/<folder>/ builds test_<folder>, the unit tests of its library (harness_add_test), and, when it has
# tests that start the harness binary, test_<folder>_cli (harness_add_cli_test). Only the CLI programs depend on
# the binary: a change in calib/ rebuilds hh_calib and test_calib, not the harness (HACKING.md). ctest labels:
# FOLDER-unit, FOLDER-cli.

# One Catch2 main and the process helpers (run_process.hpp), compiled once for every program.
add_library(hh_test_main OBJECT catch_main.cpp run_process.cpp)
target_link_libraries(hh_test_main PUBLIC Catch2::Catch2)
harness_warnings(hh_test_main)
# run_harness() with the binary's path compiled in: the CLI programs only (a unit program calling it does not link).
add_library(hh_test_cli OBJECT run_harness.cpp)
target_link_libraries(hh_test_cli PUBLIC Catch2::Catch2)
target_compile_definitions(hh_test_cli PRIVATE HARNESS_BIN_PATH="$<TARGET_FILE:harness>")
harness_warnings(hh_test_cli)

function(harness_test_program name kind sources libs)
  add_executable(${name} ${sources} $<TARGET_OBJECTS:hh_test_main>)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE Catch2::Catch2 ${libs})
  target_compile_definitions(${name} PRIVATE HARNESS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  harness_warnings(${name})
  string(REGEX REPLACE "^test_|_cli$" "" folder ${name})
  # One label per test (catch_discover_tests passes no list): FOLDER-unit or FOLDER-cli; ctest -L takes a regex,
  # so -L unit, -L calib and -L calib-unit all select.
  catch_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} PROPERTIES LABELS ${folder}-${kind})
endfunction()

# Unit tests of a folder's library, linked with the libraries they test; they never start the harness binary:
#   harness_add_test(test_calib SOURCES a_test.cpp ... LIBS hh_calib ...)
function(harness_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  harness_test_program(${name} unit "${ARG_SOURCES}" "${ARG_LIBS}")
endfunction()

# Tests that run build/bin/harness (run_harness(), or HARNESS_BIN_PATH for a BackgroundProcess); the binary is
# built before them:
#   harness_add_cli_test(test_calib_cli SOURCES a_cli_test.cpp ... LIBS ...)
function(harness_add_cli_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  harness_test_program(${name} cli "${ARG_SOURCES};$<TARGET_OBJECTS:hh_test_cli>" "${ARG_LIBS}")
  target_compile_definitions(${name} PRIVATE HARNESS_BIN_PATH="$<TARGET_FILE:harness>")
  add_dependencies(${name} harness)
endfunction()

# ThreadSanitizer (.ci/run, HARNESS_SANITIZE=thread): only the threaded parts, in one program that does not
# need the harness binary — the CSV reader's two halves, the hull halves and calibrate's concurrent hull, the
# simulated cage's server thread against the driver, the stop request from another thread and from a signal, the
# serial scalar reference's reader thread against a Python instrument, and the live view: its feed's readers, its
# cpp-httplib server against several streams and control requests, and the publisher fed by in-process simulated
# campaigns while browsers read.
if(HARNESS_SANITIZE STREQUAL "thread")
  harness_add_test(test_threads
    SOURCES calib/csv_two_halves_test.cpp calib/coverage_test.cpp calib/synthetic.cpp cage/cage_sim_test.cpp
            common/stop_signal_test.cpp live/live_feed_test.cpp live/live_server_test.cpp live/live_run_test.cpp
            sensors/scalar_instrument_test.cpp
    LIBS hh_live hh_runner hh_store hh_calib_io hh_calib hh_cage hh_cage_sim hh_sensors hh_common Qhull::qhullcpp
         fmt::fmt nlohmann_json::nlohmann_json Threads::Threads util)
  set_source_files_properties(calib/coverage_test.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")
  return()
endif()

foreach(folder vocabulary common calib metrology scenarios cage sensors store analysis reports runner live doctor package)
  add_subdirectory(${folder})
endforeach()

# Every example command of README.md and docs/*.md, run against this build so the documentation cannot go stale.
add_test(NAME docs_examples COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-docs.sh ${CMAKE_BINARY_DIR})
set_tests_properties(docs_examples PROPERTIES TIMEOUT 120 LABELS docs-cli)
# docs/architecture.md's include table against the code.
add_test(NAME docs_architecture COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check-architecture.py
                                        --root ${PROJECT_SOURCE_DIR})
set_tests_properties(docs_architecture PROPERTIES LABELS docs-unit)
# docs/commands.md's option tables generated from --help, the synopses and docs/calibrate.md's table against it.
add_test(NAME docs_cli_options COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/cli-doc-tables.py
                                       --harness $<TARGET_FILE:harness> --root ${PROJECT_SOURCE_DIR} --check)
set_tests_properties(docs_cli_options PROPERTIES LABELS docs-cli)
# No vocabulary word compared as a string outside vocabulary/, no run_meta key spelled by hand (docs/architecture.md).
add_test(NAME vocabulary_strings COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-vocabulary.sh)
set_tests_properties(vocabulary_strings PROPERTIES LABELS docs-unit)
# The command line's help texts and --version.
harness_add_cli_test(test_docs SOURCES docs/help_text_test.cpp docs/option_values_test.cpp)
# Every program a test, a script or a bench runs comes from a package of scripts/deps.sh's test group (or is on
# every Debian system): a tool that only the developer's machine had fails here, not on a fresh one.
add_test(NAME tools_in_deps COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check-test-tools.py)
set_tests_properties(tools_in_deps PROPERTIES TIMEOUT 120 LABELS deps-unit)
