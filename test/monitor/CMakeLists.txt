amc_add_test(NAME test_monitor
             SOURCES run_summary_test.cpp run_csv_test.cpp csv_table_test.cpp rate_stats_test.cpp json_test.cpp record_file_test.cpp
                     topic_graph_test.cpp mcap_file_test.cpp foxglove_protocol_test.cpp live_views_test.cpp
             LIBS amc_monitor
  NO_UNITY)

# The topic tools against the whole system under amc-launch (monitor_cli_test.sh).
if(NOT AMC_UNIT_TESTS_ONLY)
  add_test(NAME "monitor: list, hz, echo, status, record and play against the running system"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/monitor_cli_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties("monitor: list, hz, echo, status, record and play against the running system"
                       PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 120)
endif()

# amc-monitor's DDS side in one process (domains 115-117).
amc_add_test(NAME test_monitor_dds SOURCES monitor_dds_test.cpp LIBS amc_monitor_dds)

amc_slow_python_first()  # test/CMakeLists.txt
