// Where amc-sim's steps fall on the monotonic clock: the state after step k
// is valid at base + k * step, and is published then, not before. A loop
// that fell behind makes up the missed steps back to back (counted as
// catch-up steps); behind by more than max_catch_up_s it gives up on them
// and shifts its base instead (a skip), so a stopped process (SIGSTOP, a
// debugger) does not come back with a burst of seconds of simulation. No
// clock: the caller passes the time and does the sleeping.
#pragma once

#include <cstdint>
#include <string>

namespace amc::sim {

class StepPacing {
 public:
  struct Step {
    std::uint64_t valid_ns = 0;      // when the new state is valid
    bool sleep = false;              // on time: sleep until valid_ns first; false: publish at once
    std::uint64_t skipped_steps = 0;  // > 0: this many steps' time was dropped (a skip)
  };

  // start_ns: when sim time 0 is; step_s: the simulator's step (> 0).
  StepPacing(std::uint64_t start_ns, double step_s, double max_catch_up_s);

  // Step number `steps` (counted from sim time 0) has just been computed, at now_ns.
  Step after_step(std::uint64_t steps, std::uint64_t now_ns);
  // When the state after `steps` steps is valid, with the skips so far.
  std::uint64_t valid_ns(std::uint64_t steps) const { return base_ns_ + steps * step_ns_; }
  // "fell 2.5 s behind the clock at t = 3 s: skipped instead of made up (1 times so far)"
  std::string describe(const Step& skip, double sim_time_s) const;

  std::uint64_t catch_up_steps() const { return catch_up_steps_; }  // made up late, back to back
  std::uint64_t skips() const { return skips_; }
  std::uint64_t skipped_steps() const { return skipped_steps_; }

 private:
  std::uint64_t base_ns_;  // when sim time 0 is, shifted by every skip
  std::uint64_t step_ns_;
  double step_s_;
  std::uint64_t max_catch_up_ns_;
  std::uint64_t catch_up_steps_ = 0, skips_ = 0, skipped_steps_ = 0;
};

}  // namespace amc::sim
