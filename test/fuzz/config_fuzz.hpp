// The shape every configuration fuzz target has: the input becomes a file
// of one kind, its loader reads it, and a refusal is a config::ConfigError
// (any other exception escapes and libFuzzer reports it). What the loader
// accepts is handed to `check`, which asserts what every user of that kind
// of file relies on.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string_view>

#include "amc/config/error.hpp"
#include "fuzz_support.hpp"

namespace amc::fuzz {

template <class Load, class Check>
int fuzz_config_file(std::string_view subdir, const std::uint8_t* data, std::size_t size, Load&& load,
                     Check&& check) {
  static InputFile file(subdir);
  const std::filesystem::path& path = file.write(data, size);
  try {
    check(load(path, file.config_dir()));
  } catch (const config::ConfigError& e) {
    // A refusal names a file and says what is wrong with it.
    require(!e.file().empty() && !e.problem().empty(), "a refusal that does not say where or what");
  }
  return 0;
}

inline bool finite_positive(double v) { return v > 0 && v < 1e300; }

}  // namespace amc::fuzz
