# supervisor: the adaptation layer (horizon, goal, cost scales), tasks as
# files, and the watchdog that asks the RT loop for LQR when the MPC fails.
add_library(amc_supervisor src/task.cpp src/adaptation.cpp src/watchdog.cpp src/supervisor_config.cpp)
target_include_directories(amc_supervisor PUBLIC include)
target_link_libraries(amc_supervisor PUBLIC amc_config Eigen3::Eigen)

if(NOT AMC_UNIT_TESTS_ONLY)
  add_executable(amc-supervisor main.cpp)
  target_link_libraries(amc-supervisor PRIVATE amc_supervisor amc_model amc_optcon amc_process amc_dds amc_config amc_common)
endif()
