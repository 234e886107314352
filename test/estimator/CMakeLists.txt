# test_estimator: the parameter estimator on data of the ballbot's own model
# (the simulator under an LQR, input noise, pushes), corrupted data, its
# settings file, that feed() and estimate() do not allocate, which updates
# amc-estimator logs, the node between the messages and the estimator, and
# the corruption of its input on purpose.
amc_add_test(NAME test_estimator SOURCES estimator_test.cpp estimator_settings_test.cpp reason_log_test.cpp
             estimator_node_test.cpp
             LIBS amc_estimator_node amc_optcon amc_sim amc_test_allocation_counter
  NO_UNITY)
