# SPDX-License-Identifier: MIT
harness_add_test(test_reports SOURCES csv_export_test.cpp results_json_test.cpp svg_plot_test.cpp
                 ${PROJECT_SOURCE_DIR}/tests/analysis/synthetic_run.cpp ${PROJECT_SOURCE_DIR}/tests/calib/synthetic.cpp
                 LIBS hh_reports hh_analysis hh_store hh_calib hh_common nlohmann_json::nlohmann_json)
target_include_directories(test_reports PRIVATE ${PROJECT_SOURCE_DIR}/tests/calib ${PROJECT_SOURCE_DIR}/tests/analysis)
