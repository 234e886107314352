# supervisor: the adaptation layer (horizon, goal, cost scales), tasks as
# files, the watchdog that asks the RT loop for LQR when the MPC fails, and
# the node between them and the messages, for any robot (RobotDescription).
add_library(amc_supervisor src/task.cpp src/adaptation.cpp src/watchdog.cpp src/supervisor_config.cpp
            src/supervisor_node.cpp)
target_include_directories(amc_supervisor PUBLIC include)
target_link_libraries(amc_supervisor PUBLIC amc_config amc_robots amc_dds amc_common Eigen3::Eigen)

if(NOT AMC_UNIT_TESTS_ONLY)
  add_executable(amc-supervisor main.cpp)
  target_link_libraries(amc-supervisor PRIVATE amc_supervisor amc_optcon amc_process amc_dds amc_config amc_common)
endif()
