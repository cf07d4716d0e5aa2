# SPDX-License-Identifier: MIT
# hh_sensors_sim: a simulated MCP2221A that parses the same 64-byte reports as the real chip, register-level
# RM3100 and MMC5983MA models with their physics and faults, the simulation-config parser, and SimBench
# (both chips on one simulated bridge, driven by the real Mcp2221Bridge).
add_library(hh_sensors_sim STATIC
  disturbance_sources.cpp
  faults.cpp
  field_source.cpp
  sensor_physics.cpp
  chip_truth.cpp
  register_chip.cpp
  rm3100_model.cpp
  mmc5983_model.cpp
  sim_mcp2221.cpp
  sim_config.cpp
  sim_bench.cpp)
target_include_directories(hh_sensors_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_sensors_sim PUBLIC hh_sensors hh_common Eigen3::Eigen nlohmann_json::nlohmann_json
                                     PRIVATE fmt::fmt)
harness_warnings(hh_sensors_sim)
