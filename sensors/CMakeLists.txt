# SPDX-License-Identifier: MIT
# hh_sensors: the magnetometer stack as the lab runs it — the I2cBus interface, the MCP2221A driver over
# hidapi, Linux i2c-dev, the RM3100 and MMC5983MA drivers and the sample types. sim/ holds the simulated
# MCP2221A and the chip models (hh_sensors_sim), which CI runs the same drivers against.
add_library(hh_sensors STATIC
  i2c_bus.cpp
  mcp2221_protocol.cpp
  mcp2221_bridge.cpp
  hidapi_device.cpp
  i2c_dev_bus.cpp
  sample.cpp
  sample_json.cpp
  sample_reader.cpp
  magnetometer.cpp
  rm3100_registers.cpp
  rm3100_driver.cpp
  mmc5983_registers.cpp
  mmc5983_driver.cpp
  line_splitter.cpp
  serial_line_reader.cpp
  scalar_line_format.cpp
  scalar_reference.cpp)
target_include_directories(hh_sensors PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_sensors
  PUBLIC hh_vocabulary hh_common Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::HIDAPI PkgConfig::RE2 fmt::fmt Threads::Threads)
harness_warnings(hh_sensors)

add_subdirectory(sim)
