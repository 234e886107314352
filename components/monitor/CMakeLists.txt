# amc_monitor: what watching the system computes, without DDS (RunSummary:
# the demo's status lines and summary; the rate statistics of hz; the JSON
# of every message; the record files (.amcrec, MCAP); the discovery listing; the status
# dashboard; the live views and the Foxglove WebSocket protocol of serve). amc_monitor_dds: the DDS side of the tools (typed taps and
# players per topic, the discovery listener) and the commands. amc-monitor
# picks a command.
add_library(amc_monitor src/run_summary.cpp src/run_csv.cpp src/csv_table.cpp src/rate_stats.cpp src/json.cpp src/record_file.cpp
            src/mcap_file.cpp src/topic_graph.cpp src/dashboard.cpp src/live_views.cpp src/foxglove_protocol.cpp)
target_include_directories(amc_monitor PUBLIC include)
# MCAP: the reference C++ library, header-only, vendored (third_party/mcap); its chunks zstd- or lz4-compressed.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
target_include_directories(amc_monitor SYSTEM PUBLIC ${PROJECT_SOURCE_DIR}/third_party/mcap/include)
target_link_libraries(amc_monitor PRIVATE PkgConfig::ZSTD PkgConfig::LZ4)
# nlohmann_json PUBLIC: json.hpp and run_summary.hpp name its types.
target_link_libraries(amc_monitor PUBLIC Eigen3::Eigen amc_idl amc_robots amc_common nlohmann_json::nlohmann_json)

# src/commands/: the amc-monitor commands (commands.hpp) and what they share (command_support.hpp).
add_library(amc_monitor_dds src/topic_table.cpp src/discovery.cpp
            src/commands/command_support.cpp src/commands/summary_command.cpp src/commands/list_command.cpp
            src/commands/hz_command.cpp src/commands/echo_command.cpp src/commands/status_command.cpp
            src/commands/record_command.cpp src/commands/play_command.cpp src/commands/convert_command.cpp)
target_link_libraries(amc_monitor_dds PUBLIC amc_monitor amc_dds amc_process)

# amc_foxglove_server: the WebSocket server of serve on Boost.Beast (header-only,
# with Asio; slow to compile, so one file and only the tool builds it).
if(NOT AMC_UNIT_TESTS_ONLY)
  find_package(Threads REQUIRED)
  add_library(amc_foxglove_server src/foxglove_server.cpp)
  target_link_libraries(amc_foxglove_server PUBLIC amc_monitor PRIVATE Boost::boost Threads::Threads amc_common)
  target_sources(amc_monitor_dds PRIVATE src/commands/serve_command.cpp)
  target_link_libraries(amc_monitor_dds PUBLIC amc_foxglove_server)
endif()

if(NOT AMC_UNIT_TESTS_ONLY)
  add_executable(amc-monitor main.cpp)
  target_link_libraries(amc-monitor PRIVATE amc_monitor amc_monitor_dds amc_process amc_robots)
endif()
