# amc_mpc: the MPC step for any robot (MpcSolver: state prediction, iLQG,
# schedule), the prediction-error tracker, MpcSettings applied, the
# fault-injection specs, as plain classes without DDS; amc_mpc_node, the node
# between the messages and the solver (for amc-mpc and amc-experiment);
# amc-mpc, the process.
add_library(amc_mpc src/fault_injection.cpp)
add_library(amc::mpc ALIAS amc_mpc)
target_include_directories(amc_mpc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(amc_mpc PUBLIC amc_control amc_optcon amc_model amc_robots amc_shm Eigen3::Eigen)
target_compile_features(amc_mpc PUBLIC cxx_std_20)

add_library(amc_mpc_node INTERFACE)
target_link_libraries(amc_mpc_node INTERFACE amc_mpc amc_dds amc_estimator_node)

if(NOT AMC_UNIT_TESTS_ONLY)
  add_executable(amc-mpc main.cpp)
  target_link_libraries(amc-mpc PRIVATE amc_mpc_node amc_process amc_robots amc_schedule_link)
endif()
