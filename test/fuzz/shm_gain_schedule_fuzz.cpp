// The gain-schedule segment the RT loop reads on every tick. Whatever the
// bytes, opening refuses with ShmError or the reader answers, and what it
// calls a good step lies inside the schedule it read.
#include <cmath>
#include <vector>

#include "amc/shm/gain_schedule.hpp"
#include "shm_fuzz.hpp"

namespace {

using namespace amc;
constexpr int NX = 10, NU = 3;
constexpr std::uint32_t kCapacity = 4;
constexpr std::uint64_t kStart = 1'000'000'000ull;

// Two schedules published: slot 1 holds the newer, slot 0 the older.
void write_segment(const std::string& name) {
  shm::GainScheduleWriter w(name, {NX, NU, kCapacity}, {}, false);
  std::vector<double> gains(kCapacity * NU * (NX + 1)), states(kCapacity * NX);
  for (std::size_t i = 0; i < gains.size(); ++i) gains[i] = 0.01 * static_cast<double>(i);
  for (std::size_t i = 0; i < states.size(); ++i) states[i] = -0.1 * static_cast<double>(i);
  w.publish({1, kStart, 0.02, kCapacity}, gains.data(), states.data(), kStart);
  w.publish({2, kStart + 20'000'000, 0.02, 3}, gains.data(), states.data(), kStart + 20'000'000);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string name = fuzz::segment_name("gains");
  fuzz::Bytes in(data, size);
  const auto options = in.take<std::uint8_t>();
  const auto new_size = in.take<std::uint32_t>();
  std::int64_t at[3];
  for (auto& t : at) t = in.take<std::int32_t>() * 1000ll;  // up to ±2 s around the start, in µs steps
  write_segment(name);
  fuzz::resize(name, (options & 1) ? new_size : 0);
  fuzz::damage(name, in);
  try {
    shm::GainScheduleReader<NX, NU> reader(
        name, (options & 2) ? shm::Interpolation::linear : shm::Interpolation::zero_order_hold);
    shm::ScheduleSample<NX, NU> out;
    for (std::int64_t t : at) {
      const auto status = reader.read(kStart + static_cast<std::uint64_t>(t), out);
      if (status == shm::ReadStatus::ok || status == shm::ReadStatus::last_good) {
        fuzz::require(out.steps >= 1 && out.steps <= kCapacity && out.step_index < out.steps,
                      "a step outside the schedule it was read from");
        fuzz::require(out.step_s > 0 && std::isfinite(out.step_s), "a step length that is not positive");
      }
      (void)reader.heartbeat_age_ns(kStart + static_cast<std::uint64_t>(t));
    }
    (void)reader.writer_alive();
  } catch (const shm::ShmError&) {
  }
  shm::Segment::remove(name);
  return 0;
}
