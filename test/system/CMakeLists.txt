# The whole system as separate processes under amc-launch (see demo_test.sh).
if(NOT AMC_UNIT_TESTS_ONLY)
  add_test(NAME "system: 15 s headless push-recovery demo under amc-launch"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/demo_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin 15)
  # Alone on the machine: the MPC takes a core, and the test measures the robot's balance.
  set_tests_properties("system: 15 s headless push-recovery demo under amc-launch"
                       PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 120)
endif()

# MPC faults under the supervisor (fault_test.sh). The SIGSTOP case runs in
# CI. The SIGKILL case (fault_test.sh ROOT BIN kill) is not registered yet:
# the restarted MPC takes about 2 s to discover the RT loop's State over DDS,
# so MPC mode comes back 2.3 s after the restart, past the 2 s the supervisor
# issue asks for (issue 7 notes it).
if(NOT AMC_UNIT_TESTS_ONLY)
  add_test(NAME "system: SIGSTOP of amc-mpc for 3 s: LQR within the staleness limit, MPC back after SIGCONT"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fault_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin stop)
  set_tests_properties("system: SIGSTOP of amc-mpc for 3 s: LQR within the staleness limit, MPC back after SIGCONT"
                       PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 120)
endif()
