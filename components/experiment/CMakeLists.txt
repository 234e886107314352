# amc_experiment: the simulated-clock runner (the processes' nodes in one
# thread), experiment files, the CSV and MCAP recorders, the runs of a sweep and what
# is written of them, the progress bar; amc-experiment is its shell.
add_library(amc_experiment src/experiment_file.cpp src/runner.cpp src/csv_recorder.cpp src/mcap_recorder.cpp
            src/output.cpp src/progress_bar.cpp)
target_include_directories(amc_experiment PUBLIC include)
target_link_libraries(amc_experiment PUBLIC amc_sim_node amc_sim_mujoco amc_rt_loop_node amc_mpc_node amc_estimator_node amc_supervisor amc_monitor amc_robots amc_shm amc_model
                                            amc_optcon amc_config Eigen3::Eigen)

if(NOT AMC_UNIT_TESTS_ONLY)
  add_executable(amc-experiment main.cpp)
  target_link_libraries(amc-experiment PRIVATE amc_experiment amc_process)
endif()
