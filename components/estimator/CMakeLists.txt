# amc_estimator: the parameter estimator (ParameterEstimator<R>, a header
# template over robots::EstimableRobot), the loader of config/estimator.toml
# and which updates the running estimator logs (reason_log.hpp).
# ParameterEstimator<BallbotRobot> is compiled here once (ballbot_estimator.cpp).
add_library(amc_estimator src/ballbot_estimator.cpp src/estimator_settings.cpp src/fixed_text.cpp
            src/input_corruption.cpp src/reason_log.cpp)
add_library(amc::estimator ALIAS amc_estimator)
target_include_directories(amc_estimator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(amc_estimator PUBLIC amc_robots amc_model amc_config Eigen3::Eigen)

# amc_estimator_node: the node between the messages and the estimator
# (estimator_node.hpp) and the translations of ModelEstimate
# (model_estimate_message.hpp), for amc-estimator and for the MPC and the RT
# loop, which make their robot from the message.
add_library(amc_estimator_node INTERFACE)
target_link_libraries(amc_estimator_node INTERFACE amc_estimator amc_dds)

# amc-estimator, the process: EstimatorNode over DDS on the wall clock.
if(NOT AMC_UNIT_TESTS_ONLY)
  add_executable(amc-estimator main.cpp)
  target_link_libraries(amc-estimator PRIVATE amc_estimator_node amc_process amc_robots)
endif()
