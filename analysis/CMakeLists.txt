# SPDX-License-Identifier: MIT
# hh_analysis: a run store → a typed RunAnalysis: per sensor the calibrations (calib), scores, drift, checks
# and verdicts, and in simulation every estimate against the simulator's truth. Rendering is in reports/.
add_library(hh_analysis STATIC
  ambient_steps.cpp
  analyse.cpp
  cage_consistency.cpp
  calibrations.cpp
  checks.cpp
  diagnose.cpp
  diagnostics_math.cpp
  drift.cpp
  design_prediction.cpp
  dwell_mean.cpp
  dwell_thirds.cpp
  error_stats.cpp
  joint_calibration.cpp
  model_warnings.cpp
  run_record.cpp
  scoring.cpp
  sensor_samples.cpp
  settle_check.cpp
  stated_cage.cpp
  step_scores.cpp
  temperature_coefficients.cpp
  truth_checks.cpp
  true_scores.cpp
  truth_comparison.cpp
  uncertainty_budget.cpp
  verdict.cpp)
target_include_directories(hh_analysis PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hh_analysis PUBLIC hh_store hh_calib hh_metrology hh_vocabulary hh_cage Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json fmt::fmt)
harness_warnings(hh_analysis)
