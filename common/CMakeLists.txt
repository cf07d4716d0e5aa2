# SPDX-License-Identifier: MIT
# hh_common: what every layer shares and nothing else: error kinds, clocks (real and virtual), the stop
# signal, and strict TOML reading with file:line messages.
# The version and the git revision, refreshed at every build (not only at configure time) so that a run
# record names the revision its binary was built from.
add_custom_target(hh_version_file
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DTEMPLATE=${CMAKE_CURRENT_SOURCE_DIR}/version.cpp.in
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/version.cpp -DPROJECT_VERSION=${PROJECT_VERSION}
          -P ${PROJECT_SOURCE_DIR}/cmake/WriteVersion.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  COMMENT "version.cpp")
add_library(hh_common STATIC
  ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  clock.cpp
  eigen_json.cpp
  eigen_toml.cpp
  diagnostic_output.cpp
  echo.cpp
  file_text.cpp
  html_escape.cpp
  ipv4_address.cpp
  sha256.cpp
  shell_command.cpp
  stop_signal.cpp
  toml_config.cpp
  time_format.cpp)
target_include_directories(hh_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_common PUBLIC tomlplusplus::tomlplusplus Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt PRIVATE PkgConfig::LIBCRYPTO)
add_dependencies(hh_common hh_version_file)
harness_warnings(hh_common)
