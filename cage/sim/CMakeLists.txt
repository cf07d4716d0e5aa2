# SPDX-License-Identifier: MIT
# hh_cage_sim: the simulated cage. Real libmodbus servers with the register maps of the Riden RD60xx, the
# Hanmatek HM310P and a Modbus relay board, over coil physics, with fault injection.
set(default_cage_file ${PROJECT_SOURCE_DIR}/cage/examples/sim.toml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${default_cage_file})
file(READ ${default_cage_file} HH_DEFAULT_CAGE_TOML)
configure_file(default_cage.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_cage.cpp @ONLY)

add_library(hh_cage_sim STATIC
  cage_physics.cpp
  coil_field.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/default_cage.cpp
  faults.cpp
  ideal_reference.cpp
  modbus_server.cpp
  sim_parameters.cpp
  simulated_cage.cpp
  true_cage.cpp
  unit_models.cpp)
target_link_libraries(hh_cage_sim PUBLIC hh_cage Threads::Threads PRIVATE fmt::fmt)
harness_warnings(hh_cage_sim)
