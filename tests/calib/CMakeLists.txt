# SPDX-License-Identifier: MIT
harness_add_test(test_calib
  SOURCES
    synthetic.cpp
    joint_synthetic.cpp
    joint_fit_test.cpp
    noise_model_test.cpp
    common_drift_test.cpp
    algebraic_fit_test.cpp
    calibrate_test.cpp
    robust_test.cpp
    robust_vector_test.cpp
    degenerate_data_test.cpp
    coverage_test.cpp
    uncertainty_test.cpp
    sigma_coverage_test.cpp
    chi_square_test.cpp
    vector_fit_test.cpp
    disturbance_fit_test.cpp
    dipole_fit_test.cpp
    samples_csv_test.cpp
    calibration_file_test.cpp
    csv_two_halves_test.cpp
    run_comparison_test.cpp
  LIBS hh_calib hh_calib_io hh_common Qhull::qhullcpp)
set_source_files_properties(coverage_test.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")

# harness calibrate, apply and calibration export, run as a user runs them.
harness_add_cli_test(test_calib_cli
  SOURCES
    synthetic.cpp
    calibrate_cli_test.cpp
    calibrate_models_cli_test.cpp
    apply_export_cli_test.cpp
    disturbance_cli_test.cpp
    hostile_input_cli_test.cpp
    c_header_injection_cli_test.cpp
    compare_cli_test.cpp
  LIBS hh_calib hh_common fmt::fmt nlohmann_json::nlohmann_json)

# The independent implementations: the equations of Hu et al. 2019 in numpy, the coverage with scipy's ConvexHull.
add_test(NAME calib_matches_numpy_and_scipy
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/independent_check.py $<TARGET_FILE:harness>
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(calib_matches_numpy_and_scipy PROPERTIES LABELS calib-cli)
