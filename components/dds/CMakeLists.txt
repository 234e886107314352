# The DDS layer: participant factory over the XML profiles, typed writers/readers,
# the access table and the credential checks of DDS Security (OpenSSL, which Fast DDS's plugins use too).
find_package(OpenSSL REQUIRED)
add_library(amc_dds src/participant.cpp src/discovery.cpp src/access.cpp src/security.cpp)
target_include_directories(amc_dds PUBLIC include)
target_link_libraries(amc_dds PUBLIC amc_idl amc_common fastrtps fastcdr PRIVATE tinyxml2::tinyxml2 OpenSSL::Crypto)
