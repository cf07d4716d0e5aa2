# SPDX-License-Identifier: MIT
harness_add_test(test_doctor SOURCES host_checks_test.cpp
                 LIBS hh_doctor hh_cage hh_common nlohmann_json::nlohmann_json fmt::fmt)
harness_add_cli_test(test_doctor_cli SOURCES doctor_cli_test.cpp)
