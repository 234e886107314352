amc_add_test(NAME test_sim
  SOURCES test_scenario.cpp test_simulator.cpp
  LIBS amc_sim amc_test_allocation_counter)
