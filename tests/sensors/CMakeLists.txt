harness_add_test(test_sensors
  SOURCES
    test_mcp2221_protocol.cpp
    test_mcp2221_bridge.cpp
    test_i2c_dev.cpp
    test_rm3100.cpp
    test_mmc5983.cpp
    test_sim_config.cpp
    test_sensors_cli.cpp
    test_sample_reader.cpp
    test_scalar_reference.cpp
    test_sensor_physics.cpp
  LIBS hh_sensors hh_sensors_sim hh_common Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt util)
