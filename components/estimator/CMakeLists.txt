# amc_estimator: the parameter estimator (ParameterEstimator<R>, a header
# template over robots::EstimableRobot) and the loader of config/estimator.toml.
# ParameterEstimator<BallbotRobot> is compiled here once (ballbot_estimator.cpp).
add_library(amc_estimator src/ballbot_estimator.cpp src/estimator_settings.cpp src/fixed_text.cpp
            src/input_corruption.cpp)
add_library(amc::estimator ALIAS amc_estimator)
target_include_directories(amc_estimator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(amc_estimator PUBLIC amc_robots amc_model amc_config Eigen3::Eigen)

# amc_estimator_node: the node between the messages and the estimator
# (estimator_node.hpp) and the translations of ModelEstimate
# (model_estimate_message.hpp), for amc-estimator and for the MPC and the RT
# loop, which make their robot from the message.
add_library(amc_estimator_node INTERFACE)
target_link_libraries(amc_estimator_node INTERFACE amc_estimator amc_dds)
