# SPDX-License-Identifier: MIT
harness_add_test(test_sensors
  SOURCES
    mcp2221_protocol_test.cpp
    mcp2221_bridge_test.cpp
    i2c_dev_test.cpp
    rm3100_test.cpp
    mmc5983_test.cpp
    loaded_host_test.cpp
    sim_config_test.cpp
    disturbance_sources_test.cpp
    sample_reader_test.cpp
    scalar_reference_test.cpp
    scalar_instrument_test.cpp
    sensor_physics_test.cpp
  LIBS hh_sensors hh_sensors_sim hh_common Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt util)

# harness sensors list, read and selftest, and calibrate on what they read.
harness_add_cli_test(test_sensors_cli SOURCES sensors_cli_test.cpp LIBS hh_common nlohmann_json::nlohmann_json)
