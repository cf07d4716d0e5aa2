# SPDX-License-Identifier: MIT
# What `cmake --install` puts under the prefix besides the program (installed by harness/) and the magnetic
# model (scenarios/): the scenarios with the simulation profiles, the cage examples, the docs, the udev rule,
# the libraries with their headers, and the CMake package HelmholtzHarness (docs/install.md).
include(CMakePackageConfigHelpers)

set(HARNESS_INSTALL_SHARE_DIR ${CMAKE_INSTALL_DATADIR}/helmholtz-harness)
set(HARNESS_INSTALL_DOC_DIR ${CMAKE_INSTALL_DATADIR}/doc/helmholtz-harness)
set(HARNESS_INSTALL_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/HelmholtzHarness)
set(HARNESS_INSTALL_INCLUDE_DIR ${CMAKE_INSTALL_INCLUDEDIR}/helmholtz-harness)

# Scenarios keep their folder layout beside cage/examples: they name their cage as "../cage/examples/sim.toml".
file(GLOB scenario_files ${PROJECT_SOURCE_DIR}/scenarios/*.toml)
file(GLOB sim_profile_files ${PROJECT_SOURCE_DIR}/scenarios/sim/*.toml)
file(GLOB cage_example_files ${PROJECT_SOURCE_DIR}/cage/examples/*.toml)
install(FILES ${scenario_files} DESTINATION ${HARNESS_INSTALL_SHARE_DIR}/scenarios)
install(FILES ${sim_profile_files} DESTINATION ${HARNESS_INSTALL_SHARE_DIR}/scenarios/sim)
install(FILES ${cage_example_files} DESTINATION ${HARNESS_INSTALL_SHARE_DIR}/cage/examples)

install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${HARNESS_INSTALL_DOC_DIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${HARNESS_INSTALL_DOC_DIR}/docs)

# The rule that lets a user (group plugdev) open the MCP2221A without root; udev reads lib/udev/rules.d of /usr.
if(EXISTS ${PROJECT_SOURCE_DIR}/packaging/udev)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/packaging/udev/ DESTINATION lib/udev/rules.d FILES_MATCHING PATTERN "*.rules")
endif()

# The libraries, one export set each, so that a project asking for HelmholtzHarness::calib needs only Eigen and
# Qhull. Every library names the one below it (hh_ prefix dropped): HelmholtzHarness::calib, ::runner, ...
set(HARNESS_EXPORTED_LIBRARIES
    hh_vocabulary
    hh_common
    hh_calib
    hh_calib_io
    hh_metrology
    hh_scenarios
    hh_cage
    hh_cage_sim
    hh_sensors
    hh_sensors_sim
    hh_store
    hh_analysis
    hh_reports
    hh_runner
    hh_live
    hh_doctor)

# How the package config finds each external dependency, by the namespace of the target we link
# (cmake/HelmholtzHarnessConfig.cmake.in has the matching find call for every key).
set(harness_external_keys Eigen3 Qhull Threads tomlplusplus nlohmann_json FastFloat fmt SQLite MODBUS HIDAPI
                          RE2 GEOGRAPHICLIB LIBCRYPTO CPPHTTPLIB)

set(HARNESS_PACKAGE_COMPONENTS "")
set(HARNESS_PACKAGE_DEPENDENCIES "")
set(installed_header_dirs "")
foreach(lib IN LISTS HARNESS_EXPORTED_LIBRARIES)
  string(REGEX REPLACE "^hh_" "" name ${lib})
  list(APPEND HARNESS_PACKAGE_COMPONENTS ${name})
  set_target_properties(${lib} PROPERTIES EXPORT_NAME ${name})
  # Headers are included as "<folder>/<file>.hpp" from the source root here and from the include dir installed.
  set_property(TARGET ${lib} PROPERTY INTERFACE_INCLUDE_DIRECTORIES
                                      "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>;$<INSTALL_INTERFACE:${HARNESS_INSTALL_INCLUDE_DIR}>")
  install(TARGETS ${lib} EXPORT HelmholtzHarness-${name} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT HelmholtzHarness-${name} NAMESPACE HelmholtzHarness:: FILE HelmholtzHarness-${name}-targets.cmake
          DESTINATION ${HARNESS_INSTALL_CMAKE_DIR})

  get_target_property(source_dir ${lib} SOURCE_DIR)
  if(NOT source_dir IN_LIST installed_header_dirs)
    list(APPEND installed_header_dirs ${source_dir})
    file(RELATIVE_PATH folder ${PROJECT_SOURCE_DIR} ${source_dir})
    file(GLOB headers ${source_dir}/*.hpp)
    install(FILES ${headers} DESTINATION ${HARNESS_INSTALL_INCLUDE_DIR}/${folder})
  endif()

  # The dependencies of each library, read from what it links, for the config's per-component loading.
  get_target_property(linked ${lib} LINK_LIBRARIES)
  get_target_property(interface ${lib} INTERFACE_LINK_LIBRARIES)
  set(internal "")
  set(external "")
  foreach(item IN LISTS linked interface)
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" item "${item}")
    if(item STREQUAL "" OR item MATCHES "NOTFOUND$")
      continue()
    elseif(item MATCHES "^hh_")
      if(NOT item IN_LIST HARNESS_EXPORTED_LIBRARIES)
        message(FATAL_ERROR "${lib} links ${item}, which is not in HARNESS_EXPORTED_LIBRARIES (cmake/HarnessInstall.cmake)")
      endif()
      string(REGEX REPLACE "^hh_" "" dep ${item})
      list(APPEND internal ${dep})
    elseif(item MATCHES "::")
      if(item MATCHES "^PkgConfig::(.+)$")
        set(key ${CMAKE_MATCH_1})
      else()
        string(REGEX REPLACE "::.*" "" key ${item})
      endif()
      if(NOT key IN_LIST harness_external_keys)
        message(FATAL_ERROR "${lib} links ${item}: teach cmake/HarnessInstall.cmake and "
                            "cmake/HelmholtzHarnessConfig.cmake.in how a user's project finds it")
      endif()
      list(APPEND external ${key})
    else()
      message(FATAL_ERROR "${lib} links ${item}, neither one of ours nor an imported target: it cannot be exported")
    endif()
  endforeach()
  list(REMOVE_DUPLICATES internal)
  list(REMOVE_DUPLICATES external)
  string(APPEND HARNESS_PACKAGE_DEPENDENCIES "set(_hh_internal_${name} \"${internal}\")\n"
                "set(_hh_external_${name} \"${external}\")\n")
endforeach()

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/HelmholtzHarnessConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/HelmholtzHarnessConfig.cmake
                              INSTALL_DESTINATION ${HARNESS_INSTALL_CMAKE_DIR} PATH_VARS HARNESS_INSTALL_SHARE_DIR)
# 0.x: a minor version may change the API.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/HelmholtzHarnessConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/HelmholtzHarnessConfig.cmake ${PROJECT_BINARY_DIR}/HelmholtzHarnessConfigVersion.cmake
        DESTINATION ${HARNESS_INSTALL_CMAKE_DIR})
