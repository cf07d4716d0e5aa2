harness_add_test(test_scenarios
  SOURCES
    test_model_time.cpp
    test_magnetic_field_model.cpp
    test_orbit.cpp
    test_orbit_toml.cpp
    test_wmm_convert.cpp
    test_cli_field_orbit.cpp
    test_scenario_file.cpp
  LIBS hh_scenarios nlohmann_json::nlohmann_json)
# The converter test runs the real wmm_convert; the install test runs `cmake --install` of this build.
target_compile_definitions(test_scenarios PRIVATE WMM_CONVERT_BIN_PATH="$<TARGET_FILE:wmm_convert>"
                                                  HARNESS_CMAKE_COMMAND="${CMAKE_COMMAND}"
                                                  HARNESS_BUILD_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(test_scenarios wmm_convert)
