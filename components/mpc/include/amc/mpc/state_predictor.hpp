// State prediction (Neunert et al., Sec. III-C): the state the robot will be
// in when the schedule being computed reaches the RT loop.
//
// A solve starts from the state x_m measured at t_m, but its schedule applies
// only from t_m + delta (delta = communication delay + computation time).
// Meanwhile the RT loop keeps applying what it has: the schedule this MPC
// published before, or -- outside it (none yet, expired, stale) -- its LQR
// fallback, saturated. The predictor simulates exactly that: RK4 steps of the
// RT loop's period with the input held per step, u = K(t_i) [1; x(t_i)] from
// the schedule in force at t_i (sampled as GainScheduleReader with linear
// interpolation samples it, step 0 before the start), computed by the RT
// loop's own control-law class (control::RtController: the same fallback and
// saturation rules). The last step is shortened to land exactly on
// t_m + delta; delta = 0 returns x_m unchanged.
//
// Plain class, no clock: times are passed in. Preallocated; predict()
// allocates nothing.
#pragma once

#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "amc/model/model.hpp"
#include "amc/model/rk4_discretization.hpp"
#include "amc/mpc/schedule.hpp"
#include "amc/optcon/policy.hpp"
#include "amc/control/controller.hpp"

namespace amc::mpc {

struct PredictorSettings {
  double step_s = 0.005;  // the RT loop's period: the input is held over steps of this length
  // The RT loop treats a schedule that started longer ago than this as stale
  // and falls back to LQR (control::ControllerSettings::max_schedule_age_s).
  double max_schedule_age_s = control::ControllerSettings{}.max_schedule_age_s;
};

// What the RT loop had over the prediction interval: `current`, the schedule
// this MPC published last, from `current_from_ns` on (when it was published;
// 0: throughout), and before that `previous` (nullptr: nothing, the fallback).
template <int NX, int NU>
struct SchedulesInForce {
  const Schedule<NX, NU>* current = nullptr;
  std::uint64_t current_from_ns = 0;
  const Schedule<NX, NU>* previous = nullptr;
};

// How the last prediction went, tick by tick.
struct PredictionStats {
  int steps = 0;            // RT-loop ticks simulated (the last one possibly shortened)
  int schedule_ticks = 0;   // ticks that applied a schedule
  int fallback_ticks = 0;   // ticks on the LQR fallback (no schedule, expired, stale)
  int saturated_ticks = 0;  // ticks whose input hit the torque limit
};

template <model::DynamicsModel Model>
class StatePredictor {
 public:
  static constexpr int nx = Model::nx;
  static constexpr int nu = Model::nu;
  using State = typename Model::State;
  using Input = typename Model::Input;
  using Gain = optcon::AffineGain<nx, nu>;
  using InForce = SchedulesInForce<nx, nu>;

  // fallback: the RT loop's LQR law u = G [1; x]; inputs saturate to [u_min, u_max].
  StatePredictor(const Model& model, const PredictorSettings& settings, const Gain& fallback, const Input& u_min,
                 const Input& u_max)
      : model_(model),
        settings_(checked(settings)),
        full_step_(model, settings.step_s),
        rt_(control::ControllerSettings{settings.max_schedule_age_s, kNeverSilent}, fallback, u_min, u_max) {
    if (!(u_max.array() >= u_min.array()).all()) throw std::invalid_argument("StatePredictor: input limits must have u_min <= u_max");
  }
  // Symmetric limits [-u_max, u_max].
  StatePredictor(const Model& model, const PredictorSettings& settings, const Gain& fallback, const Input& u_max)
      : StatePredictor(model, settings, fallback, -u_max, u_max) {
    if (!(u_max.array() >= 0.0).all()) throw std::invalid_argument("StatePredictor: input limits must be >= 0");
  }
  StatePredictor(const StatePredictor&) = delete;
  StatePredictor& operator=(const StatePredictor&) = delete;

  const PredictorSettings& settings() const { return settings_; }
  // A new fallback law (e.g. the LQR about a new goal), as the RT loop would get it.
  void set_fallback(const Gain& fallback) { rt_.set_fallback(fallback); }
  // The model to predict with (e.g. one with estimated parameters).
  const Model& model() const { return model_; }
  void set_model(const Model& model) {
    model_ = model;
    full_step_ = model::Rk4Discretization<Model>(model_, settings_.step_s);
  }

  // x(t_m + delta) from x(t_m) = x_m under the RT loop's law; delta <= 0 is 0.
  const State& predict(const State& x_m, std::uint64_t t_m_ns, double delta_s, const InForce& in_force) {
    x_ = x_m;
    stats_ = PredictionStats{};
    if (!(delta_s > 0.0)) return x_;
    const double h = settings_.step_s;
    // Whole RT periods, then the remainder (below a nanosecond it is rounding).
    const double ratio = delta_s / h;
    int full = static_cast<int>(std::floor(ratio + 1e-9));
    double rest = delta_s - static_cast<double>(full) * h;
    if (rest < 1e-9) rest = 0.0;
    for (int i = 0; i <= full; ++i) {
      const double step = i < full ? h : rest;
      if (step <= 0.0) break;
      const std::uint64_t t_i = t_m_ns + static_cast<std::uint64_t>(std::llround(static_cast<double>(i) * h * 1e9));
      input(t_i, in_force, u_);
      if (i < full) {
        full_step_.step(x_, u_, x_next_);
      } else {
        model::Rk4Discretization<Model>(model_, step).step(x_, u_, x_next_);
      }
      x_ = x_next_;
      ++stats_.steps;
    }
    return x_;
  }

  const State& predicted() const { return x_; }
  const PredictionStats& stats() const { return stats_; }

 private:
  // The RT loop never sees the writer silent here: it publishes or beats.
  static constexpr double kNeverSilent = 1e300;

  static const PredictorSettings& checked(const PredictorSettings& s) {
    if (!(s.step_s > 0.0) || !std::isfinite(s.step_s)) throw std::invalid_argument("StatePredictor: step must be > 0");
    if (!(s.max_schedule_age_s > 0.0)) throw std::invalid_argument("StatePredictor: max schedule age must be > 0");
    return s;
  }

  // The RT loop's input at tick time t.
  void input(std::uint64_t t, const InForce& in_force, Input& u) {
    const Schedule<nx, nu>* s =
        in_force.current && t >= in_force.current_from_ns ? in_force.current : in_force.previous;
    const shm::ReadStatus status = s ? s->sample(t, sample_) : shm::ReadStatus::no_schedule;
    const auto tick = rt_.tick(t, x_, status, sample_, 0);
    u = tick.u;
    if (tick.mode == control::Mode::mpc) ++stats_.schedule_ticks;
    else ++stats_.fallback_ticks;
    if (tick.saturated) ++stats_.saturated_ticks;
  }

  Model model_;
  PredictorSettings settings_;
  model::Rk4Discretization<Model> full_step_;
  control::RtController<nx, nu> rt_;
  typename Schedule<nx, nu>::Sample sample_;
  State x_, x_next_;
  Input u_;
  PredictionStats stats_;
};

}  // namespace amc::mpc
