amc_add_test(NAME test_shm SOURCES gain_schedule_test.cpp hardware_port_test.cpp segment_cleanup_test.cpp LIBS amc_shm amc_test_allocation_counter)
if(NOT AMC_UNIT_TESTS_ONLY)
  add_executable(test_shm_peer shm_peer.cpp)
  target_link_libraries(test_shm_peer PRIVATE amc_shm)
  amc_add_test(NAME test_shm_process SOURCES shm_process_test.cpp LIBS amc_shm LABEL integration)
  target_compile_definitions(test_shm_process PRIVATE AMC_SHM_PEER="$<TARGET_FILE:test_shm_peer>")
  add_dependencies(test_shm_process test_shm_peer)
  # The amc-shm tool end to end, on a segment of its own that test_shm_peer writes.
  set(amc_shm_cli_test "shm: amc-shm inspects, refuses and removes segments, exit statuses 0, 1 and 2")
  add_test(NAME "${amc_shm_cli_test}"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/amc_shm_cli_test.sh $<TARGET_FILE_DIR:amc-shm>)
  set_tests_properties("${amc_shm_cli_test}" PROPERTIES LABELS integration TIMEOUT 60)
endif()
