# SPDX-License-Identifier: MIT
harness_add_test(test_live
  SOURCES live_feed_test.cpp live_server_test.cpp live_run_test.cpp live_flood_test.cpp
  LIBS hh_live hh_runner hh_store hh_common nlohmann_json::nlohmann_json)
harness_add_cli_test(test_live_cli SOURCES live_cli_test.cpp LIBS hh_runner hh_common PkgConfig::CPPHTTPLIB)

# The live view in headless Chromium through chromedriver (W3C WebDriver, python3's standard library only);
# skipped (77) only when chromium or chromedriver is not installed.
foreach(case control read-only)
  add_test(NAME live_view_browser_${case}
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/browser/live_view_test.py
                   --harness $<TARGET_FILE:harness> --source ${PROJECT_SOURCE_DIR} --case ${case})
  set_tests_properties(live_view_browser_${case} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 RUN_SERIAL TRUE
                                                           LABELS "live-cli;browser")
endforeach()
