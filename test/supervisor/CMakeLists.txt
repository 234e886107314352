amc_add_test(NAME test_supervisor
  SOURCES task_test.cpp adaptation_test.cpp watchdog_test.cpp supervisor_node_test.cpp
  LIBS amc_supervisor
  NO_UNITY)
