# The DDS layer: participant factory over the XML profiles, typed writers/readers.
add_library(amc_dds src/participant.cpp src/discovery.cpp)
target_include_directories(amc_dds PUBLIC include)
target_link_libraries(amc_dds PUBLIC amc_idl amc_common fastrtps fastcdr PRIVATE tinyxml2::tinyxml2)
