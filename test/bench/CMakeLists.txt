# Benchmarks: binaries that print tables (not tests).
add_executable(amc-bench-model bench_model.cpp)   # ns per f, f+A+B, RK4 step, RK4 step + Jacobians
target_link_libraries(amc-bench-model PRIVATE amc_model)

add_executable(amc-bench-shm bench_shm.cpp)       # ns per step read, µs per schedule publish
target_link_libraries(amc-bench-shm PRIVATE amc_shm)

add_executable(amc-bench bench_ilqg.cpp)          # the paper's iLQG speed test (horizons 0.5-5 s, phase shares, kernel floor)
target_link_libraries(amc-bench PRIVATE amc_optcon amc_robots)

add_executable(amc-bench-wakeup bench_wakeup.cpp) # the machine's wake-up latency for a periodic RT thread (cyclictest-like)
target_link_libraries(amc-bench-wakeup PRIVATE amc_process amc_rt_loop)
