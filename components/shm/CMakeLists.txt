# Lock-free shared-memory channels: the MPC's gain schedule, the hardware port.
add_library(amc_shm src/segment.cpp src/gain_schedule.cpp src/hardware_port.cpp src/segment_cleanup.cpp)
target_include_directories(amc_shm PUBLIC include)
target_link_libraries(amc_shm PUBLIC Eigen3::Eigen Boost::headers Threads::Threads rt)

if(NOT AMC_UNIT_TESTS_ONLY)  # the sanitizer pass builds libraries and unit tests only
  # The tool, not the library, takes amc_process (its command line and clock):
  # the shm library stays below the process shells that use it.
  add_executable(amc-shm tools/amc_shm_main.cpp tools/shm_report.cpp)
  target_link_libraries(amc-shm PRIVATE amc_shm amc_process)
endif()
