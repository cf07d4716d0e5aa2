# SPDX-License-Identifier: MIT
harness_add_test(test_scenarios
  SOURCES
    model_time_test.cpp
    magnetic_field_model_test.cpp
    orbit_test.cpp
    orbit_toml_test.cpp
    wmm_convert_test.cpp
    scenario_file_test.cpp
  LIBS hh_scenarios nlohmann_json::nlohmann_json)
# The converter test runs the real wmm_convert (a small tool of its own, not the harness).
target_compile_definitions(test_scenarios PRIVATE WMM_CONVERT_BIN_PATH="$<TARGET_FILE:wmm_convert>")
add_dependencies(test_scenarios wmm_convert)

# harness field and orbit; the install test runs `cmake --install` of this build.
harness_add_cli_test(test_scenarios_cli SOURCES cli_field_orbit_test.cpp LIBS hh_common nlohmann_json::nlohmann_json)
target_compile_definitions(test_scenarios_cli PRIVATE HARNESS_CMAKE_COMMAND="${CMAKE_COMMAND}"
                                                      HARNESS_BUILD_DIR="${PROJECT_BINARY_DIR}")
