#include "amc/sim/step_pacing.hpp"

#include <cmath>
#include <stdexcept>

#include "amc/common/log.hpp"

namespace amc::sim {

namespace {

std::uint64_t step_ns_of(double step_s) {
  if (!(step_s >= 1e-9) || !std::isfinite(step_s)) throw std::invalid_argument("StepPacing: the step must be >= 1 ns");
  return static_cast<std::uint64_t>(std::llround(step_s * 1e9));
}

}  // namespace

StepPacing::StepPacing(std::uint64_t start_ns, double step_s, double max_catch_up_s)
    : base_ns_(start_ns),
      step_ns_(step_ns_of(step_s)),
      step_s_(step_s),
      max_catch_up_ns_(static_cast<std::uint64_t>(max_catch_up_s * 1e9)) {}

StepPacing::Step StepPacing::after_step(std::uint64_t steps, std::uint64_t now_ns) {
  Step s;
  s.valid_ns = valid_ns(steps);
  if (now_ns > s.valid_ns + max_catch_up_ns_) {
    // Far behind: drop the missed time (sim time now lags the clock by more).
    s.skipped_steps = (now_ns - s.valid_ns) / step_ns_;
    base_ns_ += s.skipped_steps * step_ns_;
    s.valid_ns += s.skipped_steps * step_ns_;
    ++skips_;
    skipped_steps_ += s.skipped_steps;
  } else if (now_ns > s.valid_ns + step_ns_) {
    ++catch_up_steps_;  // behind: no sleep, the next steps run back to back until the loop is on time
  } else {
    s.sleep = true;
  }
  return s;
}

std::string StepPacing::describe(const Step& skip, double sim_time_s) const {
  return log::text("fell ", static_cast<double>(skip.skipped_steps) * step_s_, " s behind the clock at t = ",
                   sim_time_s, " s: skipped instead of made up (", skips_, " times so far)");
}

}  // namespace amc::sim
