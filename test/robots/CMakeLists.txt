# The robot descriptions and the registry. Every *_test.cpp here: a new
# robot's description test joins by being there (README "Adding a robot").
file(GLOB robot_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
amc_add_test(NAME test_robots SOURCES ${robot_tests} LIBS amc_robots NO_UNITY)
