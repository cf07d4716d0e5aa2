harness_add_test(test_store SOURCES run_store_test.cpp LIBS hh_store hh_common)
