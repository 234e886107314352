# Shared libraries of the components, one folder each.
add_subdirectory(common)   # logging, latest-value box, shutdown signals
add_subdirectory(config)   # TOML loading into checked, typed settings
add_subdirectory(dds)      # participant factory over the XML profiles, typed readers/writers
# Folders that arrive with work in progress are included once they have a CMakeLists.txt.
foreach(dir
    model    # model interface, RK4 discretization, ballbot, cart-pole
    optcon   # costs, iLQG, LQR
    shm      # the lock-free double buffer: gain schedule, hardware port
    launch)  # amc-launch, the embedded default's process supervisor
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
