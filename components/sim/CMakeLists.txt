# amc_sim: the simulated robot (scenario files, BallbotSimulator, sim.toml),
# and amc-sim, the process that paces it in real time on the hardware port.
add_library(amc_sim src/scenario.cpp src/simulator.cpp)
target_include_directories(amc_sim PUBLIC include)
target_link_libraries(amc_sim PUBLIC amc_model amc_config Eigen3::Eigen Boost::headers)

if(NOT AMC_UNIT_TESTS_ONLY)
  add_executable(amc-sim main.cpp)
  target_link_libraries(amc-sim PRIVATE amc_sim amc_shm amc_dds amc_process amc_model amc_common)
endif()
