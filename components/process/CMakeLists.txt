# What the process shells share: command line with --help (CLI11), DDS settings and
# the ComponentStatus heartbeat, the systemd notify protocol (libsystemd's
# sd_notify); and, without DDS, absolute-deadline sleeps and RT scheduling
# (amc_realtime: the RT loop's library needs them, not DDS) and the command
# line (amc_command_line).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
add_library(amc_realtime src/realtime.cpp)
target_link_libraries(amc_realtime PUBLIC amc_common)
target_include_directories(amc_realtime PUBLIC include)
add_library(amc_command_line src/command_line.cpp)
target_include_directories(amc_command_line PUBLIC include)
target_link_libraries(amc_command_line PRIVATE CLI11::CLI11)
add_library(amc_process src/node.cpp src/service_notifier.cpp)
target_include_directories(amc_process PUBLIC include)
target_link_libraries(amc_process PUBLIC amc_command_line amc_realtime amc_dds amc_config amc_common PRIVATE PkgConfig::LIBSYSTEMD)
