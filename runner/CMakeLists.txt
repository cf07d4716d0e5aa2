# SPDX-License-Identifier: MIT
# hh_runner: the campaign runner (scenario → cage → sensors → run store), the rig that builds the real or
# simulated hardware, progress display and the simulation config.
# The simulation profiles, compiled in so `--sim-profile NAME` works from any directory.
foreach(profile ideal realistic harsh)
  set(profile_file ${PROJECT_SOURCE_DIR}/scenarios/sim/${profile}.toml)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${profile_file})
  string(TOUPPER ${profile} upper)
  file(READ ${profile_file} HH_SIM_PROFILE_${upper})
endforeach()
configure_file(campaign_sim_profiles.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/campaign_sim_profiles.cpp @ONLY)

add_library(hh_runner STATIC
  campaign_close.cpp
  campaign_open.cpp
  campaign_plan.cpp
  campaign_reference.cpp
  campaign_runner.cpp
  campaign_setpoint.cpp
  campaign_sim_config.cpp
  characterize_cage.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/campaign_sim_profiles.cpp
  magnetometer_reference.cpp
  model_ambient.cpp
  progress.cpp
  rig.cpp
  rig_spec.cpp
  run_lock.cpp
  sim_disturbances.cpp
  characterize_cage_scalar.cpp
  stated_sensor.cpp
  temperature_sampling.cpp)
target_include_directories(hh_runner PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_runner PUBLIC hh_scenarios hh_cage hh_cage_sim hh_sensors hh_sensors_sim hh_store hh_calib hh_calib_io
                                hh_common PRIVATE nlohmann_json::nlohmann_json fmt::fmt Threads::Threads)
harness_warnings(hh_runner)
