# SPDX-License-Identifier: MIT
# A project of a user of the installed harness (tests/package/downstream_test.sh configures it against an
# install prefix): HelmholtzHarness::calib alone needs only its words (vocabulary), Eigen and Qhull; without components the rest comes too.
cmake_minimum_required(VERSION 3.21)
project(harness_downstream LANGUAGES CXX)

find_package(HelmholtzHarness 0.1 CONFIG REQUIRED COMPONENTS calib)
if(TARGET HelmholtzHarness::common OR TARGET HelmholtzHarness::scenarios OR NOT TARGET HelmholtzHarness::vocabulary)
  message(FATAL_ERROR "COMPONENTS calib loaded other components, or not its vocabulary")
endif()
get_target_property(calib_links HelmholtzHarness::calib INTERFACE_LINK_LIBRARIES)
foreach(item IN LISTS calib_links)
  if(NOT item MATCHES "^(\\$<LINK_ONLY:)?(HelmholtzHarness::vocabulary|Eigen3::Eigen|Qhull::qhullcpp|Threads::Threads)>?$")
    message(FATAL_ERROR "HelmholtzHarness::calib links ${item}: only vocabulary, Eigen and Qhull (and threads) are allowed")
  endif()
endforeach()
message(STATUS "HelmholtzHarness::calib links: ${calib_links}")

add_executable(calibrate_dataset ../calibrate_dataset.cpp)
set_target_properties(calibrate_dataset PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
target_link_libraries(calibrate_dataset PRIVATE HelmholtzHarness::calib)

# Every library, and the bundled data.
find_package(HelmholtzHarness CONFIG REQUIRED)
foreach(component common calib_io metrology scenarios cage cage_sim sensors sensors_sim store analysis reports runner
                  live doctor)
  if(NOT TARGET HelmholtzHarness::${component})
    message(FATAL_ERROR "HelmholtzHarness::${component} missing (HelmholtzHarness_${component}_FOUND "
                        "${HelmholtzHarness_${component}_FOUND})")
  endif()
endforeach()
add_executable(field_here field_here.cpp)
set_target_properties(field_here PROPERTIES CXX_STANDARD 20 CXX_STANDARD_REQUIRED ON)
target_compile_definitions(field_here PRIVATE MAGNETIC_DIR="${HelmholtzHarness_DATA_DIR}/magnetic")
target_link_libraries(field_here PRIVATE HelmholtzHarness::scenarios)
