# SPDX-License-Identifier: MIT
harness_add_test(test_cage
  SOURCES
    cage_config_test.cpp
    current_plan_test.cpp
    cage_lock_test.cpp
    cage_sim_test.cpp
    fault_test.cpp
    force_off_test.cpp
    auxiliary_config_test.cpp
    command_channel_test.cpp
    cage_auxiliary_test.cpp
    cage_status_test.cpp
    rtu_gap_test.cpp
    characterization_test.cpp
    cage_uncertainty_test.cpp
    characterization_uncertainty_test.cpp
    scalar_characterization_test.cpp
    safety_test.cpp
    relay_board_test.cpp
    sim_physics_test.cpp
  LIBS hh_cage hh_cage_sim fmt::fmt Threads::Threads)

# harness cage, sim and characterize against harness sim processes and in-process simulators.
harness_add_cli_test(test_cage_cli
  SOURCES
    cli_test.cpp
    characterize_uncertainty_cli_test.cpp
    silent_line_test.cpp
  LIBS hh_cage hh_cage_sim fmt::fmt Threads::Threads)
