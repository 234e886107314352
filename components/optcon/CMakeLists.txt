# amc_optcon: costs, iLQG and LQR (header templates over the model interface),
# the paper's ballbot cost, and the loader of config/mpc.toml.
add_library(amc_optcon
  src/ballbot_cost.cpp
  src/mpc_config.cpp
  src/step_team.cpp
)
add_library(amc::optcon ALIAS amc_optcon)
target_include_directories(amc_optcon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(amc_optcon PUBLIC amc_model amc_config Eigen3::Eigen Threads::Threads)
target_compile_features(amc_optcon PUBLIC cxx_std_20)
