#include "amc/common/control_mode.hpp"

#include <cctype>
#include <string>

namespace amc {

const char* to_string(ControlMode m) {
  switch (m) {
    case ControlMode::mpc: return "MPC";
    case ControlMode::lqr: return "LQR";
    case ControlMode::hold: return "HOLD";
  }
  return "?";
}

std::optional<ControlMode> parse_control_mode(std::string_view name) {
  std::string lower(name);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const ControlMode m : {ControlMode::mpc, ControlMode::lqr, ControlMode::hold}) {
    std::string n = to_string(m);
    for (char& c : n) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (lower == n) return m;
  }
  return std::nullopt;
}

}  // namespace amc
