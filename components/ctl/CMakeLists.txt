# amc-ctl: the operator's command line to a running system (goal, task, push, mode, status).
if(NOT AMC_UNIT_TESTS_ONLY)
  add_executable(amc-ctl main.cpp)
  target_link_libraries(amc-ctl PRIVATE amc_process amc_dds amc_config amc_common)
endif()
