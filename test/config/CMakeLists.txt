amc_add_test(NAME test_config
  SOURCES reader_test.cpp system_config_test.cpp
  LIBS amc_config)
