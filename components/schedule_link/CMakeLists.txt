# amc_schedule_link: gain schedules between hosts. The GainSchedule message
# and a schedule both ways (schedule_message.hpp, for the MPC that sends and
# the robot side that receives), and the receiver that orders and checks
# what arrives before the RT loop's local segment gets it
# (schedule_receiver.hpp, with the link faults tests put on it), and the
# thread that runs it on the robot's host (schedule_link_thread.hpp).
add_library(amc_schedule_link src/schedule_message.cpp src/schedule_receiver.cpp src/schedule_link_thread.cpp)
target_include_directories(amc_schedule_link PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(amc_schedule_link PUBLIC amc_dds amc_shm amc_common amc_realtime)
