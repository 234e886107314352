# The whole system as separate processes under amc-launch (see demo_test.sh).
if(NOT AMC_UNIT_TESTS_ONLY)
  add_test(NAME "system: 15 s headless push-recovery demo under amc-launch"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/demo_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin 15)
  # Alone on the machine: the MPC takes a core, and the test measures the robot's balance.
  set_tests_properties("system: 15 s headless push-recovery demo under amc-launch"
                       PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 120)
endif()
