# Shared libraries of the components, one folder each.
add_subdirectory(common)   # logging, latest-value box, shutdown signals
add_subdirectory(config)   # TOML loading into checked, typed settings
add_subdirectory(dds)      # participant factory over the XML profiles, typed readers/writers
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/model/CMakeLists.txt)
  add_subdirectory(model)  # model interface, RK4 discretization, ballbot, cart-pole
endif()
