#pragma once

// The translations between messages and values that more than one component
// needs, written once: a state message and a fixed-size state, the control
// mode and its IDL enum. (A translation only one node needs lives in that
// node.) None allocates once the message's sequences have their size.

#include <cstddef>
#include <cstdint>
#include <optional>

#include <Eigen/Core>

#include "amc/common/control_mode.hpp"
#include "amc/dds/types.hpp"

namespace amc::dds {

// x from a State message; false (x unchanged) when it has another dimension.
template <int NX>
bool from_message(const msg::State& m, Eigen::Matrix<double, NX, 1>& x) {
  if (m.x().size() != static_cast<std::size_t>(NX)) return false;
  for (int i = 0; i < NX; ++i) x[i] = m.x()[static_cast<std::size_t>(i)];
  return true;
}

// A State message of x measured at stamp_ns (its sequence resized once to NX).
template <int NX>
void to_message(const Eigen::Matrix<double, NX, 1>& x, std::uint64_t stamp_ns, msg::State& m) {
  m.x().resize(NX);
  for (int i = 0; i < NX; ++i) m.x()[static_cast<std::size_t>(i)] = x[i];
  m.stamp_ns(stamp_ns);
}

inline msg::ControlMode to_message(ControlMode mode) {
  switch (mode) {
    case ControlMode::mpc: return msg::MODE_MPC;
    case ControlMode::lqr: return msg::MODE_LQR;
    case ControlMode::hold: return msg::MODE_HOLD;
  }
  return msg::MODE_HOLD;
}

// Nothing for a value the IDL does not define (a newer peer's): the caller
// ignores such a command rather than guessing what it meant.
inline std::optional<ControlMode> from_message(msg::ControlMode mode) {
  switch (mode) {
    case msg::MODE_MPC: return ControlMode::mpc;
    case msg::MODE_LQR: return ControlMode::lqr;
    case msg::MODE_HOLD: return ControlMode::hold;
  }
  return std::nullopt;
}

}  // namespace amc::dds
