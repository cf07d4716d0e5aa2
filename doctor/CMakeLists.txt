# SPDX-License-Identifier: MIT
# hh_doctor: the checks of `harness doctor` (host set-up, supplies, sensors, coils and relays), against the lab
# or the simulated twin.
add_library(hh_doctor STATIC check.cpp doctor.cpp host_checks.cpp rig_checks.cpp)
target_include_directories(hh_doctor PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_doctor PUBLIC hh_runner hh_scenarios hh_cage hh_cage_sim hh_sensors hh_sensors_sim hh_common
                                PRIVATE fmt::fmt)
harness_warnings(hh_doctor)
