# Benchmarks: binaries that print tables (not tests).
add_executable(amc-bench-model bench_model.cpp)
target_link_libraries(amc-bench-model PRIVATE amc_model)
if(TARGET amc_shm)
  add_executable(amc-bench-shm bench_shm.cpp)
  target_link_libraries(amc-bench-shm PRIVATE amc_shm)
endif()
if(TARGET amc_optcon)
  # amc-bench: the paper's iLQG speed test (horizons 0.5-5 s, phase shares, kernel floor).
  add_executable(amc-bench bench_ilqg.cpp)
  target_link_libraries(amc-bench PRIVATE amc_optcon)
endif()
