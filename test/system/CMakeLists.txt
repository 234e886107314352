# The whole system as separate processes under amc-launch (see demo_test.sh).
if(NOT AMC_UNIT_TESTS_ONLY)
  add_test(NAME "system: 15 s headless push-recovery demo under amc-launch"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/demo_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin 15)
  # Alone on the machine: the MPC takes a core, and the test measures the robot's balance.
  set_tests_properties("system: 15 s headless push-recovery demo under amc-launch"
                       PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 120)
endif()

# The same demo with iLQG's time budget at half the solve time: cut short solves, the robot still balanced.
if(NOT AMC_UNIT_TESTS_ONLY)
  add_test(NAME "system: the demo with a time budget of half the solve time: solves cut short, no fall"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/demo_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin 15 budget)
  set_tests_properties("system: the demo with a time budget of half the solve time: solves cut short, no fall"
                       PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 120)
endif()

# The cart-pole's system: swung up from hanging down by the same components.
if(NOT AMC_UNIT_TESTS_ONLY)
  add_test(NAME "system: cart-pole swung up and held under amc-launch (30 s: goal moves, pushes)"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/demo_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin 30 cartpole)
  set_tests_properties("system: cart-pole swung up and held under amc-launch (30 s: goal moves, pushes)"
                       PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 120)
endif()

# A plant that is not the robot file (rezero_mismatch.toml): with the estimator its estimate reaches the MPC and
# the RT loop and the ball holds the goal; without it (amc-launch --without estimator) the ball stays away.
if(NOT AMC_UNIT_TESTS_ONLY)
  foreach(case
      "mismatch|a plant off its model: the estimate is applied by the MPC and the RT loop, the ball ends within 1 cm of the goal"
      "mismatch-no-estimation|the same plant without the estimator: no estimate, the ball ends farther than 10 cm from the goal")
    string(REPLACE "|" ";" parts "${case}")
    list(GET parts 0 kind)
    list(GET parts 1 title)
    add_test(NAME "system: ${title}"
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/demo_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin 16 ${kind})
    set_tests_properties("system: ${title}" PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 120)
  endforeach()
endif()

# Faults under the supervisor (fault_test.sh), one launched system each.
if(NOT AMC_UNIT_TESTS_ONLY)
  foreach(case
      "kill stop|SIGKILL and SIGSTOP of amc-mpc: LQR within the staleness limit, MPC back within 2 s"
      "nan|NaN gains injected into amc-mpc: LQR, no non-finite torque applied"
      "supervisor|SIGKILL of amc-supervisor: MPC mode holds, it is restarted, and a bad task file is refused with its position")
    string(REPLACE "|" ";" parts "${case}")
    list(GET parts 0 faults)
    list(GET parts 1 title)
    separate_arguments(fault_args UNIX_COMMAND "${faults}")
    add_test(NAME "system: ${title}"
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fault_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin ${fault_args})
    set_tests_properties("system: ${title}" PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 120)
  endforeach()
endif()

# The supervisor's adaptation (adaptation_test.sh, checked by check_adaptation.py).
if(NOT AMC_UNIT_TESTS_ONLY)
  foreach(case
      "horizon|experiment 1: the horizon follows clamp(k_T d + k_tilt tilt, 0.5, T_max) within one MPC cycle, LQR holds the live goal"
      "profile|experiment 2: the goal follows the task's ramps and step, the ball follows the goal")
    string(REPLACE "|" ";" parts "${case}")
    list(GET parts 0 mode)
    list(GET parts 1 title)
    add_test(NAME "system: ${title}"
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/adaptation_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin ${mode})
    set_tests_properties("system: ${title}" PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 120)
  endforeach()
endif()

# The components' sd_notify protocol against a socket of the test's own
# (READY=1, WATCHDOG=1 every half interval, silence while the MPC's loop stalls).
if(NOT AMC_UNIT_TESTS_ONLY)
  add_test(NAME "system: READY=1 and WATCHDOG=1 from sim, RT loop, MPC and estimator, no WATCHDOG=1 while the MPC's loop stalls"
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/notify_test.py ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties("system: READY=1 and WATCHDOG=1 from sim, RT loop, MPC and estimator, no WATCHDOG=1 while the MPC's loop stalls"
                       PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 60)
endif()

# A system test that fails leaves no processes and no /dev/shm segments behind.
if(NOT AMC_UNIT_TESTS_ONLY)
  add_test(NAME "system: a failing system test removes its processes and its robot's segments"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cleanup_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties("system: a failing system test removes its processes and its robot's segments"
                       PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 60)
endif()

amc_slow_python_first()  # test/CMakeLists.txt

# The system split over two hosts (network namespaces, a veth pair; deploy/amc demo --two-hosts), root only.
if(NOT AMC_UNIT_TESTS_ONLY)
  foreach(case
      "split|20 s push-recovery demo split over two network namespaces: no fall, at the goal, MPC at 150 Hz, sockets on the link only"
      "cut|the link cut for 2 s: LQR within the age limit and a tick, no fall, MPC again within 1.5 s"
      "loss10|10 % of the frames lost: no fall, MPC 90 % of the time or more"
      "loss30|30 % of the frames lost: no fall"
      "delay|schedules held 50 ms: no fall, the predicted delay follows, prediction pays"
      "reorder|schedules out of order for 2 s: no fall, the overtaken ones dropped, none applied after a newer one"
      "offset|the planner's clock 1000 s ahead: no fall, at the goal, nothing refused")
    string(REPLACE "|" ";" parts "${case}")
    list(GET parts 0 kind)
    list(GET parts 1 title)
    add_test(NAME "system: two hosts: ${title}"
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/two_hosts_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin ${kind})
    set_tests_properties("system: two hosts: ${title}" PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 120)
  endforeach()
endif()

# DDS Security between the two hosts (deploy/amc demo --two-hosts --secure), root only: rogue
# participants, the observer's permissions, another CA, a capture of the link against a plain run.
if(NOT AMC_UNIT_TESTS_ONLY)
  add_test(NAME "system: two hosts with DDS Security: no rogue reads or commands, the link carries no name nor sample in the clear"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/secure_two_hosts_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties("system: two hosts with DDS Security: no rogue reads or commands, the link carries no name nor sample in the clear"
                       PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 180)
endif()
