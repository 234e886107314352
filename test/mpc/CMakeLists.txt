# test_mpc: state prediction against a hand-rolled closed loop, the
# prediction-error tracker, the MPC step (schedule, warm start, a simulated
# plant with a real delay), that a solve allocates nothing, MpcSettings
# applied and refused, the cart-pole swung up in closed loop, MpcNode's
# messages, and the --inject specs.
amc_add_test(NAME test_mpc
  SOURCES state_predictor_test.cpp prediction_error_test.cpp mpc_solver_test.cpp mpc_settings_test.cpp
          cartpole_swingup_test.cpp mpc_node_test.cpp fault_injection_test.cpp
  LIBS amc_mpc_node amc_test_allocation_counter
  LABEL unit)

# test_mpc_process: amc-mpc as a child process, over DDS and shared memory.
if(NOT AMC_UNIT_TESTS_ONLY)
  amc_add_test(NAME test_mpc_process SOURCES mpc_process_test.cpp LIBS amc_dds amc_shm LABEL integration)
  target_compile_definitions(test_mpc_process PRIVATE AMC_MPC_BIN="$<TARGET_FILE:amc-mpc>")
  add_dependencies(test_mpc_process amc-mpc)
endif()
