# test_mpc: state prediction against a hand-rolled closed loop, the
# prediction-error tracker, the MPC step (schedule, warm start, a simulated
# plant with a real delay) and that a solve allocates nothing.
amc_add_test(NAME test_mpc
  SOURCES test_state_predictor.cpp test_prediction_error.cpp test_mpc_solver.cpp
  LIBS amc_mpc amc_test_allocation_counter
  LABEL unit)
