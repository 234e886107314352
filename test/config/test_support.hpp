// Helpers shared by the config tests.
#pragma once

#include "config_error.hpp"

#include <string>
#include <string_view>

#include <catch2/catch.hpp>

#include "amc/config/error.hpp"

namespace amc::config::test {

// Absolute path of a fixture under test/config/.
inline std::string fixture(std::string_view name) {
  return std::string(AMC_SOURCE_DIR) + "/test/config/" + std::string(name);
}

using amc::test::error_of;

}  // namespace amc::config::test
