# amc-ctl's requests: the messages its commands build and refuse, the status table.
amc_add_test(NAME test_ctl SOURCES requests_test.cpp LIBS amc_ctl)
