# SPDX-License-Identifier: MIT
harness_add_test(test_vocabulary SOURCES vocabulary_test.cpp LIBS hh_vocabulary)
