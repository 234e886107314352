# The real-time feedback loop: the control law with its local fallback
# (a plain class), tick statistics; the amc-rt-loop process arrives with the
# running system.
add_library(amc_rt_loop src/controller.cpp)
target_include_directories(amc_rt_loop PUBLIC include)
target_link_libraries(amc_rt_loop PUBLIC amc_shm amc_common Eigen3::Eigen)
