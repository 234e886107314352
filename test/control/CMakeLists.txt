# test_control: the control law of components/control (RtController's modes
# and fallbacks, the clipped LQR fallback law, lqr_fallback for the ballbot
# and the cart-pole) and the ballbot's fallback in closed loop on the
# simulator with the shipped rt_loop.toml (read by amc_rt_loop).
amc_add_test(NAME test_control SOURCES controller_test.cpp fallback_law_test.cpp fallback_closed_loop_test.cpp
             LIBS amc_control amc_rt_loop amc_sim amc_test_allocation_counter
  NO_UNITY)
