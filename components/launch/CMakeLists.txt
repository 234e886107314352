# amc_launch: the embedded default's process supervisor (see launcher.hpp),
# and amc-launch, the shell that wires it to signals, the clock and fork/exec.
add_library(amc_launch
  src/launcher.cpp
  src/plan.cpp
  src/child_processes.cpp
  src/segment_cleanup.cpp
  src/notify_socket.cpp
  src/units.cpp)
target_include_directories(amc_launch PUBLIC include)
target_link_libraries(amc_launch PUBLIC amc_config amc_common PRIVATE amc_shm)

if(NOT AMC_UNIT_TESTS_ONLY)  # the sanitizer pass builds libraries and unit tests only
  add_executable(amc-launch main.cpp)
  target_link_libraries(amc-launch PRIVATE amc_launch)
endif()
