# SPDX-License-Identifier: MIT
# hh_cage: the coil supplies over Modbus (libmodbus), polarity relays, field -> currents, settling, and the
# safety owner (Cage). hh_cage_sim (cage/sim/) is the simulated cage that speaks the same Modbus bytes.
add_library(hh_cage STATIC
  cage.cpp
  cage_config.cpp
  cage_lock.cpp
  cage_uncertainty.cpp
  cage_event.cpp
  cage_status.cpp
  characterization.cpp
  characterization_check.cpp
  command_channel.cpp
  current_plan.cpp
  force_off.cpp
  ramp.cpp
  modbus_bus.cpp
  modbus_endpoint.cpp
  modbus_supply.cpp
  relay_board.cpp
  scalar_characterization.cpp
  supply_profile.cpp)
target_include_directories(hh_cage PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_cage PUBLIC hh_vocabulary hh_common Eigen3::Eigen PkgConfig::MODBUS PRIVATE hh_calib fmt::fmt)
harness_warnings(hh_cage)

add_subdirectory(sim)
