amc_add_test(NAME test_process SOURCES command_line_test.cpp realtime_test.cpp LIBS amc_process)
