# amc_monitor: what watching the system computes (RunSummary: the demo's status
# lines and summary); amc-monitor is the DDS shell around it.
add_library(amc_monitor src/run_summary.cpp src/csv_table.cpp)
target_include_directories(amc_monitor PUBLIC include)
target_link_libraries(amc_monitor PUBLIC Eigen3::Eigen)

if(NOT AMC_UNIT_TESTS_ONLY)
  add_executable(amc-monitor main.cpp)
  target_link_libraries(amc-monitor PRIVATE amc_monitor amc_process amc_model)
endif()
