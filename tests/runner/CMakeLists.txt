# SPDX-License-Identifier: MIT
harness_add_test(test_runner
  SOURCES campaign_test.cpp campaign_reference_test.cpp campaign_cli_test.cpp characterize_test.cpp rig_spec_test.cpp run_lock_test.cpp
          sim_profile_test.cpp characterize_profile_test.cpp hostile_run_cli_test.cpp live_warnings_test.cpp diagnostics_test.cpp
          resume_identity_test.cpp lost_output_cli_test.cpp
  LIBS hh_runner hh_reports hh_store hh_common nlohmann_json::nlohmann_json util)
