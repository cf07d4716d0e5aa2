# SPDX-License-Identifier: MIT
harness_add_test(test_runner
  SOURCES campaign_test.cpp campaign_reference_test.cpp campaign_joint_test.cpp rig_spec_test.cpp run_lock_test.cpp sim_profile_test.cpp
          magnetometer_reference_test.cpp diagnostics_test.cpp resume_identity_test.cpp sim_disturbances_test.cpp
  LIBS hh_runner hh_reports hh_store hh_common nlohmann_json::nlohmann_json)

# harness run, report, export and characterize as a user runs them: campaigns, signals, hostile input, output
# that goes away.
harness_add_cli_test(test_runner_cli
  SOURCES campaign_cli_test.cpp characterize_test.cpp characterize_profile_test.cpp hostile_run_cli_test.cpp
          live_warnings_test.cpp plan_cli_test.cpp run_lock_cli_test.cpp sim_profile_cli_test.cpp
          lost_output_cli_test.cpp
  LIBS hh_store hh_common nlohmann_json::nlohmann_json util)
