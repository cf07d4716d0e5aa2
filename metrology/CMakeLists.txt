# SPDX-License-Identifier: MIT
# hh_metrology: the uncertainty budget of a cage calibration (propagation of the cage's stated uncertainty
# through the actual fit), expanded uncertainty of a calibrated reading, and the linearity, zero-field and
# axis-sweep scores. Pure functions of their inputs: no run store, no I/O.
add_library(hh_metrology STATIC
  accuracy.cpp
  axis_sweeps.cpp
  budget.cpp
  currents.cpp
  linearity.cpp
  parameters.cpp
  symmetric_gauge.cpp
  zero_field.cpp)
target_include_directories(hh_metrology PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_metrology PUBLIC Eigen3::Eigen)
harness_warnings(hh_metrology)
