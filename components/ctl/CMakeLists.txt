# amc_ctl: the operator's requests as messages, checked (requests.hpp), and
# their delivery to a running system with its answers (delivery.hpp).
# amc-ctl: the command line (goal, task, push, mode, status) around them.
add_library(amc_ctl src/requests.cpp src/delivery.cpp)
target_include_directories(amc_ctl PUBLIC include)
target_link_libraries(amc_ctl PUBLIC amc_dds amc_idl amc_common PRIVATE Eigen3::Eigen)  # Eigen: dds/convert.hpp

if(NOT AMC_UNIT_TESTS_ONLY)
  add_executable(amc-ctl main.cpp)
  target_link_libraries(amc-ctl PRIVATE amc_ctl amc_process amc_config amc_common)
endif()
