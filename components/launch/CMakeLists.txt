# amc_launch: the embedded default's process supervisor (see launcher.hpp),
# wired to signals, the clock and fork/exec (supervision.hpp); the systemd
# units of the same plan (units.hpp). amc-launch: its command line.
add_library(amc_launch
  src/launcher.cpp
  src/plan.cpp
  src/child_processes.cpp
  src/notify_socket.cpp
  src/supervision.cpp
  src/units.cpp)
target_include_directories(amc_launch PUBLIC include)
target_link_libraries(amc_launch PUBLIC amc_config amc_common PRIVATE amc_shm)

if(NOT AMC_UNIT_TESTS_ONLY)  # the sanitizer pass builds libraries and unit tests only
  add_executable(amc-launch main.cpp)
  target_link_libraries(amc-launch PRIVATE amc_launch amc_command_line)
endif()
