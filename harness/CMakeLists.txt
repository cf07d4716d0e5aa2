# The `harness` command line: one file per subcommand family; all logic lives in the libraries.
find_package(Git QUIET)
set(HARNESS_GIT_REVISION "")
if(GIT_FOUND AND EXISTS ${PROJECT_SOURCE_DIR}/.git)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE HARNESS_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
if(HARNESS_GIT_REVISION)
  set(HARNESS_VERSION_STRING "${PROJECT_VERSION} (git ${HARNESS_GIT_REVISION})")
else()
  set(HARNESS_VERSION_STRING "${PROJECT_VERSION}")
endif()
configure_file(version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/version.cpp @ONLY)

add_executable(harness
  main.cpp
  command_registry.cpp
  field_command.cpp
  magnetic_model_options.cpp
  orbit_command.cpp
  sensors_command.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  calibrate_command.cpp
  calibration_output.cpp
  samples_csv.cpp
)
target_include_directories(harness PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(harness PRIVATE
  hh_common
  hh_calib
  hh_scenarios
  FastFloat::fast_float
  hh_sensors
  hh_sensors_sim
  CLI11::CLI11
  nlohmann_json::nlohmann_json
  fmt::fmt
  Threads::Threads
)
harness_warnings(harness)
install(TARGETS harness RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
