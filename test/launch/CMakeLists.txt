# The Launcher's logic on a fake spawner and a fake clock; the stale-segment cleanup.
amc_add_test(NAME test_launch
  SOURCES launcher_test.cpp plan_test.cpp units_test.cpp
  LIBS amc_launch amc_shm)
if(NOT AMC_UNIT_TESTS_ONLY)
  # A component to launch: prints, fails, ignores SIGTERM or holds a gain schedule, as told.
  add_executable(test_launch_child launch_child.cpp)
  target_link_libraries(test_launch_child PRIVATE amc_shm amc_process)
  # Real processes: ChildProcesses, and the amc-launch binary end to end.
  amc_add_test(NAME test_launch_process
    SOURCES child_processes_test.cpp launch_process_test.cpp
    LIBS amc_launch amc_shm LABEL integration)
  target_compile_definitions(test_launch_process PRIVATE
    AMC_LAUNCH_BIN="$<TARGET_FILE:amc-launch>"
    AMC_LAUNCH_CHILD="$<TARGET_FILE:test_launch_child>")
  add_dependencies(test_launch_process amc-launch test_launch_child)
endif()
