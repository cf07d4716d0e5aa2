# SPDX-License-Identifier: MIT
# libFuzzer targets (docs/fault-matrix.md, "Fuzzing and sanitizers"). Built only with -DHARNESS_FUZZ=ON and
# clang++ (fuzz/run.sh does both, in its own build directory): every library is then compiled with
# -fsanitize=fuzzer-no-link,address,undefined, and each target links libFuzzer's main.
function(harness_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  harness_warnings(${name})
endfunction()

harness_add_fuzzer(fuzz_samples_csv SOURCES samples_csv_fuzz.cpp LIBS hh_calib_io hh_calib hh_common)
harness_add_fuzzer(fuzz_scenario SOURCES scenario_fuzz.cpp LIBS hh_scenarios hh_common)
harness_add_fuzzer(fuzz_cage_config SOURCES cage_config_fuzz.cpp LIBS hh_cage hh_common)
harness_add_fuzzer(fuzz_sim_config SOURCES sim_config_fuzz.cpp LIBS hh_runner hh_common)
harness_add_fuzzer(fuzz_mcp2221_reports SOURCES mcp2221_reports_fuzz.cpp LIBS hh_sensors hh_sensors_sim hh_common)
harness_add_fuzzer(fuzz_modbus_server SOURCES modbus_server_fuzz.cpp LIBS hh_cage_sim hh_cage hh_common)
harness_add_fuzzer(fuzz_live_http SOURCES live_http_fuzz.cpp LIBS hh_live hh_runner hh_common)
harness_add_fuzzer(fuzz_scalar_line SOURCES scalar_line_fuzz.cpp LIBS hh_sensors hh_common)
