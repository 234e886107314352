amc_add_test(NAME test_rt_loop SOURCES period_statistics_test.cpp feedback_loop_test.cpp rt_loop_config_test.cpp
                           rt_loop_node_test.cpp rt_thread_test.cpp
             LIBS amc_rt_loop_node amc_test_allocation_counter
  NO_UNITY)
