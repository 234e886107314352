# amc_add_test(NAME <target> SOURCES ... LIBS ... [LABEL unit|integration] [SERIAL] [NO_UNITY])
# One Catch2 executable per area; every TEST_CASE becomes its own ctest test.
# Tests labelled "unit" also run in the ASan/UBSan pass.
function(amc_add_test)
  cmake_parse_arguments(T "SERIAL;NO_UNITY" "NAME;LABEL" "SOURCES;LIBS" ${ARGN})
  if(NOT T_LABEL)
    set(T_LABEL unit)
  endif()
  if(AMC_UNIT_TESTS_ONLY AND NOT T_LABEL STREQUAL "unit")
    return()
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE amc_test_main ${T_LIBS})
  target_compile_options(${T_NAME} PRIVATE ${AMC_TEST_OPTIMIZATION})
  # One translation unit per test executable: its files instantiate the same
  # Eigen and solver templates, which then compile once (test_mpc: 77 s of
  # CPU in five files, 36 s as one). NO_UNITY for files whose file-local
  # names collide.
  if(NOT T_NO_UNITY)
    set_target_properties(${T_NAME} PROPERTIES UNITY_BUILD ON)
  endif()
  set(serial FALSE)
  if(T_SERIAL)
    set(serial TRUE)   # for tests that inspect machine-wide state such as /dev/shm
  endif()
  # --warn NoTests: a ctest entry whose name matches no test case fails
  # rather than passing empty (a ';' or ']' in a name garbles CMake's list of
  # names into such entries).
  catch_discover_tests(${T_NAME}
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
    EXTRA_ARGS --warn NoTests
    PROPERTIES LABELS ${T_LABEL} RUN_SERIAL ${serial}
    TEST_PREFIX "${T_NAME}: ")
endfunction()

# The tests' own code is compiled for the compile time, not for speed (the
# libraries under test keep the build type's optimization): -O0 in the
# sanitizer pass (test_ilqg took 73 s at -O1 under ASan, 34 s at -O0), -O1
# in the others (the Eigen-heavy test files took 10-45 s each at -O3).
if(AMC_SANITIZE)
  set(AMC_TEST_OPTIMIZATION -O0)
else()
  set(AMC_TEST_OPTIMIZATION -O1)
endif()

# Catch2's main, compiled once.
add_library(amc_test_main STATIC test_main.cpp)
target_link_libraries(amc_test_main PUBLIC Catch2::Catch2)
# GCC 12 reports a false -Wmaybe-uninitialized inside libstdc++'s <regex>
# (used by Catch2's runner) when built with the sanitizers; not our code.
# -O0: Catch2's runner took 47 s to compile at -O2 and its speed does not
# matter (the tests' own code keeps the build type's optimization).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(test_main.cpp PROPERTIES COMPILE_OPTIONS "-O0;-Wno-maybe-uninitialized")
else()
  set_source_files_properties(test_main.cpp PROPERTIES COMPILE_OPTIONS "-O0")
endif()
target_compile_definitions(amc_test_main PUBLIC AMC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_include_directories(amc_test_main PUBLIC support)   # helpers every test may use

# Counting global operator new, for tests proving a hot path does not allocate.
add_library(amc_test_allocation_counter STATIC support/allocation_counter.cpp)
target_include_directories(amc_test_allocation_counter PUBLIC support)

# The scripted tests (system, monitor, interop, experiment, deploy) run with a
# slow python3 first on PATH, as on a machine whose python3 is a version
# manager's shim (~0.6 s a start): what they time must not depend on it. They
# call Debian's /usr/bin/python3 for what needs Python, never one per log line.
# Each of those folders calls amc_slow_python_first() after its add_test()s.
set(AMC_SLOW_PYTHON_DIR ${CMAKE_BINARY_DIR}/test/slow_python)
file(WRITE ${AMC_SLOW_PYTHON_DIR}/python3 "#!/bin/sh\n# A slow interpreter first on PATH (see test/CMakeLists.txt).\nsleep 0.6\nexec /usr/bin/python3 \"$@\"\n")
file(CHMOD ${AMC_SLOW_PYTHON_DIR}/python3 PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
function(amc_slow_python_first)
  get_property(scripted DIRECTORY PROPERTY TESTS)
  foreach(t IN LISTS scripted)
    set_property(TEST "${t}" APPEND PROPERTY ENVIRONMENT "PATH=${AMC_SLOW_PYTHON_DIR}:$ENV{PATH}")
  endforeach()
endfunction()

add_subdirectory(common)
add_subdirectory(config)
add_subdirectory(idl)
add_subdirectory(dds)
add_subdirectory(security)
add_subdirectory(process)
add_subdirectory(model)
add_subdirectory(robots)
add_subdirectory(optcon)
add_subdirectory(shm)
add_subdirectory(sim)
add_subdirectory(control)
add_subdirectory(estimator)
add_subdirectory(schedule_link)
add_subdirectory(rt_loop)
add_subdirectory(mpc)
add_subdirectory(launch)
add_subdirectory(monitor)
add_subdirectory(foxglove)
add_subdirectory(ctl)
add_subdirectory(supervisor)
add_subdirectory(experiment)
add_subdirectory(system)
add_subdirectory(deploy)
add_subdirectory(interop)
add_subdirectory(fuzz)
if(NOT AMC_UNIT_TESTS_ONLY)
  add_subdirectory(bench)
endif()

