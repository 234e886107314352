amc_add_test(NAME test_config
  SOURCES test_reader.cpp test_system_config.cpp
  LIBS amc_config)
