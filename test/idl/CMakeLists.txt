amc_add_test(NAME test_idl SOURCES cdr_roundtrip_test.cpp LIBS amc_dds)
