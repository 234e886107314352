# amc_control: the control law of the feedback loop, u = K_k [1; x] from a
# gain schedule with its local LQR fallback (clipped position error) and
# saturation, and the LQR fallback of any robot. Shared by the RT loop, which
# applies it, and the MPC's state prediction, which simulates it; neither
# DDS nor the RT loop's process code is here.
add_library(amc_control src/controller.cpp)
add_library(amc::control ALIAS amc_control)
target_include_directories(amc_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(amc_control PUBLIC amc_shm amc_common amc_optcon amc_model amc_robots Eigen3::Eigen)
