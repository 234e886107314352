# amc_model: the model interface, RK4 discretization with exact Jacobians,
# the odeint integrator, and the generated ballbot and cart-pole models.
# The generated code (src/generated/) comes from tools/model_gen/ and is
# committed; test/model checks that regenerating reproduces it byte for byte.
# Every src/*.cpp: a new robot's model joins by being there (README "Adding a robot").
file(GLOB model_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(amc_model ${model_sources})
add_library(amc::model ALIAS amc_model)
target_include_directories(amc_model
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src
)
# amc_config is public: robot_file.hpp declares readers over its TableReader
# and throws its ConfigError. The model classes themselves never read files.
target_link_libraries(amc_model PUBLIC Eigen3::Eigen Boost::headers amc_config)

