#pragma once

// The translations between messages and values that more than one component
// needs, written once: a state message and a fixed-size state, the control
// mode and its IDL enum, a mode request. (A translation only one node needs
// lives in that node.) The state and mode ones do not allocate once the
// message's sequences have their size.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "amc/common/control_mode.hpp"
#include "amc/dds/types.hpp"

namespace amc::dds {

// A sequence<double> field into a fixed-size vector: false (x unchanged)
// when it has another length.
template <class Vector>
bool from_sequence(const std::vector<double>& s, Eigen::MatrixBase<Vector>& x) {
  if (s.size() != static_cast<std::size_t>(x.size())) return false;
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] = s[static_cast<std::size_t>(i)];
  return true;
}

// A fixed-size vector into a sequence<double> field (resized once).
template <class Vector>
void to_sequence(const Eigen::MatrixBase<Vector>& x, std::vector<double>& s) {
  s.resize(static_cast<std::size_t>(x.size()));
  for (Eigen::Index i = 0; i < x.size(); ++i) s[static_cast<std::size_t>(i)] = x[i];
}

// x from a State message; false (x unchanged) when it has another dimension.
template <int NX>
bool from_message(const msg::State& m, Eigen::Matrix<double, NX, 1>& x) {
  return from_sequence(m.x(), x);
}

// A State message of x measured at stamp_ns.
template <class Vector>
void to_message(const Eigen::MatrixBase<Vector>& x, std::uint64_t stamp_ns, msg::State& m) {
  to_sequence(x, m.x());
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

// A request for `mode` from `issuer` at stamp_ns; the reason is cut to the
// 255 characters the IDL bounds it to.
inline void to_message(ControlMode mode, std::string_view issuer, std::string_view reason, std::uint64_t stamp_ns,
                       msg::ModeCommand& m) {
  m.stamp_ns(stamp_ns);
  m.mode(to_message(mode));
  m.issuer(std::string(issuer.substr(0, 63)));
  m.reason(std::string(reason.substr(0, 255)));
}

}  // namespace amc::dds
