amc_add_test(NAME test_sim
  SOURCES plant_test.cpp scenario_test.cpp simulator_test.cpp step_pacing_test.cpp
  LIBS amc_sim amc_sim_node amc_test_allocation_counter)

# The MuJoCo models against AMC's (rolling without slip), and the MuJoCo plant.
amc_add_test(NAME test_mujoco_plant
  SOURCES mujoco_consistency_test.cpp mujoco_plant_test.cpp
  LIBS amc_sim_mujoco amc_sim amc_test_allocation_counter)

# amc-sim as a process: port pacing, torque, DDS ground truth and pushes, SIGINT.
if(NOT AMC_UNIT_TESTS_ONLY)
  amc_add_test(NAME test_sim_process
    SOURCES sim_process_test.cpp
    LIBS amc_sim amc_shm amc_dds amc_process
    LABEL integration)
  target_compile_definitions(test_sim_process PRIVATE AMC_SIM_BIN="$<TARGET_FILE:amc-sim>")
  add_dependencies(test_sim_process amc-sim)
endif()
