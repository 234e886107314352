amc_add_test(NAME test_monitor SOURCES run_summary_test.cpp csv_table_test.cpp LIBS amc_monitor)
