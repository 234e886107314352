// Faults amc-mpc can inject on purpose (--inject SPEC), to test that the RT
// loop and the supervisor notice a misbehaving MPC. Off unless asked for.
//
//   nan-gains@T[:DURATION] from T s on, every published schedule has NaN gains (continuously, or
//                          for DURATION s: a single bad schedule would be replaced 5 ms later)
//   stall@T:DURATION       at T, the main loop stops for DURATION s: no solve, no shared-memory
//                          heartbeat, no status, as if the process hung
//   crash@T                at T, abort(): SIGABRT, no cleanup (the segment stays behind)
//   slow-solve@T:FACTOR[:DURATION]
//                          from T s on (for DURATION s), each solve takes FACTOR times as long
//                          (sleeps the rest after the solve, before the schedule is published)
//
// T counts from the start of amc-mpc's loop; in its place, usr1 or usr2 arms
// the fault at each SIGUSR1 or SIGUSR2 the process gets (then nan-gains and
// slow-solve need a DURATION), so a long test can inject at times it picks
// while the MPC runs. Several specs: repeat --inject or separate them with
// commas. Parsing is separate from the process so the error messages can be
// tested.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace amc::mpc {

enum class FaultKind { nan_gains, stall, crash, slow_solve };
// What starts a fault: its time T, or each SIGUSR1 / SIGUSR2.
enum class FaultTrigger { time, usr1, usr2 };

const char* to_string(FaultKind kind);

struct Fault {
  FaultKind kind = FaultKind::nan_gains;
  double at_s = 0.0;        // T, seconds after the start (trigger time)
  double duration_s = 0.0;  // stall; nan-gains and slow-solve: 0 for ever
  double factor = 1.0;      // slow-solve, >= 1
  FaultTrigger trigger = FaultTrigger::time;

  bool operator==(const Fault&) const = default;
};

// One or more comma-separated specs. Throws std::invalid_argument naming the
// spec and what it needs, e.g. "stall@2: stall needs @T:DURATION".
std::vector<Fault> parse_faults(std::string_view specs);
// Every --inject value, in order.
std::vector<Fault> parse_faults(const std::vector<std::string>& specs);
// "stall@2:1.5", the spec that parses back into f.
std::string describe(const Fault& f);
// What amc-mpc --help says of --inject's specs.
const char* fault_injection_help();

// When each fault is active, at t seconds after the start. Plain state, no
// clock; fired() tells the caller once per fault that it has just begun, so
// it can log it loudly.
class FaultSchedule {
 public:
  explicit FaultSchedule(std::vector<Fault> faults);

  bool empty() const { return faults_.empty(); }
  const std::vector<Fault>& faults() const { return faults_; }
  // Whether some fault waits for this signal.
  bool uses(FaultTrigger signal) const;
  // The signal came at t: each fault it arms starts (again) at t, to be reported and run anew.
  void trigger(FaultTrigger signal, double t);

  // Faults whose time has come and that were not reported yet; marks them reported.
  // Fills `out` (cleared first) with their indices.
  void fired(double t, std::vector<int>& out);
  bool nan_gains(double t) const;
  bool crash(double t) const;
  // The end (in s after the start) of a stall that is due at t and has not
  // run yet; marks it run. Negative when none.
  double take_stall(double t);
  // The product of the factors of the slow-solve faults active at t (1: none).
  double slow_factor(double t) const;

 private:
  // Whether fault i acts at t: begun (start_) and, with a duration, not over.
  bool active(std::size_t i, double t) const;

  std::vector<Fault> faults_;
  std::vector<double> start_;  // T, or the last signal's time; +inf while a signal fault waits
  std::vector<bool> reported_, stalled_;
};

// The faults as amc-mpc's loop meets them, t seconds after its start: the
// lines that announce them, when to abort or stall, how much longer a solve
// takes, the gains a solve hands over. No clock: the loop passes the time
// and does the waiting itself.
class FaultInjector {
 public:
  static constexpr const char* kStallOver = "*** FAULT INJECTED: stall over ***";
  // MpcStatus.message of a solve whose gains were replaced.
  static constexpr const char* kNanGainsMessage = "fault injected: the published gains are NaN";

  // gains_size: the values of a full schedule's gains, which nan-gains
  // publishes in their place (the nominal states stay).
  FaultInjector(std::vector<Fault> faults, std::size_t gains_size);

  const FaultSchedule& schedule() const { return schedule_; }
  bool uses(FaultTrigger signal) const { return schedule_.uses(signal); }
  void trigger(FaultTrigger signal, double t) { schedule_.trigger(signal, t); }
  // "fault injection armed: stall@2:1", one line per fault, for the start.
  std::vector<std::string> armed() const;
  // "*** FAULT INJECTED: stall@2:1 ***" for each fault that has begun by t
  // and was not announced yet: each once.
  std::vector<std::string> announce(double t);
  bool crash(double t) const { return schedule_.crash(t); }
  // The time left (s, >= 0) of a stall due at t, each stall once; negative when none.
  double take_stall(double t);
  // How much longer a solve at t that took solve_ns is to take: slow-solve's
  // FACTOR times as long in all. 0 when none is active.
  std::uint64_t extra_solve_ns(double t, std::uint64_t solve_ns) const;
  bool nan_gains(double t) const { return schedule_.nan_gains(t); }
  // The gains a successful solve at t hands over: NaN under nan-gains, else its own.
  const double* gains(double t, const double* solved) const { return nan_gains(t) ? nan_.data() : solved; }

 private:
  FaultSchedule schedule_;
  std::vector<double> nan_;
  std::vector<int> fired_;
};

}  // namespace amc::mpc
