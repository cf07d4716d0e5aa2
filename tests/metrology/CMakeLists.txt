# SPDX-License-Identifier: MIT
harness_add_test(test_metrology
  SOURCES
    synthetic_campaign.cpp
    parameters_test.cpp
    budget_test.cpp
    campaign_monte_carlo_test.cpp
    currents_test.cpp
    accuracy_test.cpp
    linearity_test.cpp
    zero_field_test.cpp
    axis_sweeps_test.cpp
    known_magnitudes_test.cpp
    common_inputs_test.cpp
  LIBS hh_metrology hh_calib)
