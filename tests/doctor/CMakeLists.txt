# SPDX-License-Identifier: MIT
harness_add_test(test_doctor
  SOURCES
    doctor_cli_test.cpp
    host_checks_test.cpp
  LIBS hh_doctor hh_cage hh_common nlohmann_json::nlohmann_json fmt::fmt)
