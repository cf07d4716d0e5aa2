# SPDX-License-Identifier: MIT
harness_add_test(test_store SOURCES run_store_test.cpp sim_truth_test.cpp vocabulary_test.cpp
                 LIBS hh_store hh_common nlohmann_json::nlohmann_json)
