#pragma once

// Corruption of the states the estimator receives, on purpose (amc-estimator
// --corrupt SPEC, amc-experiment --corrupt-estimator SPEC), to show that bad
// data do not change the model: the estimator drops or outvotes them and says
// why, and the robot, whose RT loop and MPC see the true states, does not
// notice. Off unless asked for.
//
//   nan@T:DURATION          every state received in [T, T + DURATION) has NaN values
//   outliers@T:DURATION     every 10th state in it is off by 1 (rad, rad/s, m) in every coordinate
//   frozen@T:DURATION       every state in it is the last one received before T (a stuck sensor
//                           whose stamps still advance)
//   noise@T:DURATION:SIGMA  every state in it has Gaussian noise of SIGMA on every coordinate
//                           (seeded: the same run twice is the same)
//
// T counts from the first state received. Several specs: repeat the option or
// separate them with commas. Plain state, no clock: the caller passes the time.

#include <cstdint>
#include <random>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace amc::estimator {

enum class CorruptionKind { nan, outliers, frozen, noise };

struct Corruption {
  CorruptionKind kind = CorruptionKind::nan;
  double at_s = 0.0;
  double duration_s = 0.0;
  double sigma = 0.0;  // noise

  bool operator==(const Corruption&) const = default;
};

// One or more comma-separated specs. Throws std::invalid_argument naming the
// spec and what it needs, e.g. "noise@2:1: noise needs @T:DURATION:SIGMA".
std::vector<Corruption> parse_corruptions(std::string_view specs);
std::vector<Corruption> parse_corruptions(const std::vector<std::string>& specs);
// "noise@2:1:0.5", the spec that parses back into c.
std::string describe(const Corruption& c);
// What --help says of the specs.
const char* corruption_help();

class InputCorruption {
 public:
  explicit InputCorruption(std::vector<Corruption> corruptions);

  bool empty() const { return corruptions_.empty(); }
  const std::vector<Corruption>& corruptions() const { return corruptions_; }
  // The state x received at t_s (seconds since the first), corrupted in
  // place as the active specs say. Allocates nothing once x's size is known.
  void apply(double t_s, std::span<double> x);
  // States corrupted so far.
  std::uint64_t corrupted() const { return corrupted_; }

 private:
  std::vector<Corruption> corruptions_;
  std::vector<double> last_good_;  // the last state before a frozen span
  std::uint64_t received_ = 0, corrupted_ = 0;
  std::mt19937_64 random_{20261220};
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace amc::estimator
