// what() of the ConfigError that `load` throws; fails the test when it does
// not throw one. For every test of a file loader.
#pragma once

#include <catch2/catch.hpp>

#include <string>

#include "amc/config/error.hpp"

namespace amc::test {

template <class Load>
std::string error_of(Load&& load) {
  try {
    load();
  } catch (const amc::config::ConfigError& e) {
    return e.what();
  }
  FAIL("no ConfigError was thrown");
  return {};
}

}  // namespace amc::test
