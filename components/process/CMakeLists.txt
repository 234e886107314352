# What the process shells share: command line with --help, DDS settings and
# the ComponentStatus heartbeat, absolute-deadline sleeps and RT scheduling.
add_library(amc_process src/command_line.cpp src/realtime.cpp src/node.cpp)
target_include_directories(amc_process PUBLIC include)
target_link_libraries(amc_process PUBLIC amc_dds amc_config amc_common)
