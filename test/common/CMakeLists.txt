amc_add_test(NAME test_common SOURCES latest_value_test.cpp log_test.cpp spsc_ring_test.cpp LIBS amc_common)
