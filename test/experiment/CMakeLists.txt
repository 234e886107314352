# The simulated-clock runner (amc_experiment): determinism, the delay model,
# the far-setpoint contrast, experiment files, the runs of a sweep and what
# is written of them. SERIAL: its runs create shared-memory segments, which
# the segment tests count.
amc_add_test(NAME test_experiment
  SOURCES experiment_test.cpp output_test.cpp
  LIBS amc_experiment
  SERIAL)

# The estimator in the runner: 60 s plant-mismatch runs with and without it,
# corrupted estimator input. Integration, not unit: a minute of simulated
# clock each, minutes under the sanitizers.
amc_add_test(NAME test_experiment_estimation
  SOURCES estimation_test.cpp
  LIBS amc_experiment
  LABEL integration
  SERIAL)

# Control-limited MPC: the push-recovery scenario with 5 N m motors, planned
# with and without the limits. Two minutes of simulated clock: integration.
amc_add_test(NAME test_experiment_torque_limits
  SOURCES torque_limits_test.cpp
  LIBS amc_experiment
  LABEL integration
  SERIAL)

# The far-setpoint comparison through amc-experiment (the paper's video claim).
if(NOT AMC_UNIT_TESTS_ONLY)
  add_test(NAME "experiment: far setpoints - plain LQR is lost beyond some distance, the adaptive MPC arrives from all"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/far_setpoint_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties("experiment: far setpoints - plain LQR is lost beyond some distance, the adaptive MPC arrives from all"
                       PROPERTIES LABELS integration TIMEOUT 300)
endif()

amc_slow_python_first()  # test/CMakeLists.txt
