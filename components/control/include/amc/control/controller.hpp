// What the RT loop computes at every tick, as a plain class: no clock, no
// transport, no allocation, no lock, no exception. The process shell
// (amc-rt-loop) reads the state and the schedule step, calls tick(), writes
// the torques; the MPC's state prediction runs the same law to know what the
// RT loop will apply meanwhile.
//
// At each tick: u = K_k [1; x] from the MPC's gain schedule (paper eq. 2) when
// that schedule is usable, else the LQR fallback (SaturatedLqr: u = u_g +
// K (x - x_g) with the position error clipped, fallback_law.hpp), else zero
// torque; then saturation. The fallback is decided here, locally, from what
// the tick sees, so the robot stays safe with the supervisor or the MPC dead.
#pragma once

#include <Eigen/Core>

#include <atomic>
#include <cmath>
#include <cstdint>

#include "amc/common/control_mode.hpp"
#include "amc/common/latest_value.hpp"
#include "amc/control/fallback_law.hpp"
#include "amc/shm/gain_schedule.hpp"

namespace amc::control {

using Mode = ControlMode;  // amc/common/control_mode.hpp
using amc::to_string;

// Why the controller in force is not the one requested (none: it is).
enum class Fallback : std::uint8_t {
  none,
  no_schedule,        // nothing published yet, or the segment is not there
  schedule_expired,   // the published schedule's last step is over
  schedule_stale,     // the schedule in force started longer ago than max_schedule_age_s
  writer_silent,      // no publish or heartbeat from the MPC for writer_timeout_s
  non_finite_gains,   // the step's gains are NaN or infinite
  non_finite_output,  // the law gave a NaN or infinite torque
  non_finite_state,   // the measured state is unusable: zero torque
  state_stale         // no sensor reading, or none recent enough: zero torque
};

const char* to_string(Fallback f);

struct ControllerSettings {
  double max_schedule_age_s = 0.1;   // a schedule older than this (since its start) is stale
  double writer_timeout_s = 0.1;     // the MPC writer must publish or beat at least this often
};

template <int NX, int NU>
class RtController {
 public:
  using State = Eigen::Matrix<double, NX, 1>;
  using Input = Eigen::Matrix<double, NU, 1>;
  using Gain = Eigen::Matrix<double, NU, NX + 1>;  // u = Gain [1; x]
  using FallbackLaw = SaturatedLqr<NX, NU>;
  using Sample = shm::ScheduleSample<NX, NU>;

  struct Tick {
    Input u = Input::Zero();     // what to apply (finite, saturated)
    Mode mode = Mode::hold;      // the controller in force
    Fallback fallback = Fallback::none;
    bool saturated = false;
    bool position_clipped = false;  // LQR with the goal beyond the fallback's position limit
    std::uint64_t schedule_id = 0;
    double schedule_age_s = -1;  // -1: no schedule in force
  };

  RtController(const ControllerSettings& settings, const FallbackLaw& fallback, const Input& u_min,
               const Input& u_max)
      : settings_(settings), fallback_(fallback), staged_(fallback), u_min_(u_min), u_max_(u_max) {}
  // An affine LQR gain u = G [1; x] as the fallback, without clipping.
  RtController(const ControllerSettings& settings, const Gain& fallback, const Input& u_min, const Input& u_max)
      : RtController(settings, FallbackLaw::from_affine(fallback), u_min, u_max) {}

  // From any non-RT thread: the mode the supervisor or the operator asks for.
  void request_mode(Mode m) noexcept { requested_.store(m, std::memory_order_relaxed); }
  Mode requested_mode() const noexcept { return requested_.load(std::memory_order_relaxed); }
  // From one non-RT thread (the same one for all three): a new LQR fallback.
  // The tick picks it up at its next call without a lock or an allocation.
  void set_fallback(const FallbackLaw& law) {
    staged_ = law;
    fallback_box_.publish(staged_);
  }
  void set_fallback(const Gain& g) { set_fallback(FallbackLaw::from_affine(g)); }
  // Re-targeting: the newest fallback (constructed or set) with another goal
  // state, same gains and position limit (no Riccati solve; right for a
  // position-invariant robot, see SaturatedLqr::set_goal).
  void set_fallback_goal(const State& x_goal) {
    staged_.set_goal(x_goal);
    fallback_box_.publish(staged_);
  }
  // The law the tick uses (tick thread only; the newest set_fallback once a
  // tick has run).
  const FallbackLaw& fallback() const noexcept { return fallback_; }

  // One tick. `status` and `sample` are what GainScheduleReader::read gave
  // for `now_ns`; `writer_silent_ns` is its heartbeat age.
  Tick tick(std::uint64_t now_ns, const State& x, shm::ReadStatus status, const Sample& sample,
            std::uint64_t writer_silent_ns) noexcept {
    if (fallback_box_.update()) fallback_ = fallback_box_.front();
    Tick t;
    const Mode requested = requested_.load(std::memory_order_relaxed);
    if (requested == Mode::hold) return finish(t, Mode::hold, Fallback::none);
    if (!x.allFinite()) return finish(t, Mode::hold, Fallback::non_finite_state);
    if (requested == Mode::mpc) {
      const Fallback why = usable(now_ns, status, sample, writer_silent_ns, t);
      if (why == Fallback::none) {
        t.u = sample.K.col(0);
        t.u.noalias() += sample.K.template rightCols<NX>().lazyProduct(x);
        if (t.u.allFinite()) return finish(t, Mode::mpc, Fallback::none);
        return lqr(t, x, Fallback::non_finite_output);
      }
      return lqr(t, x, why);
    }
    return lqr(t, x, Fallback::none);
  }

  // A tick without a usable sensor reading (none yet, or too old): zero torque.
  Tick tick_without_state() noexcept {
    if (fallback_box_.update()) fallback_ = fallback_box_.front();
    Tick t;
    return finish(t, Mode::hold, Fallback::state_stale);
  }

  // Automatic switches from MPC to LQR (the supervisor's requests not counted).
  std::uint64_t fallbacks() const noexcept { return fallbacks_; }

 private:
  Fallback usable(std::uint64_t now_ns, shm::ReadStatus status, const Sample& s, std::uint64_t silent_ns,
                  Tick& t) const noexcept {
    if (status == shm::ReadStatus::no_schedule) return Fallback::no_schedule;
    if (status == shm::ReadStatus::expired) return Fallback::schedule_expired;
    t.schedule_id = s.schedule_id;
    t.schedule_age_s = static_cast<double>(static_cast<std::int64_t>(now_ns - s.start_ns)) * 1e-9;
    if (static_cast<double>(silent_ns) * 1e-9 > settings_.writer_timeout_s) return Fallback::writer_silent;
    if (t.schedule_age_s > settings_.max_schedule_age_s) return Fallback::schedule_stale;
    if (!s.K.allFinite()) return Fallback::non_finite_gains;
    return Fallback::none;
  }

  Tick& lqr(Tick& t, const State& x, Fallback why) noexcept {
    t.u = fallback_.eval(x, t.position_clipped);
    if (!t.u.allFinite()) {
      t.u.setZero();
      t.position_clipped = false;
      return finish(t, Mode::hold, Fallback::non_finite_output);
    }
    return finish(t, Mode::lqr, why);
  }

  Tick& finish(Tick& t, Mode m, Fallback why) noexcept {
    if (m == Mode::hold) t.u.setZero();
    const Input clamped = t.u.cwiseMax(u_min_).cwiseMin(u_max_);
    t.saturated = (clamped.array() != t.u.array()).any();
    t.u = clamped;
    t.mode = m;
    t.fallback = why;
    if (why != Fallback::none && last_mode_ == Mode::mpc) ++fallbacks_;
    last_mode_ = m;
    return t;
  }

  ControllerSettings settings_;
  FallbackLaw fallback_;  // the tick's
  FallbackLaw staged_;    // the producer's: what set_fallback_goal modifies
  LatestValue<FallbackLaw> fallback_box_;
  Input u_min_, u_max_;
  std::atomic<Mode> requested_{Mode::mpc};
  Mode last_mode_ = Mode::hold;
  std::uint64_t fallbacks_ = 0;
};

}  // namespace amc::control
