# amc_robots: the robot descriptions (robot.hpp's Robot concept): for each
# robot its model, task space, goal state, tilt, limits and pushes; and the
# registry that picks one by its robot file. Everything robot-specific lives
# here and in the models of components/model; the sim, RT loop, MPC,
# supervisor and monitor are written against the concept.
# Every src/*.cpp: a new robot's description joins by being there; its
# registration is one line in registry.hpp (README "Adding a robot").
file(GLOB robot_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(amc_robots ${robot_sources})
add_library(amc::robots ALIAS amc_robots)
target_include_directories(amc_robots PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(amc_robots PUBLIC amc_model Eigen3::Eigen)

# amc_robots_mujoco: where each robot's state, inputs and pushes sit in its
# MuJoCo model (include/amc/robots/mujoco_binding.hpp), for the MuJoCo plant.
add_library(amc_robots_mujoco mujoco/mujoco_binding.cpp)
target_link_libraries(amc_robots_mujoco PUBLIC amc_robots mujoco::mujoco)

# amc-model: evaluate f, A, B at a state, or linearize at the goal state, of
# the robot a robot file describes (amc-model --help). Here rather than in
# components/model because it picks the robot through the registry.
if(NOT AMC_UNIT_TESTS_ONLY)  # the sanitizer pass builds libraries and unit tests only
  add_executable(amc-model tools/amc_model_main.cpp tools/model_report.cpp)
  target_link_libraries(amc-model PRIVATE amc_robots amc_process nlohmann_json::nlohmann_json)
endif()
