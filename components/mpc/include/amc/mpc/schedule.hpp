// A gain schedule as the MPC holds it in memory: the time-indexed affine
// policy u = G_k [1; x] (paper eq. 2, G_k = K(t_k)^T, nu x (nx+1)) with its
// nominal states, start time on CLOCK_MONOTONIC and step length, in exactly
// the layout shm::GainScheduleWriter::publish takes (gains row-major per
// step, states nx per step). Sized to a capacity once; filling it allocates
// nothing.
//
// sample() is what the RT loop's GainScheduleReader with Interpolation::linear
// reads from the published copy at the same time (the same arithmetic, so the
// predictor simulates the law the RT loop applies, to the last bit).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <stdexcept>
#include <vector>

#include "amc/shm/gain_schedule.hpp"

namespace amc::mpc {

template <int NX, int NU>
class Schedule {
 public:
  static constexpr int nx = NX;
  static constexpr int nu = NU;
  static constexpr int kGainWords = NU * (NX + 1);
  using Gain = Eigen::Matrix<double, NU, NX + 1>;  // u = G [1; x]
  using State = Eigen::Matrix<double, NX, 1>;
  using GainMap = Eigen::Map<Eigen::Matrix<double, NU, NX + 1, Eigen::RowMajor>>;
  using ConstGainMap = Eigen::Map<const Eigen::Matrix<double, NU, NX + 1, Eigen::RowMajor>>;
  using StateMap = Eigen::Map<State>;
  using ConstStateMap = Eigen::Map<const State>;
  using Sample = shm::ScheduleSample<NX, NU>;

  explicit Schedule(int capacity)
      : capacity_(capacity),
        gains_(static_cast<std::size_t>(capacity > 0 ? capacity : 0) * kGainWords),
        states_(static_cast<std::size_t>(capacity > 0 ? capacity : 0) * NX) {
    if (capacity < 1) throw std::invalid_argument("Schedule: capacity must be at least one step");
  }

  // Starts a new schedule of `steps` steps; fill gain(k), state(k) for k < steps.
  void reset(std::uint64_t id, std::uint64_t start_ns, double step_s, int steps) {
    if (steps < 1 || steps > capacity_) throw std::invalid_argument("Schedule::reset: steps must be in [1, capacity]");
    if (!(step_s > 0.0)) throw std::invalid_argument("Schedule::reset: step length must be positive");
    meta_.schedule_id = id;
    meta_.start_ns = start_ns;
    meta_.step_s = step_s;
    meta_.steps = static_cast<std::uint32_t>(steps);
  }
  // No schedule (steps 0): sample() says no_schedule.
  void clear() { meta_ = shm::ScheduleMeta{0, 0, meta_.step_s, 0}; }

  int capacity() const { return capacity_; }
  bool empty() const { return meta_.steps == 0; }
  int steps() const { return static_cast<int>(meta_.steps); }
  const shm::ScheduleMeta& meta() const { return meta_; }
  std::uint64_t id() const { return meta_.schedule_id; }
  std::uint64_t start_ns() const { return meta_.start_ns; }
  double step_s() const { return meta_.step_s; }
  // Time after the last step (the schedule has expired from then on).
  std::uint64_t end_ns() const {
    return meta_.start_ns + static_cast<std::uint64_t>(static_cast<double>(meta_.steps) * meta_.step_s * 1e9);
  }

  GainMap gain(int k) { return GainMap(gains_.data() + static_cast<std::size_t>(k) * kGainWords); }
  ConstGainMap gain(int k) const { return ConstGainMap(gains_.data() + static_cast<std::size_t>(k) * kGainWords); }
  StateMap state(int k) { return StateMap(states_.data() + static_cast<std::size_t>(k) * NX); }
  ConstStateMap state(int k) const { return ConstStateMap(states_.data() + static_cast<std::size_t>(k) * NX); }

  // For GainScheduleWriter::publish(meta(), gains(), states(), now).
  const double* gains() const { return gains_.data(); }
  const double* states() const { return states_.data(); }

  // The step in force at now_ns as GainScheduleReader<NX, NU> with
  // Interpolation::linear gives it: step 0 before the start, linear between
  // steps k and k+1, the last step held to the end, expired after it.
  // Returns ok, expired or no_schedule.
  shm::ReadStatus sample(std::uint64_t now_ns, Sample& out) const {
    if (meta_.steps == 0) return shm::ReadStatus::no_schedule;
    const std::uint32_t steps = meta_.steps;
    const double t = static_cast<double>(static_cast<std::int64_t>(now_ns - meta_.start_ns)) * 1e-9;
    const double pos = t / meta_.step_s;
    if (pos >= static_cast<double>(steps)) return shm::ReadStatus::expired;
    const std::uint32_t k = pos <= 0 ? 0 : static_cast<std::uint32_t>(pos);
    const bool interpolate = k + 1 < steps && pos > 0;
    const int ki = static_cast<int>(k);
    if (interpolate) {
      const double alpha = pos - static_cast<double>(k);
      out.K = (1 - alpha) * gain(ki) + alpha * gain(ki + 1);
      out.x_nominal = (1 - alpha) * state(ki) + alpha * state(ki + 1);
    } else {
      out.K = gain(ki);
      out.x_nominal = state(ki);
    }
    out.schedule_id = meta_.schedule_id;
    out.start_ns = meta_.start_ns;
    out.step_index = k;
    out.steps = steps;
    out.step_s = meta_.step_s;
    return shm::ReadStatus::ok;
  }

 private:
  int capacity_;
  shm::ScheduleMeta meta_{0, 0, 0.02, 0};
  std::vector<double> gains_;
  std::vector<double> states_;
};

}  // namespace amc::mpc
