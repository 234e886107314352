# test_estimator: the parameter estimator on data of the ballbot's own model
# (the simulator under an LQR, input noise, pushes), corrupted data, its
# settings file, and that feed() and estimate() do not allocate.
amc_add_test(NAME test_estimator SOURCES estimator_test.cpp estimator_settings_test.cpp estimator_node_test.cpp
             LIBS amc_estimator_node amc_optcon amc_sim amc_test_allocation_counter
  NO_UNITY)
