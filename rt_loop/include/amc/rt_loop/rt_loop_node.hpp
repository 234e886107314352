// The RT loop as a node, for any robot: the control law (RtController with
// the robot's LQR fallback and input limits) and one tick's I/O
// (FeedbackLoop: hardware port, gain schedule), and, on the non-RT side, the
// translations between what the ticks did and the messages: State,
// AppliedInput, RtLoopStatus out; ModeCommand, MpcSettings (the goal the
// fallback holds) and ModelEstimate (the robot the fallback is designed for)
// in. No transport, no clock: amc-rt-loop ticks it on an RT
// thread and publishes over DDS; amc-experiment ticks it on a simulated clock.
//
// tick() is the RT path (noexcept, no allocation, no lock); everything else
// runs on one non-RT thread.
#pragma once

#include <chrono>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include "amc/common/control_mode.hpp"
#include "amc/common/log.hpp"
#include "amc/control/controller.hpp"
#include "amc/control/lqr_fallback.hpp"
#include "amc/dds/component_health.hpp"
#include "amc/dds/convert.hpp"
#include "amc/dds/types.hpp"
#include "amc/estimator/model_estimate_message.hpp"
#include "amc/optcon/mpc_config.hpp"
#include "amc/robots/robot.hpp"
#include "amc/rt_loop/feedback_loop.hpp"
#include "amc/rt_loop/period_statistics.hpp"
#include "amc/rt_loop/reader_handover.hpp"
#include "amc/rt_loop/rt_loop_config.hpp"

namespace amc::rt_loop {

// "mode MPC requested by supervisor: MPC healthy again", for the log; mode:
// what RtLoopNode::on_mode_command made of the command.
inline std::string describe(const msg::ModeCommand& m, const std::optional<ControlMode>& mode) {
  return log::text("mode ", mode ? to_string(*mode) : "(unknown: ignored)", " requested by ", m.issuer().c_str(),
                   m.reason().size() == 0 ? "" : ": ", m.reason().c_str());
}

template <robots::Robot R>
class RtLoopNode {
 public:
  static constexpr int nx = R::Model::nx;
  static constexpr int nu = R::Model::nu;
  using Controller = control::RtController<nx, nu>;
  using Loop = FeedbackLoop<nx, nu>;
  using Record = TickRecord<nx, nu>;
  using Reader = shm::GainScheduleReader<nx, nu>;
  using Port = shm::HardwarePort<nx, nu>;
  using State = typename R::Model::State;
  using Input = typename R::Model::Input;

  // A change of the mode in force (or of why), for the log.
  struct ModeChange {
    ControlMode mode;
    control::Fallback fallback;
    std::uint64_t tick_ns;

    // A fallback is a warning.
    log::Level level() const { return fallback == control::Fallback::none ? log::Level::info : log::Level::warn; }
    // "mode LQR: MPC silent (tick at 2026-12-15T06:24:12.627Z)": the line
    // names the tick's own time, since the non-RT thread may log it well
    // after (a DDS write to a stopped peer can hold it up for a second).
    // now_ns and wall_now: the monotonic and the wall clock, now.
    std::string describe(std::uint64_t now_ns, std::chrono::system_clock::time_point wall_now) const {
      const auto tick_at = wall_now - std::chrono::nanoseconds(now_ns - tick_ns);
      const std::string at = " (tick at " + log::utc_stamp(tick_at) + ")";
      if (fallback == control::Fallback::none) return log::text("mode ", to_string(mode), at);
      return log::text("mode ", to_string(mode), ": ", control::to_string(fallback), at);
    }
  };

  // The LQR about the goal at the tick period with the MPC cost's weights
  // (paper Sec. III-E), its position error clipped at config's fallback
  // limit (infinity: the plain LQR). Throws std::runtime_error when there is no LQR.
  RtLoopNode(const R& robot, const RtLoopConfig& config, const optcon::MpcConfig& mpc, const robots::TaskPoint& goal,
             Port& port, ReaderHandover<Reader>& schedules)
      : robot_(robot),
        configured_robot_(robot),
        config_(config),
        cost_(configured_cost(mpc)),
        controller_(config.controller,
                    control::lqr_fallback(robot, cost_, goal, config.period_s(), config.fallback_max_position_error_m),
                    robot.input_lower(), robot.input_upper()),
        loop_(controller_, port, schedules, config.sensor_timeout_s),
        schedules_(schedules),
        fallback_goal_(robot.goal_state(goal)),
        logged_goal_(goal) {}  // the start goal is told by the caller's start-up line

  // --- the RT path -----------------------------------------------------------
  Record tick(std::uint64_t now_ns) noexcept { return loop_.tick(now_ns); }
  std::uint64_t ticks() const noexcept { return loop_.ticks(); }

  // --- the non-RT side -------------------------------------------------------
  void request_mode(ControlMode m) { controller_.request_mode(m); }
  // A ModeCommand: the mode it asks for, now requested; nothing (ignored) for
  // a mode this build does not know.
  std::optional<ControlMode> on_mode_command(const msg::ModeCommand& m) {
    const std::optional<ControlMode> mode = dds::from_message(m.mode());
    if (mode) controller_.request_mode(*mode);
    return mode;
  }
  // The supervisor's settings carry the goal the MPC steers to: the fallback
  // holds that goal, so a fault on the way to a new goal does not pull the
  // robot back to the old one. Re-targeting only (the position coordinates
  // move; no allocation, no Riccati solve). Returns the new goal's task
  // position when it moved by logged_move_m or more since the last one told
  // (a ramp moves the goal every few ms). The settings' goal is the robot
  // file's robot's; with an estimated robot in force it moves to that
  // robot's (robots::goal_state_as), as the MPC moves it.
  std::optional<robots::TaskPoint> on_settings(const msg::MpcSettings& m, double logged_move_m = 0.05) {
    State x_goal;
    if (!dds::from_sequence(m.goal_state(), x_goal)) return std::nullopt;  // the MPC refuses these too
    if (!x_goal.allFinite()) return std::nullopt;
    x_goal = robots::goal_state_as(configured_robot_, robot_, x_goal);
    if ((x_goal - fallback_goal_).norm() < 1e-6) return std::nullopt;
    controller_.set_fallback_goal(x_goal);
    fallback_goal_ = x_goal;
    const robots::TaskPoint p = robot_.task_position(x_goal);
    if (logged_goal_.size() == p.size() && robots::distance(p, logged_goal_) < logged_move_m) return std::nullopt;
    logged_goal_ = p;
    return p;
  }
  robots::TaskPoint fallback_goal() const { return robot_.task_position(fallback_goal_); }
  const State& fallback_goal_state() const { return fallback_goal_; }

  // A ModelEstimate (robots that have estimated parameters): the LQR
  // fallback is designed again for the robot file's robot with its values,
  // about the goal the fallback holds moved to that robot's (its leaning
  // equilibrium), and handed to the tick as set_fallback does (no lock, no
  // allocation on the RT side). One Riccati solve, here on the non-RT
  // thread. Refused, and nothing changes, for parameters that are not the
  // robot's or leave its bounds, or when no LQR exists; the result says so.
  using ModelResult = estimator::ModelApplied;
  ModelResult on_model_estimate(const msg::ModelEstimate& m)
    requires robots::EstimableRobot<R>
  {
    ModelResult r;
    std::string why;
    const std::optional<R> robot = estimator::robot_from_message(configured_robot_, m, why);
    if (!robot) {
      r.text = why + "; the fallback keeps its model";
      return r;
    }
    const State goal = robots::goal_state_as(robot_, *robot, fallback_goal_);
    try {
      controller_.set_fallback(control::lqr_fallback_about(*robot, cost_, goal, config_.period_s(),
                                                           config_.fallback_max_position_error_m));
    } catch (const std::exception& e) {
      r.text = log::text("model estimate version ", m.version(), " refused by the fallback: ", e.what());
      return r;
    }
    robot_ = *robot;
    fallback_goal_ = goal;
    model_version_ = m.version();
    r.applied = true;
    r.text = log::text("model estimate version ", m.version(), " applied to the LQR fallback");
    return r;
  }
  // The estimate the fallback is designed for; 0: the robot file's parameters.
  std::uint64_t model_version() const { return model_version_; }

  // What a tick did, as messages: the measured state (when the tick had one:
  // returns true) and the applied input. Counts fallbacks; a mode change
  // comes back in `change`.
  bool on_record(const Record& r, msg::State& state, msg::AppliedInput& input, std::optional<ModeChange>& change) {
    change.reset();
    bool has_state = false;
    if (r.state_stamp_ns != 0) {
      dds::to_message(Eigen::Map<const State>(r.x), r.state_stamp_ns, state);
      has_state = true;
    }
    dds::to_sequence(Eigen::Map<const Input>(r.u), input.u());
    input.stamp_ns(r.now_ns);
    input.mode(dds::to_message(r.mode));
    input.schedule_seq(r.schedule_id);
    input.saturated(r.saturated);
    input.fallback(static_cast<std::uint16_t>(r.fallback));
    input.schedule_age_s(r.schedule_age_s);
    input.state_stamp_ns(r.state_stamp_ns);
    if (!have_record_ || r.mode != last_mode_ || r.fallback != last_fallback_) {
      if (have_record_ && last_mode_ == ControlMode::mpc && r.mode != ControlMode::mpc &&
          r.fallback != control::Fallback::none) {
        ++fallbacks_;
      }
      change = ModeChange{r.mode, r.fallback, r.now_ns};
      last_mode_ = r.mode;
      last_fallback_ = r.fallback;
      have_record_ = true;
    }
    last_schedule_age_s_ = r.schedule_age_s;
    return has_state;
  }
  std::uint64_t fallbacks() const { return fallbacks_; }
  ControlMode mode() const { return last_mode_; }
  control::Fallback fallback() const { return last_fallback_; }

  // The heartbeat from the tick statistics and the records the RT thread
  // could not hand over (dropped_records): degraded by any overrun or drop.
  dds::ComponentHealth health(const PeriodStatistics& s, std::uint64_t dropped_records) const {
    dds::ComponentHealth h;
    h.health = dropped_records == 0 && s.overruns() == 0 ? msg::HEALTH_OK : msg::HEALTH_DEGRADED;
    h.detail = std::string("mode ") + to_string(last_mode_);
    if (last_fallback_ != control::Fallback::none) {
      h.detail += std::string(" (") + control::to_string(last_fallback_) + ")";
    }
    h.counters = {{"ticks", static_cast<double>(s.ticks())},
                  {"overruns", static_cast<double>(s.overruns())},
                  {"fallbacks", static_cast<double>(fallbacks_)},
                  {"dropped_records", static_cast<double>(dropped_records)},
                  {"model_version", static_cast<double>(model_version_)}};
    return h;
  }

  // The tick statistics as an RtLoopStatus.
  void fill_status(const PeriodStatistics& s, msg::RtLoopStatus& m) {
    m.rate_hz(config_.rate_hz);
    m.ticks(s.ticks());
    m.overruns(s.overruns());
    m.period_error_us_p50(s.quantile_us(0.5));
    m.period_error_us_p99(s.quantile_us(0.99));
    m.period_error_us_max(s.max_us());
    m.histogram_bin_us(s.bin_us());
    m.period_error_histogram().resize(PeriodStatistics::kBins);
    for (int b = 0; b < PeriodStatistics::kBins; ++b) {
      m.period_error_histogram()[static_cast<std::size_t>(b)] = s.histogram()[static_cast<std::size_t>(b)];
    }
    m.mode(dds::to_message(last_mode_));
    m.schedule_age_s(last_schedule_age_s_);
    m.fallbacks(fallbacks_);
    Reader* reader = schedules_.newest();
    m.writer_alive(reader != nullptr && reader->writer_alive());
  }

  const R& robot() const { return robot_; }
  const RtLoopConfig& config() const { return config_; }
  Controller& controller() { return controller_; }

 private:
  static optcon::QuadraticCost<nx, nu> configured_cost(const optcon::MpcConfig& mpc) {
    optcon::QuadraticCost<nx, nu> cost;
    optcon::apply_cost_config(mpc.cost, cost);
    return cost;
  }

  R robot_;  // the robot the fallback is designed for
  R configured_robot_;  // the robot file's, whose goal states the settings carry
  RtLoopConfig config_;
  optcon::QuadraticCost<nx, nu> cost_;  // the MPC's, whose weights the fallback takes
  Controller controller_;
  Loop loop_;
  ReaderHandover<Reader>& schedules_;
  State fallback_goal_;
  robots::TaskPoint logged_goal_;
  bool have_record_ = false;
  ControlMode last_mode_ = ControlMode::hold;
  control::Fallback last_fallback_ = control::Fallback::none;
  double last_schedule_age_s_ = -1;
  std::uint64_t fallbacks_ = 0;
  std::uint64_t model_version_ = 0;
};

}  // namespace amc::rt_loop
