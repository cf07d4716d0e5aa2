# SPDX-License-Identifier: MIT
# A user's project that builds the calibration library from source (tests/package/CMakeLists.txt configures it
# both ways): add_subdirectory of the whole repository, or of its calib/ folder alone. Either way nothing but
# Eigen and Qhull is looked for, and this project's build type is left as it was.
cmake_minimum_required(VERSION 3.21)
project(harness_subproject LANGUAGES CXX)
set(HARNESS_SOURCE_DIR "" CACHE PATH "The harness repository")
set(ADD "repository" CACHE STRING "repository or calib")
set(build_type_before "${CMAKE_BUILD_TYPE}")

if(ADD STREQUAL "calib")
  add_subdirectory(${HARNESS_SOURCE_DIR}/calib helmholtz-harness/calib)
else()
  add_subdirectory(${HARNESS_SOURCE_DIR} helmholtz-harness)
endif()

if(NOT "${CMAKE_BUILD_TYPE}" STREQUAL "${build_type_before}")
  message(FATAL_ERROR "the build type changed from '${build_type_before}' to '${CMAKE_BUILD_TYPE}'")
endif()
get_property(cached_type CACHE CMAKE_BUILD_TYPE PROPERTY VALUE)
if(NOT "${cached_type}" STREQUAL "${build_type_before}")
  message(FATAL_ERROR "the cached build type changed from '${build_type_before}' to '${cached_type}'")
endif()
# Nothing else of the harness is configured, and none of its other dependencies is looked for.
foreach(target harness hh_common hh_calib_io hh_scenarios hh_runner)
  if(TARGET ${target})
    message(FATAL_ERROR "add_subdirectory configured ${target}: only the calibration library was asked for")
  endif()
endforeach()
foreach(variable MODBUS_FOUND HIDAPI_FOUND GEOGRAPHICLIB_FOUND CLI11_DIR tomlplusplus_DIR SQLite3_INCLUDE_DIR
                 fmt_DIR nlohmann_json_DIR FastFloat_DIR Catch2_DIR pybind11_DIR)
  if(DEFINED ${variable} OR DEFINED CACHE{${variable}})
    message(FATAL_ERROR "add_subdirectory looked for a dependency the calibration library does not have (${variable})")
  endif()
endforeach()

add_executable(calibrate_dataset ../calibrate_dataset.cpp)
set_target_properties(calibrate_dataset PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
target_link_libraries(calibrate_dataset PRIVATE HelmholtzHarness::calib)
