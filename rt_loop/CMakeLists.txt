# The real-time feedback loop: one tick with its I/O (FeedbackLoop: hardware
# port in, schedule step, the control law of components/control, torques
# out), the hand-over of schedule readers, tick statistics, the RT thread,
# the settings of config/rt_loop.toml (amc_rt_loop, no DDS); the node that
# translates between the ticks and the messages (amc_rt_loop_node, for
# amc-rt-loop and amc-experiment); amc-rt-loop, the process.
add_library(amc_rt_loop src/rt_loop_config.cpp)
target_include_directories(amc_rt_loop PUBLIC include)
target_link_libraries(amc_rt_loop PUBLIC amc_control amc_shm amc_common amc_config amc_realtime Eigen3::Eigen)

add_library(amc_rt_loop_node INTERFACE)
target_link_libraries(amc_rt_loop_node INTERFACE amc_rt_loop amc_robots amc_dds amc_estimator_node)

if(NOT AMC_UNIT_TESTS_ONLY)
  add_executable(amc-rt-loop main.cpp)
  target_link_libraries(amc-rt-loop PRIVATE amc_rt_loop_node amc_process amc_schedule_link)
endif()
