# hh_cage_sim: the simulated cage. Real libmodbus servers with the register maps of the Riden RD60xx, the
# Hanmatek HM310P and a Modbus relay board, over coil physics, with fault injection.
add_library(hh_cage_sim STATIC
  cage_physics.cpp
  faults.cpp
  ideal_reference.cpp
  modbus_server.cpp
  sim_parameters.cpp
  simulated_cage.cpp
  unit_models.cpp)
target_link_libraries(hh_cage_sim PUBLIC hh_cage Threads::Threads PRIVATE fmt::fmt)
harness_warnings(hh_cage_sim)
