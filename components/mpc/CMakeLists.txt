# amc_mpc: state prediction, the MPC step (predict, iLQG, schedule) and the
# prediction-error tracker, MpcSettings applied, the fault-injection specs, as
# plain classes; amc-mpc, the process around them.
add_library(amc_mpc src/mpc_solver.cpp src/fault_injection.cpp)
add_library(amc::mpc ALIAS amc_mpc)
target_include_directories(amc_mpc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(amc_mpc PUBLIC amc_optcon amc_model amc_shm amc_rt_loop Eigen3::Eigen)
target_compile_features(amc_mpc PUBLIC cxx_std_20)

if(NOT AMC_UNIT_TESTS_ONLY)
  add_executable(amc-mpc main.cpp)
  target_link_libraries(amc-mpc PRIVATE amc_mpc amc_process amc_dds amc_config amc_common)
endif()
