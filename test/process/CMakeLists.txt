amc_add_test(NAME test_process SOURCES command_line_test.cpp realtime_test.cpp service_notifier_test.cpp node_test.cpp
             LIBS amc_process amc_launch)
