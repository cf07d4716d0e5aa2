# SPDX-License-Identifier: MIT
# hh_scenarios: what a campaign commands. Earth field from GeographicLib magnetic models (bundled WMM2025),
# time parsing, the orbit field generator (Kepler + J2 drift or SGP4 from a TLE, GMST and polar motion, attitude
# modes and attitude files) with its TOML form, and
# scenario files expanded into set points (sphere sweeps, magnitude steps, orbit replays, ambient checks).
add_library(hh_scenarios STATIC
  attitude_file.cpp
  earth_rotation.cpp
  magnetic_field_model.cpp
  model_time.cpp
  orbit.cpp
  orbit_toml.cpp
  sgp4_init.cpp
  sgp4_lunar_solar.cpp
  sgp4_propagate.cpp
  sgp4_resonance.cpp
  scenario_campaign.cpp
  scenario_file.cpp
  step_ambient_check.cpp
  step_fixed_fields.cpp
  step_orbit_replay.cpp
  step_sphere_sweep.cpp
  sphere_sweep.cpp
  tle.cpp)
target_include_directories(hh_scenarios PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_scenarios PUBLIC hh_vocabulary hh_common Eigen3::Eigen PRIVATE PkgConfig::GEOGRAPHICLIB fmt::fmt nlohmann_json::nlohmann_json)
harness_warnings(hh_scenarios)

# The bundled models: the source tree's data/magnetic for programs of this build tree, the installed copy
# otherwise (found next to the program first, so `cmake --install --prefix P` works without reconfiguring).
file(RELATIVE_PATH magnetic_from_bindir ${CMAKE_INSTALL_FULL_BINDIR} ${HARNESS_INSTALL_DATA_DIR}/magnetic)
target_compile_definitions(hh_scenarios PRIVATE
  HH_SOURCE_MAGNETIC_DIR="${HARNESS_SOURCE_DATA_DIR}/magnetic"
  HH_BUILD_DIR="${PROJECT_BINARY_DIR}"
  HH_INSTALL_MAGNETIC_DIR="${HARNESS_INSTALL_DATA_DIR}/magnetic"
  HH_INSTALL_MAGNETIC_FROM_BINDIR="${magnetic_from_bindir}")
# A destination relative to the prefix, so that `cmake --install --prefix P` puts the data under P as well.
file(RELATIVE_PATH data_dir_in_prefix ${CMAKE_INSTALL_PREFIX} ${HARNESS_INSTALL_DATA_DIR})
install(FILES ${HARNESS_SOURCE_DATA_DIR}/magnetic/wmm2025.wmm ${HARNESS_SOURCE_DATA_DIR}/magnetic/wmm2025.wmm.cof
        DESTINATION ${data_dir_in_prefix}/magnetic)
