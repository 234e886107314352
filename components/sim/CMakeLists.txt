# amc_sim: the simulated robot for any robot description (scenario files,
# Simulator, sim.toml, the pacing of its steps on the clock, the plant of a
# robot file), without DDS;
# amc_sim_mujoco, the MuJoCo plant;
# amc_sim_node, the node between it and the messages (for amc-sim and
# amc-experiment); amc-sim, the process that paces it in real time on the
# hardware port.
add_library(amc_sim src/plant.cpp src/scenario.cpp src/simulator.cpp src/step_pacing.cpp)
target_include_directories(amc_sim PUBLIC include)
target_link_libraries(amc_sim PUBLIC amc_robots amc_model amc_config amc_realtime amc_common Eigen3::Eigen Boost::headers)

# amc_sim_mujoco: the MuJoCo plant behind the Simulator (mujoco_plant.hpp).
add_library(amc_sim_mujoco src/mujoco_plant.cpp)
target_link_libraries(amc_sim_mujoco PUBLIC amc_sim amc_robots_mujoco mujoco::mujoco)

add_library(amc_sim_node src/sim_node.cpp)
target_link_libraries(amc_sim_node PUBLIC amc_sim amc_dds)

if(NOT AMC_UNIT_TESTS_ONLY)
  add_executable(amc-sim main.cpp)
  target_link_libraries(amc-sim PRIVATE amc_sim_node amc_sim_mujoco amc_shm amc_process)
endif()
