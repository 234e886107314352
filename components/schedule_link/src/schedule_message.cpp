#include "amc/schedule_link/schedule_message.hpp"

#include <algorithm>
#include <cmath>

#include "amc/common/log.hpp"

namespace amc::schedule_link {

std::uint32_t steps_to_send(double send_s, double step_s) {
  if (!(step_s > 0.0) || !std::isfinite(send_s) || send_s <= 0.0) return 2;
  // A hair below a whole number of steps is that number (0.16 / 0.02 in doubles is 8.000000000000002).
  const double steps = std::ceil(send_s / step_s - 1e-9);
  return static_cast<std::uint32_t>(std::clamp(steps, 2.0, 1e9));
}

void to_message(const shm::ScheduleMeta& meta, const double* gains, const double* states, int nx, int nu,
                const SentSchedule& sent, msg::GainSchedule& m) {
  const std::uint32_t steps = sent.max_steps == 0 ? meta.steps : std::min(meta.steps, sent.max_steps);
  const auto gain_words = static_cast<std::size_t>(steps) * static_cast<std::size_t>(nu * (nx + 1));
  const auto state_words = static_cast<std::size_t>(steps) * static_cast<std::size_t>(nx);
  m.stamp_ns(sent.measured_ns);
  m.epoch(sent.epoch);
  m.solve_seq(meta.schedule_id);
  m.nx(static_cast<std::uint16_t>(nx));
  m.nu(static_cast<std::uint16_t>(nu));
  m.start_ns(meta.start_ns);
  m.step_s(meta.step_s);
  m.steps(steps);
  m.compute_s(sent.compute_s);
  m.gains().assign(gains, gains + gain_words);
  m.nominal_states().assign(states, states + state_words);
}

std::string check(const msg::GainSchedule& m, int nx, int nu, std::uint32_t capacity) {
  if (m.nx() != nx || m.nu() != nu) {
    return log::text("dimensions ", m.nx(), " x ", m.nu(), ", the robot has ", nx, " states and ", nu, " inputs");
  }
  if (m.steps() == 0 || m.steps() > capacity) {
    return log::text(m.steps(), " steps, the segment holds 1 to ", capacity);
  }
  const auto steps = static_cast<std::size_t>(m.steps());
  if (m.gains().size() != steps * static_cast<std::size_t>(nu * (nx + 1)) ||
      m.nominal_states().size() != steps * static_cast<std::size_t>(nx)) {
    return log::text(m.gains().size(), " gains and ", m.nominal_states().size(), " state values for ", m.steps(),
                     " steps");
  }
  if (!(m.step_s() > 0.0) || !std::isfinite(m.step_s())) return log::text("step length ", m.step_s(), " s");
  if (m.solve_seq() == 0) return "solve sequence number 0";
  const auto finite = [](const std::vector<double>& v) {
    return std::all_of(v.begin(), v.end(), [](double d) { return std::isfinite(d); });
  };
  if (!finite(m.gains())) return "a gain that is not finite";
  if (!finite(m.nominal_states())) return "a nominal state that is not finite";
  return {};
}

shm::ScheduleMeta meta_of(const msg::GainSchedule& m) { return {m.solve_seq(), m.start_ns(), m.step_s(), m.steps()}; }

}  // namespace amc::schedule_link
