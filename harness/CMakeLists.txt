# SPDX-License-Identifier: MIT
# The `harness` command line: one file per subcommand family; all logic lives in the libraries.
add_executable(harness
  main.cpp
  cage_cli.cpp
  cage_command.cpp
  doctor_command.cpp
  characterize_command.cpp
  characterize_scalar_command.cpp
  characterization_output.cpp
  command_registry.cpp
  sim_command.cpp
  field_command.cpp
  magnetic_model_options.cpp
  orbit_command.cpp
  sensors_command.cpp
  calibrate_command.cpp
  option_checks.cpp
  calibration_output.cpp
  apply_command.cpp
  calibration_export_command.cpp
  plan_command.cpp
  run_command.cpp
  compare_command.cpp
  runs_command.cpp
)
target_include_directories(harness PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(harness PRIVATE
  hh_common
  hh_runner
  hh_live
  hh_doctor
  hh_reports
  hh_analysis
  hh_store
  hh_cage
  hh_cage_sim
  hh_calib
  hh_calib_io
  hh_scenarios
  hh_sensors
  CLI11::CLI11
  nlohmann_json::nlohmann_json
  fmt::fmt
  Threads::Threads
)
harness_warnings(harness)
install(TARGETS harness RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
