amc_add_test(NAME test_rt_loop SOURCES controller_test.cpp period_statistics_test.cpp feedback_loop_test.cpp rt_loop_config_test.cpp
                           fallback_law_test.cpp fallback_closed_loop_test.cpp
             LIBS amc_rt_loop amc_sim amc_test_allocation_counter
  NO_UNITY)
