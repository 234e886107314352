// The supervisor's watchdog: whether the MPC may drive the robot.
//
// It watches the MPC's liveliness (DDS liveliness lease, deadline QoS, and
// how long since its last status) and the health of each solve (success,
// finite cost below a limit and not exploding, solve time within its
// budget). On a fault it asks the RT loop for LQR, with the reason; back to
// the MPC only after `healthy_solves_to_return` healthy solves in a row
// (hysteresis, so a flapping MPC does not flap the robot). An operator's
// mode command (amc-ctl mode lqr|hold) wins: the watchdog then only watches,
// until the operator asks for the MPC again.
//
// The RT loop's own fallback (stale or invalid schedule, dead writer) does
// not depend on this: the robot stays safe with the supervisor dead.
// Plain class, no clock, no transport: the caller passes monotonic ns.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>

#include "amc/common/control_mode.hpp"

namespace amc::supervisor {

struct WatchdogSettings {
  double status_timeout_s = 0.1;      // no MpcStatus for this long: the MPC is silent
  // DDS says no MPC status writer is alive: believed when no status follows
  // within this. Fast DDS's count can reach zero while a writer publishes (a
  // restarted MPC's predecessor's lease running out), and the samples are
  // the better witness. Well above the status period (5 ms at 200 Hz).
  double liveliness_grace_s = 0.02;
  double solve_budget_ms = 50.0;      // a solve slower than this is a fault (half the RT loop's 0.1 s staleness limit)
  double max_cost = 1e8;              // a (finite) cost above this is a fault
  // Diverging: the cost rose at every one of cost_growth_solves solves in a
  // row and by more than cost_growth_factor overall. A push makes the cost
  // jump and then fall as the robot recovers: not divergence. (An 80 N push
  // made it rise for 59 solves in a row, 0.3 s: hence 100, 0.5 s at 200 Hz.)
  double cost_growth_factor = 10.0;
  int cost_growth_solves = 100;
  int healthy_solves_to_return = 20;  // consecutive healthy solves before MPC mode again (paper rate: ~0.1 s)
};

struct MpcSolveReport {
  std::uint64_t seq = 0;
  bool success = false;
  double cost = 0;
  double solve_ms = 0;
  std::string message;  // the MPC's own words when it failed
};

class Watchdog {
 public:
  explicit Watchdog(const WatchdogSettings& settings);

  // Inputs.
  void on_mpc_status(std::uint64_t now_ns, const MpcSolveReport& report);
  // The number of live MPC status writers changed. A fault when none is left
  // and no status arrives within liveliness_grace_s (checked by tick); one
  // going while another lives is a restarted MPC's predecessor, whose lease
  // runs out seconds after the new one took over.
  void on_mpc_liveliness(std::uint64_t now_ns, int alive_writers);
  void on_mpc_deadline_missed(std::uint64_t now_ns);
  void on_operator_mode(ControlMode mode, const std::string& issuer);
  // Time passes (checks silence and lost liveliness); call often (every few ms).
  void tick(std::uint64_t now_ns);

  // Outputs. The mode the RT loop should be in; a change since the last
  // take_change() is reported once, with its reason. An operator's own
  // request is not reported (the RT loop heard it), only the watchdog's
  // answer when the operator asks for an unhealthy MPC.
  ControlMode mode() const { return mode_; }
  bool take_change(ControlMode& mode, std::string& reason);
  const std::string& fault() const { return fault_; }  // "" while healthy
  std::uint64_t faults() const { return faults_; }
  int healthy_streak() const { return healthy_; }

 private:
  void raise(std::string reason);
  void set_mode(ControlMode m, std::string reason, bool tell_even_if_same = false);

  WatchdogSettings settings_;
  ControlMode mode_ = ControlMode::mpc;
  bool changed_ = false;
  std::string change_reason_;
  std::string fault_;
  std::uint64_t faults_ = 0;
  int healthy_ = 0;
  bool operator_hold_ = false;  // an operator asked for lqr/hold: do not switch to the MPC by ourselves
  std::uint64_t last_status_ns_ = 0;
  std::uint64_t liveliness_lost_ns_ = 0;  // when DDS last counted no live writer; 0: not pending
  // The current run of rising costs.
  double last_cost_ = NAN, rise_from_ = NAN;
  int rises_ = 0;
};

}  // namespace amc::supervisor
