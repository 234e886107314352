# test_optcon: costs, LQR (against scipy's DARE solver), iLQG, the box QP of
# its control-limited backward pass, the MPC file,
# and that a solve allocates nothing. The LQR reference comes from
# solve_dare.py run by the system interpreter (Debian's python3-scipy), not by
# whatever python3 is first on PATH.
set(AMC_SCIPY_PYTHON /usr/bin/python3 CACHE FILEPATH "Python interpreter with SciPy for test/optcon/solve_dare.py")
# The problems both test executables solve, compiled once (30 s of Eigen).
add_library(amc_optcon_test_support STATIC optcon_test_support.cpp)
target_link_libraries(amc_optcon_test_support PUBLIC amc_optcon)
target_include_directories(amc_optcon_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(amc_optcon_test_support PRIVATE ${AMC_TEST_OPTIMIZATION})
amc_add_test(NAME test_optcon
  SOURCES cost_test.cpp lqr_test.cpp ilqg_test.cpp box_qp_test.cpp mpc_config_test.cpp
  LIBS amc_optcon amc_optcon_test_support amc_test_allocation_counter
  LABEL unit)
target_compile_definitions(test_optcon PRIVATE AMC_SCIPY_PYTHON="${AMC_SCIPY_PYTHON}")

# test_optcon_ipopt: the same discretized problems solved by IPOPT (Debian's
# coinor-libipopt-dev, test-only); iLQG must reach IPOPT's optimum. It solves
# 3 s horizons with a limited-memory Hessian, so it is an integration test.
if(NOT AMC_UNIT_TESTS_ONLY)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
  amc_add_test(NAME test_optcon_ipopt
    SOURCES ipopt_test.cpp
    LIBS amc_optcon amc_optcon_test_support PkgConfig::IPOPT
    LABEL integration)
endif()
