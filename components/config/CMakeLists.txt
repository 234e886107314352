# amc_config: TOML loading into checked, typed settings (see reader.hpp).
add_library(amc_config
  src/checks.cpp
  src/error.cpp
  src/reader.cpp
  src/system_config.cpp)
target_include_directories(amc_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# toml++ stays private: the public headers do not include it. Debian's package
# ships the compiled library (TOML_HEADER_ONLY=0 comes with the target), so
# no translation unit here compiles the parser.
target_link_libraries(amc_config PRIVATE tomlplusplus::tomlplusplus)
# amc_common for log::Level, which SystemConfig holds.
target_link_libraries(amc_config PUBLIC amc_common)
target_compile_features(amc_config PUBLIC cxx_std_20)
