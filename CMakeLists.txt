cmake_minimum_required(VERSION 3.25)
project(amc VERSION 0.1.0 LANGUAGES CXX)

# Adaptive real-time nonlinear MPC over DDS. See README.md and DESIGN notes in docs/.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Every executable lands in build/bin, every library in build/lib.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(AMC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(AMC_UNIT_TESTS_ONLY "Build only the libraries and unit tests (the sanitizer pass)" OFF)

option(AMC_FUZZ "Build the libFuzzer targets of test/fuzz (clang; with AMC_SANITIZE in the sanitizer pass)" OFF)

option(AMC_REQUIRE_INTEROP "Fail the configuration when Cyclone DDS, which the interop test needs, is missing" OFF)

option(AMC_NATIVE "Optimise for the CPU of the building machine (-march=native without AVX-512)" ON)

add_compile_options(-Wall -Wextra)
if(AMC_NATIVE)
  # The build runs where the binaries run (deploy/amc builds in place). Eigen's
  # fixed-size products use AVX2 and FMA then: the iLQG solve is ~20 % faster
  # than with the x86-64 baseline (SSE2). Not AVX-512: GCC 12 warns
  # (-Wmaybe-uninitialized) inside Eigen's AVX-512 kernels, and valgrind
  # cannot run AVX-512 code.
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag("-march=native -mno-avx512f" AMC_HAVE_MARCH_NATIVE)
  if(AMC_HAVE_MARCH_NATIVE)
    add_compile_options(-march=native -mno-avx512f)
  endif()
endif()
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  # Fast DDS 2.9's fastrtps/types/TypesBase.h declares operator== templates that
  # C++20's reversed candidates make ambiguous inside fastcdr/Cdr.h's templates
  # under clang. With Cdr.h parsed first, its bodies bind before those exist.
  add_compile_options(-include fastcdr/Cdr.h)
endif()
if(AMC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(AMC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "AMC_FUZZ needs clang's libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
endif()

find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(tinyxml2 REQUIRED)   # comes with libfastrtps-dev; used to locate errors in DDS profiles
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)  # JSON the monitor and amc-experiment write
find_package(Catch2 2 REQUIRED)
find_package(CLI11 2 REQUIRED CONFIG)  # header-only; amc_command_line (components/process)
# libmujoco-dev (the MuJoCo plant: components/sim, components/robots/mujoco). Its
# CMake target mujoco::mujoco names /usr/include/libqhull_r/, which only
# libqhull-dev brings, so the header and library are found directly.
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
find_library(MUJOCO_LIBRARY mujoco REQUIRED)
add_library(mujoco::mujoco SHARED IMPORTED)
set_target_properties(mujoco::mujoco PROPERTIES IMPORTED_LOCATION "${MUJOCO_LIBRARY}"
                                                INTERFACE_INCLUDE_DIRECTORIES "${MUJOCO_INCLUDE_DIR}")
find_package(Threads REQUIRED)

# Where the shipped configuration lives; binaries fall back to it when no path is given.
set(AMC_CONFIG_DIR ${CMAKE_SOURCE_DIR}/config)

include(CTest)
include(Catch)

add_subdirectory(idl)
add_subdirectory(components)
add_subdirectory(rt_loop)
add_subdirectory(supervisor)
if(BUILD_TESTING)
  add_subdirectory(test)
endif()
