# SPDX-License-Identifier: MIT
harness_add_test(test_reports SOURCES csv_export_test.cpp report_html_test.cpp results_json_test.cpp svg_plot_test.cpp
                 ${PROJECT_SOURCE_DIR}/tests/analysis/synthetic_run.cpp ${PROJECT_SOURCE_DIR}/tests/calib/synthetic.cpp
                 LIBS hh_reports hh_analysis hh_store hh_calib hh_common nlohmann_json::nlohmann_json)
target_include_directories(test_reports PRIVATE ${PROJECT_SOURCE_DIR}/tests/calib ${PROJECT_SOURCE_DIR}/tests/analysis)

# report.html in headless Chromium, on screen and printed (tests/browser/report_render_test.py); skipped (77)
# when no chromium is installed.
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  add_test(NAME report_render_browser
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/browser/report_render_test.py
                   $<TARGET_FILE:harness> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/report-render)
  set_tests_properties(report_render_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
endif()
