# DDS Security documents from the topic table; amc-security (deploy/amc certs signs what it prints).
add_library(amc_security src/documents.cpp)
target_include_directories(amc_security PUBLIC include)
target_link_libraries(amc_security PUBLIC amc_dds)

if(NOT AMC_UNIT_TESTS_ONLY)  # the sanitizer pass builds libraries and unit tests only
  add_executable(amc-security main.cpp)
  target_link_libraries(amc-security PRIVATE amc_security amc_config amc_process)
endif()
