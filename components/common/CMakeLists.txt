# Logging, the lock-free latest-value box, shutdown signals, the control mode: what every component uses.
add_library(amc_common src/clock.cpp src/control_mode.cpp src/log.cpp src/shutdown.cpp)
target_include_directories(amc_common PUBLIC include)
target_link_libraries(amc_common PUBLIC Threads::Threads)
