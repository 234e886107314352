// What the amc-monitor commands share: the --system option and the
// configuration it names, a topic by its name, the end of a --duration.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

#include "amc/config/system_config.hpp"
#include "amc/monitor/topic_table.hpp"
#include "amc/process/command_line.hpp"

namespace amc::monitor {

// --system FILE, by default config/system.toml, and --identity NAME (DDS Security).
void add_system_option(process::CommandLine& cl);
// The configuration of --system (its log level applied), or nullopt after logging why.
std::optional<config::SystemConfig> load_system(const process::CommandLine& cl);
// The topic of that name (below the prefix or in full), or nullptr after
// saying on stderr which topics there are.
const TopicEntry* topic_or_complain(std::string_view name, const config::SystemConfig& system);
// The CLOCK_MONOTONIC time duration_s from now; 0 (never) for a duration of 0.
std::uint64_t end_after(double duration_s);
// Whether end_ns (from end_after) has come.
bool past(std::uint64_t end_ns);

}  // namespace amc::monitor
