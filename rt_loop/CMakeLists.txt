# The real-time feedback loop: the control law with its local fallback
# (a plain class), one tick with its I/O (FeedbackLoop), tick statistics,
# the settings of config/rt_loop.toml, the ballbot's LQR fallback law;
# amc-rt-loop is the process.
add_library(amc_rt_loop src/controller.cpp src/rt_loop_config.cpp src/ballbot_fallback.cpp)
target_include_directories(amc_rt_loop PUBLIC include)
target_link_libraries(amc_rt_loop PUBLIC amc_shm amc_common amc_config amc_process amc_optcon amc_model Eigen3::Eigen)

if(NOT AMC_UNIT_TESTS_ONLY)
  add_executable(amc-rt-loop main.cpp)
  target_link_libraries(amc-rt-loop PRIVATE amc_rt_loop amc_optcon amc_model amc_process)
endif()
