# SPDX-License-Identifier: MIT
harness_add_test(test_analysis SOURCES analysis_test.cpp settle_check_test.cpp verdict_drift_test.cpp budget_test.cpp design_prediction_test.cpp noise_warning_test.cpp synthetic_run.cpp
                 ${PROJECT_SOURCE_DIR}/tests/calib/synthetic.cpp ${PROJECT_SOURCE_DIR}/tests/calib/joint_synthetic.cpp
                 LIBS hh_analysis hh_metrology hh_store hh_calib hh_common)
target_include_directories(test_analysis PRIVATE ${PROJECT_SOURCE_DIR}/tests/calib)
