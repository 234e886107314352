#include "amc/supervisor/watchdog.hpp"

#include <algorithm>
#include <cstdio>
#include <utility>

namespace amc::supervisor {

Watchdog::Watchdog(const WatchdogSettings& settings) : settings_(settings) {
  settings_.cost_growth_solves = std::max(settings_.cost_growth_solves, 1);
  // Until the MPC has shown it is healthy, it is not in charge.
  mode_ = ControlMode::lqr;
  fault_ = "no MPC status yet";
}

namespace {
std::string format(const char* fmt, double a, double b) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}
}  // namespace

void Watchdog::on_mpc_status(std::uint64_t now_ns, const MpcSolveReport& r) {
  last_status_ns_ = now_ns;
  // A sample taken after the count fell to zero: some writer lives.
  if (now_ns > liveliness_lost_ns_) liveliness_lost_ns_ = 0;
  std::string problem;
  if (!r.success) {
    problem = "solve ";
    problem += std::to_string(r.seq);
    problem += " failed";
    if (!r.message.empty()) {
      problem += ": ";
      problem += r.message;
    }
  } else if (!std::isfinite(r.cost)) {
    problem = "non-finite cost";
  } else if (r.cost > settings_.max_cost) {
    problem = format("cost %g above the limit %g", r.cost, settings_.max_cost);
  } else if (r.solve_ms > settings_.solve_budget_ms) {
    problem = format("solve took %.1f ms, budget %.1f ms", r.solve_ms, settings_.solve_budget_ms);
  } else {
    if (r.cost > last_cost_) {
      ++rises_;
    } else {
      rises_ = 0;
      rise_from_ = r.cost;
    }
    if (rises_ >= settings_.cost_growth_solves && r.cost > settings_.cost_growth_factor * rise_from_) {
      problem = format("cost diverging: %g after rising from %g", r.cost, rise_from_);
      problem += " over " + std::to_string(rises_) + " solves";
    }
  }
  last_cost_ = std::isfinite(r.cost) ? r.cost : NAN;

  if (!problem.empty()) {
    raise(std::move(problem));
    return;
  }
  ++healthy_;
  if (!fault_.empty() && healthy_ >= settings_.healthy_solves_to_return) {
    const std::string was = fault_;
    fault_.clear();
    if (!operator_hold_) {
      set_mode(ControlMode::mpc, std::to_string(healthy_) + " healthy solves in a row (after: " + was + ")");
    }
  }
}

void Watchdog::on_mpc_liveliness(std::uint64_t now_ns, int alive_writers) {
  liveliness_lost_ns_ = alive_writers <= 0 ? std::max<std::uint64_t>(now_ns, 1) : 0;
}

void Watchdog::on_mpc_deadline_missed(std::uint64_t) { raise("MPC status deadline missed"); }

void Watchdog::on_operator_mode(ControlMode mode, const std::string& issuer) {
  operator_hold_ = mode != ControlMode::mpc;
  if (mode == ControlMode::mpc && !fault_.empty()) {
    // The operator's wish is noted; the MPC takes over once healthy again.
    std::string why = issuer;
    why += " asked for the MPC, which is not healthy: ";
    why += fault_;
    set_mode(ControlMode::lqr, std::move(why), true);
    return;
  }
  // The RT loop heard the operator itself: nothing to relay.
  mode_ = mode;
  changed_ = false;
}

void Watchdog::tick(std::uint64_t now_ns) {
  if (liveliness_lost_ns_ != 0 &&
      static_cast<double>(now_ns - liveliness_lost_ns_) * 1e-9 >= settings_.liveliness_grace_s) {
    liveliness_lost_ns_ = 0;
    raise("MPC liveliness lost");
  }
  if (last_status_ns_ == 0 || !fault_.empty()) return;
  if (static_cast<double>(now_ns - last_status_ns_) * 1e-9 > settings_.status_timeout_s) {
    raise(format("MPC silent for %.0f ms (limit %.0f ms)", static_cast<double>(now_ns - last_status_ns_) * 1e-6,
                 settings_.status_timeout_s * 1e3));
  }
}

void Watchdog::raise(std::string reason) {
  healthy_ = 0;
  const bool first = fault_.empty();
  fault_ = std::move(reason);
  if (first) {
    ++faults_;
    if (mode_ == ControlMode::mpc) set_mode(ControlMode::lqr, fault_);
  }
}

void Watchdog::set_mode(ControlMode m, std::string reason, bool tell_even_if_same) {
  // Same mode: nothing to tell, unless it answers an operator's request.
  if (m == mode_ && !tell_even_if_same) return;
  mode_ = m;
  changed_ = true;
  change_reason_ = std::move(reason);
}

bool Watchdog::take_change(ControlMode& mode, std::string& reason) {
  if (!changed_) return false;
  changed_ = false;
  mode = mode_;
  reason = change_reason_;
  return true;
}

}  // namespace amc::supervisor
