# SPDX-License-Identifier: MIT
harness_add_test(test_common
  SOURCES stop_signal_test.cpp echo_test.cpp html_escape_test.cpp ordered_draws_test.cpp shell_command_test.cpp
  LIBS hh_common Threads::Threads)
