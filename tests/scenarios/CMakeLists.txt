# SPDX-License-Identifier: MIT
harness_add_test(test_scenarios
  SOURCES
    model_time_test.cpp
    magnetic_field_model_test.cpp
    orbit_test.cpp
    orbit_toml_test.cpp
    wmm_convert_test.cpp
    scenario_file_test.cpp
    tle_test.cpp
    sgp4_test.cpp
    earth_rotation_test.cpp
    attitude_file_test.cpp
  LIBS hh_scenarios nlohmann_json::nlohmann_json)
# The converter test runs the real wmm_convert (a small tool of its own, not the harness).
target_compile_definitions(test_scenarios PRIVATE WMM_CONVERT_BIN_PATH="$<TARGET_FILE:wmm_convert>")
add_dependencies(test_scenarios wmm_convert)

# harness field and orbit; the install test runs `cmake --install` of this build.
harness_add_cli_test(test_scenarios_cli SOURCES cli_field_orbit_test.cpp cli_orbit_tle_test.cpp
                     LIBS hh_scenarios hh_common nlohmann_json::nlohmann_json)
target_compile_definitions(test_scenarios_cli PRIVATE HARNESS_CMAKE_COMMAND="${CMAKE_COMMAND}"
                                                      HARNESS_BUILD_DIR="${PROJECT_BINARY_DIR}")

# This project's SGP4 over a verification file, for the comparison with python-sgp4 (independent/).
add_executable(sgp4_verify sgp4_verify_main.cpp)
target_link_libraries(sgp4_verify PRIVATE hh_scenarios fmt::fmt)
harness_warnings(sgp4_verify)
# SGP4 against python-sgp4 over Vallado's verification set and CubeSat-class TLEs, and harness orbit's field
# against GeographicLib at python-sgp4's positions (independent/sgp4_against_python.py). Skipped (exit 77)
# without python3-sgp4, which scripts/deps.sh's test group installs.
if(HARNESS_BUILD_PYTHON)
  add_test(NAME sgp4_against_python
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/independent/sgp4_against_python.py
                   --harness $<TARGET_FILE:harness> --verify $<TARGET_FILE:sgp4_verify>)
  set_tests_properties(sgp4_against_python PROPERTIES ENVIRONMENT PYTHONPATH=${PROJECT_BINARY_DIR}/python
                                                      SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS scenarios-cli)
endif()
