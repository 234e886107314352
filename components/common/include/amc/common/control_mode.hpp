#pragma once

// The RT loop's control mode: the one type every component uses for it (the
// RT loop's tick, the supervisor's watchdog, the monitor, the experiments).
// Its message form is the IDL's msg::ControlMode, translated in
// amc/dds/convert.hpp and nowhere else.

#include <cstdint>
#include <optional>
#include <string_view>

namespace amc {

enum class ControlMode : std::uint8_t {
  mpc,   // the MPC's time-indexed gain schedule
  lqr,   // the time-invariant LQR fallback about the goal
  hold,  // zero input: motors off
};

// "MPC", "LQR", "HOLD".
const char* to_string(ControlMode m);
// "mpc", "lqr" or "hold" (any case); nothing for anything else.
std::optional<ControlMode> parse_control_mode(std::string_view name);

}  // namespace amc
