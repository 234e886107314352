// config/system.toml: what every process reads first.
#include "amc/config/system_config.hpp"
#include "config_fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace amc;
  return fuzz::fuzz_config_file(
      "", data, size, [](const auto& path, const auto&) { return config::load_system_config(path); },
      [](const config::SystemConfig& c) {
        fuzz::require(!c.robot.empty() && c.robot.size() <= 63, "a robot name the IDL cannot carry");
        fuzz::require(c.dds.domain_id >= 0 && c.dds.domain_id <= 232, "a DDS domain out of range");
        fuzz::require(c.dds.profiles_file.is_absolute(), "a profiles file not made absolute");
        fuzz::require(fuzz::finite_positive(c.gains.send_s), "a send length that is not positive");
        for (const auto& k : c.launch.components) {
          fuzz::require(!k.name.empty() && !k.executable.empty(), "a component without a name or executable");
          fuzz::require(k.restart_delay_s >= 0 && k.start_delay_s >= 0 && k.watchdog_s >= 0 &&
                            k.start_timeout_s > 0 && k.start_limit_interval_s >= 0,
                        "a negative launch time");
        }
      });
}
