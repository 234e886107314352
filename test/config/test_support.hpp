// Helpers shared by the config tests.
#pragma once

#include <string>
#include <string_view>

#include <catch2/catch.hpp>

#include "amc/config/error.hpp"

namespace amc::config::test {

// Absolute path of a fixture under test/config/.
inline std::string fixture(std::string_view name) {
  return std::string(AMC_SOURCE_DIR) + "/test/config/" + std::string(name);
}

// what() of the ConfigError that `load` throws; fails the test when it does
// not throw one.
template <class Load>
std::string error_of(Load&& load) {
  try {
    load();
  } catch (const ConfigError& e) {
    return e.what();
  }
  FAIL("no ConfigError was thrown");
  return {};
}

}  // namespace amc::config::test
