amc_add_test(NAME test_monitor SOURCES run_summary_test.cpp LIBS amc_monitor)
